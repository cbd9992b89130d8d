#!/bin/sh
# Volumes written by other tools: NRRDs from teem's unu (flipped, permuted,
# double, int, int8, ascii, bzip2) and NIfTI files from nifti_tool, each
# rendered as the same data stored plainly, byte for byte; oblique files
# refused unless --ignore-orientation.  Each part skips, saying so, where
# its tool is missing (Debian: teem-apps, nifti-bin).
set -u
A=${ALIGNCTL:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0 skip=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
last() { tail -n 3 err; }
cd "$tmp" || exit 1

# Views that cross every sector, one pitched: any reorder shows.
printf '0\n30 20\n100 -40 10\n200\n290 60\n' >views
frames() { # FILE [options]: the PPM stream of the views, or nothing
	f=$1
	shift
	"$A" render --local --volume "$f" --sampling trilinear --angles views --out - "$@" \
		2>>err || echo "render $f failed: $(cat err)" >&2
}
# FILE REFERENCE WHAT [options]: frames of FILE equal frames of REFERENCE
# (both read with the options).
same() {
	file=$1 ref=$2 what=$3
	shift 3
	frames "$file" "$@" >a.ppm
	frames "$ref" "$@" >b.ppm
	[ -s a.ppm ] && cmp -s a.ppm b.ppm && ok || no "$what: frames differ from $ref's"
}

# A plain volume of 12 x 10 x 8 floats with spacings of their own, raw data
# as it is in memory: every other file holds the same data.
"$A" phantom --kind marschner-lobb --size 12 --out ml.nrrd >/dev/null || no "phantom"
dd if=ml.nrrd of=ml.raw bs=1 skip=$(($(wc -c <ml.nrrd) - 12 * 12 * 12 * 4)) 2>/dev/null
: >plain.raw
z=0
while [ $z -lt 8 ]; do # rows 0..9 of slices 0..7: a 12 x 10 x 8 crop
	dd if=ml.raw bs=$((12 * 4)) skip=$((z * 12)) count=10 2>/dev/null >>plain.raw
	z=$((z + 1))
done
[ "$(wc -c <plain.raw)" -eq $((12 * 10 * 8 * 4)) ] && ok || no "plain.raw"

UNU=$(command -v unu || command -v teem-unu || true)
if [ -z "$UNU" ]; then
	echo "SKIP: unu (Debian teem-apps) not installed: no NRRDs from teem"
	skip=$((skip + 1))
else
	U() { "$UNU" "$@" 2>>err; }
	U make -i plain.raw -t float -s 12 10 8 -spc RAS -dirs "(0.5,0,0) (0,2,0) (0,0,1.5)" \
		-orig "(1,2,3)" -o plain.nrrd && ok || no "unu make: $(last)"
	# Ours, read by teem: space directions and origin as written.
	"$A" phantom --kind dot --size 4 --out dot.nrrd >/dev/null
	U head dot.nrrd | grep -q 'space origin: (0,0,0)' && ok || no "unu head reads not our origin"

	U flip -i plain.nrrd -a 0 -o f0.nrrd && same f0.nrrd plain.nrrd "unu flip -a 0"
	U flip -i plain.nrrd -a 2 | U flip -a 1 -o f12.nrrd && same f12.nrrd plain.nrrd "unu flip -a 2, -a 1"
	U permute -i plain.nrrd -p 2 0 1 -o p.nrrd && same p.nrrd plain.nrrd "unu permute 2 0 1"
	U permute -i plain.nrrd -p 1 0 2 | U flip -a 0 | U flip -a 2 -o pf.nrrd &&
		same pf.nrrd plain.nrrd "unu permute 1 0 2, flips"
	U save -i plain.nrrd -f nrrd -e bzip2 -o bz.nrrd && same bz.nrrd plain.nrrd "bzip2"
	U permute -i plain.nrrd -p 0 2 1 | U save -f nrrd -e bzip2 -o det.nhdr &&
		[ -f det.raw.bz2 ] && same det.nhdr plain.nrrd "detached bzip2, permuted"
	# bzip2 streams cut short or not bzip2 are named; members may follow
	# each other (pbzip2 writes them so).
	n=$(wc -c <bz.nrrd)
	head -c $((n - 30)) bz.nrrd >bzt.nrrd
	"$A" render --local --volume bzt.nrrd --angles views --out - >/dev/null 2>bz.err
	[ $? -eq 1 ] && grep -q 'bzt.nrrd: data: bzip2 stream .*truncated' bz.err && ok ||
		no "truncated bzip2: $(cat bz.err)"
	cp bz.nrrd bzc.nrrd
	printf 'BZx9' | dd of=bzc.nrrd bs=1 seek=$(sed '/^$/q' bz.nrrd | wc -c) conv=notrunc 2>/dev/null
	"$A" render --local --volume bzc.nrrd --angles views --out - >/dev/null 2>bz.err
	[ $? -eq 1 ] && grep -q 'bzc.nrrd: data: corrupt bzip2 stream' bz.err && ok ||
		no "corrupt bzip2: $(cat bz.err)"
	if command -v bzip2 >/dev/null; then
		sed '/^$/q' bz.nrrd >bz2m.nrrd
		head -c 1000 plain.raw | bzip2 >>bz2m.nrrd
		tail -c +1001 plain.raw | bzip2 >>bz2m.nrrd
		same bz2m.nrrd plain.nrrd "two bzip2 members"
	fi
	U convert -i plain.nrrd -t double -o dbl.nrrd && same dbl.nrrd plain.nrrd "double"
	grep -q "note: dbl.nrrd: line .*type 'double' -> f32: exact" err && ok ||
		no "no note of the double's conversion: $(last)"
	# Integers: each as the type it converts to, written by unu too.
	U quantize -i plain.nrrd -b 8 -o q8.nrrd
	U convert -i q8.nrrd -t float -o q8f.nrrd
	U convert -i q8.nrrd -t int -o q8i.nrrd && same q8i.nrrd q8f.nrrd "int"
	U convert -i q8.nrrd -t uint -o q8u.nrrd && same q8u.nrrd q8f.nrrd "uint"
	U 2op - q8.nrrd 128 -t short -o q8s.nrrd
	U convert -i q8s.nrrd -t "signed char" -o q8c.nrrd && same q8c.nrrd q8s.nrrd "int8"
	U save -i q8.nrrd -f nrrd -e ascii -o asc.nrrd && same asc.nrrd q8.nrrd "ascii"
	U flip -i q8c.nrrd -a 1 | U save -f nrrd -e ascii -o ascf.nrrd &&
		same ascf.nrrd q8s.nrrd "ascii int8, flipped"
	# Oblique: refused, naming the field; with the option, lengths only.
	U make -i plain.raw -t float -s 12 10 8 -spc RAS \
		-dirs "(0.3,0.4,0) (-1.6,1.2,0) (0,0,1.5)" -o obl.nrrd
	U make -i plain.raw -t float -s 12 10 8 -sp 0.5 2 1.5 -o len.nrrd
	# unu flip says a flip of a spacings file by a negative spacing.
	U flip -i len.nrrd -a 0 | U flip -a 2 -o lenf.nrrd && grep -aq '^spacings: -0.5 2 -1.5' lenf.nrrd &&
		same lenf.nrrd len.nrrd "unu flip -a 0, -a 2 of spacings (negative spacings)" ||
		no "unu flip of spacings: $(last)"
	# Multi-byte data without endian: refused, as teem refuses it.
	sed '/^endian/d' len.nrrd >noend.nrrd
	"$A" render --local --volume noend.nrrd --angles views --out - >/dev/null 2>noend.err
	[ $? -eq 1 ] && grep -q "noend.nrrd: missing field 'endian'" noend.err && ok || no "no endian: $(cat noend.err)"
	U head noend.nrrd >/dev/null 2>&1 && U save -i noend.nrrd -f nrrd -o /dev/null 2>/dev/null &&
		no "teem read noend.nrrd" || ok
	"$A" render --local --volume obl.nrrd --angles views --out - >/dev/null 2>obl.err
	[ $? -eq 1 ] && grep -q 'obl.nrrd: line .*space directions: axis 0: direction (0.3,0.4,0) is oblique' obl.err &&
		grep -q -- '--ignore-orientation' obl.err && ok || no "oblique: $(cat obl.err)"
	same obl.nrrd len.nrrd "oblique with --ignore-orientation" --ignore-orientation
	grep -q 'note: obl.nrrd: .*taken as lengths only' err && ok || no "no note of the lengths: $(last)"
fi

NT=$(command -v nifti_tool || true)
if [ -z "$NT" ] || [ -z "$UNU" ]; then
	echo "SKIP: nifti_tool (Debian nifti-bin) or unu not installed: no NIfTI files"
	skip=$((skip + 1))
else
	# NAME DATATYPE RAWFILE [-mod_field ...]: a NIfTI-1 file of nifti_tool's
	# header, 12 x 10 x 8, the voxels of RAWFILE after its 352 bytes.
	nii() {
		n=$1 dt=$2 raw=$3
		shift 3
		"$NT" -make_im -prefix "$n.0.nii" -new_dim 3 12 10 8 1 1 1 1 -new_datatype "$dt" \
			>/dev/null 2>>err &&
		"$NT" -mod_hdr -prefix "$n" -infiles "$n.0.nii" -mod_field pixdim '1 0.5 2 1.5 0 0 0 0' \
			"$@" >/dev/null 2>>err &&
		dd if="$raw" of="$n" bs=352 seek=1 conv=notrunc 2>/dev/null || no "nifti_tool $n: $(last)"
	}
	# NAME: the voxels of the NRRD on standard input as unu writes them raw.
	raw() { U save -f nrrd -e raw -o "$1.nhdr" && [ -f "$1.raw" ] || no "unu save $1: $(last)"; }
	nii plain.nii 16 plain.raw && same plain.nii plain.nrrd "NIfTI pixdim only"
	U flip -i plain.nrrd -a 0 | raw flip0
	nii sform.nii 16 flip0.raw -mod_field sform_code 1 -mod_field srow_x '-0.5 0 0 6.5' \
		-mod_field srow_y '0 2 0 2' -mod_field srow_z '0 0 1.5 3' &&
		same sform.nii plain.nrrd "NIfTI sform flipping x"
	gzip -c sform.nii >sform.nii.gz && same sform.nii.gz plain.nrrd "NIfTI .nii.gz"
	# qform: qfac -1 (pixdim[0]) reverses k; b, c, d = 0, 0, 1 turn x and y.
	U flip -i plain.nrrd -a 2 | U flip -a 0 | U flip -a 1 | raw q
	nii qform.nii 16 q.raw -mod_field pixdim '-1 0.5 2 1.5 0 0 0 0' -mod_field qform_code 1 \
		-mod_field quatern_d 1 && same qform.nii plain.nrrd "NIfTI qform with qfac -1, turned"
	U convert -i plain.nrrd -t double | raw d
	nii dbl.nii 64 d.raw && same dbl.nii plain.nrrd "NIfTI float64"
	raw s <q8s.nrrd
	nii slope.nii 4 s.raw -mod_field scl_slope 2 -mod_field scl_inter 256
	U 2op x q8s.nrrd 2 -t float | U 2op + - 256 -t float -o scaled.nrrd
	same slope.nii scaled.nrrd "NIfTI scl_slope 2, scl_inter 256"
	grep -q 'note: slope.nii: datatype INT16, scl_slope 2, scl_inter 256: i16 \* 2 + 256 -> f32: exact' err &&
		ok || no "no note of the scaling: $(last)"
	nii obl.nii 16 plain.raw -mod_field sform_code 2 -mod_field srow_x '0.3 -1.6 0 0' \
		-mod_field srow_y '0.4 1.2 0 0' -mod_field srow_z '0 0 1.5 0'
	"$A" render --local --volume obl.nii --angles views --out - >/dev/null 2>obl.err
	[ $? -eq 1 ] && grep -q 'obl.nii: sform: axis 0: direction (0.3,0.4,0) is oblique' obl.err && ok ||
		no "oblique NIfTI: $(cat obl.err)"
	same obl.nii len.nrrd "oblique NIfTI with --ignore-orientation" --ignore-orientation
	nii t.nii 16 plain.raw -mod_field dim '4 12 10 8 2 1 1 1'
	"$A" render --local --volume t.nii --angles views --out - >/dev/null 2>t.err
	[ $? -eq 1 ] && grep -q 'dim\[4\] is 2' t.err && ok || no "4-D NIfTI: $(cat t.err)"
fi

echo "$pass passed, $fail failed, $skip skipped"
[ "$fail" -eq 0 ]
