#!/bin/sh
# alignctl render --local and phantom from the command line: real NRRD
# files, real EXR frames read back by exrheader, streamed angles, bad input.
set -u
A=${ALIGNCTL:?}
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }

"$A" phantom --kind sphere --size 24 --out "$tmp/s.nrrd" && ok || no "phantom"
head -c 5 "$tmp/s.nrrd" | grep -q NRRD && ok || no "phantom wrote no NRRD"

# Angles from a pipe, with pauses: every line becomes a frame, in order.
mkdir "$tmp/f"
( for a in 0 40 80 120; do echo "$a 10"; sleep 0.2; done ) |
	timeout 60 "$A" render --local --volume "$tmp/s.nrrd" --nodes 3 --sampling bilinear \
	--out "$tmp/f/%03d.exr" 2>"$tmp/err" && ok || no "render from a pipe: $(cat "$tmp/err")"
[ "$(ls "$tmp/f" | wc -l)" -eq 4 ] && ok || no "expected 4 frames, got $(ls "$tmp/f")"
exrheader "$tmp/f/003.exr" >"$tmp/hdr" 2>&1 && ok || no "exrheader rejects the frame"
grep -q 'compression.*run-length' "$tmp/hdr" && grep -q '(0 0) - (41 41)' "$tmp/hdr" && ok ||
	no "EXR header (rle by default): $(cat "$tmp/hdr")"
# On request, zip; an unknown compression is a usage error.
echo 10 | "$A" render --local --volume "$tmp/s.nrrd" --exr-compression zip --out "$tmp/z%d.exr" &&
	exrheader "$tmp/z0.exr" | grep -q 'compression.*zip' && ok || no "--exr-compression zip"
echo 10 | "$A" render --local --volume "$tmp/s.nrrd" --exr-compression lzw --out "$tmp/z%d.exr" \
	2>"$tmp/err"
[ $? -eq 2 ] && grep -q "exr-compression 'lzw'" "$tmp/err" && ok || no "bad compression: $(cat "$tmp/err")"

# Frames do not depend on the number of nodes: byte-identical files.
mkdir "$tmp/g" "$tmp/h"
echo "33 -20 5" >"$tmp/one"
for p in 1 5; do
	"$A" render --local --volume "$tmp/s.nrrd" --nodes $p --partition cyclic --sampling trilinear \
		--light 1,0,1 --angles "$tmp/one" --out "$tmp/g/p$p-%d.exr" || no "render on $p nodes"
done
cmp -s "$tmp/g/p1-0.exr" "$tmp/g/p5-0.exr" && ok || no "1 and 5 nodes give different frames"

# A PPM stream on standard output.
printf '0\n90\n' | "$A" render --local --volume "$tmp/s.nrrd" --size 16x12 --out - >"$tmp/p.ppm" && ok || no "ppm"
[ "$(head -c 2 "$tmp/p.ppm")" = "P6" ] && [ "$(wc -c <"$tmp/p.ppm")" -eq $((2 * (13 + 16 * 12 * 3))) ] && ok ||
	no "PPM stream is $(wc -c <"$tmp/p.ppm") bytes"

# A bad line is named and skipped; the other frames still come; exit 1.
printf '10\nten degrees\n20 95\n30\n' >"$tmp/bad"
"$A" render --local --volume "$tmp/s.nrrd" --angles "$tmp/bad" --out "$tmp/h/%d.exr" 2>"$tmp/err"
[ $? -eq 1 ] && ok || no "bad angles: wrong exit status"
grep -q "bad:2:" "$tmp/err" && grep -q "bad:3:" "$tmp/err" && ok || no "bad lines not named: $(cat "$tmp/err")"
[ -f "$tmp/h/0.exr" ] && [ -f "$tmp/h/1.exr" ] && ok || no "good frames lost after a bad line"

# Bad volumes, options, scenes: a clear error, the right exit status.
printf 'NRRD0004\ntype: float\n' >"$tmp/broken.nrrd"
echo 0 | "$A" render --local --volume "$tmp/broken.nrrd" --out "$tmp/x%d.exr" 2>"$tmp/err"
[ $? -eq 1 ] && grep -q broken.nrrd "$tmp/err" && ok || no "broken NRRD: $(cat "$tmp/err")"
"$A" render --local --volume "$tmp/s.nrrd" --out "$tmp/x%s.exr" </dev/null 2>/dev/null
[ $? -eq 2 ] && ok || no "a %s out pattern must be refused"
"$A" render --local --volume "$tmp/s.nrrd" --sampling cubic --out - </dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "cubic" "$tmp/err" && ok || no "unknown sampling not named"
"$A" render --local --volume "$tmp/s.nrrd" --nodes 99 --out - </dev/null 2>"$tmp/err"
[ $? -eq 1 ] && grep -q "node" "$tmp/err" && ok || no "99 nodes on 24 slices: $(cat "$tmp/err")"
# Yaws next to 0 (tiny, denormal, -0), with pitch and every sampling and
# mode: frames, and no undefined behaviour (make check aborts on any).
printf '1e-30\n-1e-30 30\n1e-300 89.9\n4.9e-324\n-4.9e-324 -60\n2.2e-308\n-0\n-0 -0 -0\n' >"$tmp/tiny"
for s in nearest bilinear trilinear; do
	for m in composite mip; do
		mkdir -p "$tmp/t$s$m"
		"$A" render --local --volume phantom:marschner-lobb:16 --nodes 3 --sampling $s --mode $m \
			--angles "$tmp/tiny" --out "$tmp/t$s$m/%d.exr" 2>"$tmp/err" &&
			[ "$(ls "$tmp/t$s$m" | wc -l)" -eq 8 ] && ok || no "tiny yaws, $s $m: $(cat "$tmp/err")"
	done
done

printf 'volume phantom:dot:8\nsamplng trilinear\n' >"$tmp/s.scene"
"$A" render --local --scene "$tmp/s.scene" --out - </dev/null 2>"$tmp/err"
[ $? -eq 1 ] && grep -q "s.scene:2: unknown setting 'samplng'" "$tmp/err" && ok || no "scene error: $(cat "$tmp/err")"

# Hostile inputs: each refused at once (timeout 10 catches a wait) with an
# error naming the problem; nothing a header claims is allocated.
# bad CODE PATTERN CMD...: exit CODE within 10 s, PATTERN on stderr.
bad() {
	want=$1 pat=$2
	shift 2
	timeout 10 "$@" </dev/null >/dev/null 2>"$tmp/err"
	got=$?
	[ $got -eq "$want" ] && grep -q -- "$pat" "$tmp/err" && ok ||
		no "$* exited $got, wanted $want and '$pat': $(cat "$tmp/err")"
}
mkfifo "$tmp/fifo"
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: raw\ndata file: /dev/zero\n' >"$tmp/zero.nhdr"
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nencoding: raw\ndata file: fifo\n' >"$tmp/fifo.nhdr"
{ printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1024 1024 1536\nencoding: gzip\n\n'
  head -c 100000 /dev/zero | gzip; } >"$tmp/bomb.nrrd"
R="$A render --local --out $tmp/x%d.exr"
bad 1 "data file '/dev/zero' is a character device" $R --volume "$tmp/zero.nhdr"
bad 1 "data file '.*fifo' is a FIFO" $R --volume "$tmp/fifo.nhdr"
bad 1 "is a FIFO, not a regular file" $R --volume "$tmp/fifo"
bad 1 "transfer function '.*fifo' is a FIFO" $R --volume "$tmp/s.nrrd" --tf "$tmp/fifo"
bad 1 "fifo is a FIFO, not a regular file" $R --scene "$tmp/fifo"
# A scene line holding a NUL byte is named as one, not as too long.
printf 'zoom 1\nsize 3\0x3\nzoom 2\n' >"$tmp/nul.scene"
bad 1 "nul.scene:2: a NUL byte in the line" $R --scene "$tmp/nul.scene"
{ printf 'zoom 1\n'; head -c 5000 /dev/zero | tr '\0' ' '; echo; } >"$tmp/long.scene"
bad 1 "long.scene:2: line longer than 4094 bytes" $R --scene "$tmp/long.scene"
bad 1 "need 1610612736 bytes, more than the 1073741824 allowed (--max-volume)" $R --volume "$tmp/bomb.nrrd"
bad 1 "need 13824 bytes, more than the 4096 allowed (--max-volume)" $R --volume "$tmp/s.nrrd" --max-volume 4K
bad 1 "exceed the limit of 1073741824 bytes" $R --volume phantom:sphere:4000
bad 1 "exceed the limit" $R --volume "$tmp/x.raw" --raw 2000,2000,2000,u8
# 40 KB as 2x1x20000: a 20000x20000 torus, 400 MB, past a 100M limit.
head -c 40000 /dev/zero > "$tmp/thin.raw"
bad 1 "2x1x20000 is stored as a 20000x20000 torus of 1-voxel cells, 4e+08 bytes" \
	$R --volume "$tmp/thin.raw" --raw 2,1,20000,u8 --max-volume 100M
bad 2 "NX '-1' is not a whole number from 1 to 1073741824" $R --volume "$tmp/x.raw" --raw -1,16,16,u8
bad 2 "'junk' after the type: only 'big' may follow it" $R --volume "$tmp/x.raw" --raw 16,16,16,u8,junk
bad 2 "want NX,NY,NZ,TYPE\[,big\], not over 5 fields" $R --volume "$tmp/x.raw" --raw 16,16,16,u8,big,1
bad 1 "is a FIFO, not a regular file" "$A" submit --ring "$tmp/fifo" --phantom sphere
bad 1 "is a FIFO, not a regular file" "$A" align --local --nodes 2 --volume "$tmp/fifo" --raw 8,8,8,u8 --angles -
bad 1 "NZ .16x. is not a whole number" "$A" submit --ring "$tmp/fifo" --volume "$tmp/x.raw" --raw 16,16,16x,u8

# phantom writes the format its --out names: NIfTI through niftilib renders
# as the NRRD does; other names are refused.
printf '0\n30 20\n100 -40 10\n' >"$tmp/views"
for f in ml.nrrd ml.nii ml.nii.gz ml.nhdr; do
	"$A" phantom --kind marschner-lobb --size 12 --out "$tmp/$f" || no "phantom --out $f"
	"$A" render --local --volume "$tmp/$f" --angles "$tmp/views" --out - >"$tmp/$f.ppm" 2>"$tmp/err" ||
		no "render $f: $(cat "$tmp/err")"
done
head -c 348 "$tmp/ml.nii" | tail -c 4 | grep -q 'n+1' && ok || no "ml.nii is no NIfTI-1 file"
for f in ml.nii ml.nii.gz ml.nhdr; do
	[ -s "$tmp/$f.ppm" ] && cmp -s "$tmp/$f.ppm" "$tmp/ml.nrrd.ppm" && ok || no "$f renders unlike ml.nrrd"
done
bad 2 "want a .nrrd, .nhdr, .nii or .nii.gz name" "$A" phantom --kind sphere --size 8 --out "$tmp/x.nii.bak"
# A .nii.gz smaller than a NIfTI header is still whole.
"$A" phantom --kind chiral --size 32 --out "$tmp/small.nii.gz" 2>"$tmp/err" && ok ||
	no "phantom --out small.nii.gz: $(cat "$tmp/err")"
# NIfTI that niftilib would mend without a word: refused, the field named.
# FILE OFFSET BYTES: bytes (printf escapes) written into FILE at OFFSET.
patch() { cp "$tmp/ml.nii" "$tmp/$1"; printf "$3" | dd of="$tmp/$1" bs=1 seek="$2" conv=notrunc 2>/dev/null; }
patch low.nii 108 '\000\000\310\102'                       # vox_offset 100
patch frac.nii 108 '\000\100\260\103'                      # vox_offset 352.5
patch huge.nii 108 '\312\362\111\161'                      # vox_offset 1e30
patch qnan.nii 260 '\000\000\300\177'                      # quatern_c NaN
printf '\000\000' | dd of="$tmp/qnan.nii" bs=1 seek=254 conv=notrunc 2>/dev/null # sform_code 0
patch snan.nii 300 '\000\000\200\177'                      # srow_y[1] inf
patch dim0.nii 40 '\000\000'                               # dim[0] 0
bad 1 "low.nii: vox_offset 100: the voxels of a .nii start at a whole byte offset of 352" \
	$R --volume "$tmp/low.nii"
bad 1 "frac.nii: vox_offset 352.5" $R --volume "$tmp/frac.nii"
bad 1 "huge.nii: vox_offset 1e+30" $R --volume "$tmp/huge.nii"
bad 1 "qnan.nii: qform (qform_code 1): quatern_c is nan" $R --volume "$tmp/qnan.nii"
bad 1 "snan.nii: sform (sform_code 1): srow_y\[1\] is inf" $R --volume "$tmp/snan.nii"
bad 1 "dim0.nii: dim\[0\] is 0: a NIfTI file's number of dimensions is 1..7" \
	$R --volume "$tmp/dim0.nii"
# --max-volume bounds NIfTI as it bounds NRRD, before anything is read.
bad 1 "12x12x12 of FLOAT32 need 6912 bytes, more than the 4096 allowed (--max-volume)" \
	$R --volume "$tmp/ml.nii" --max-volume 4K
patch huge.nii 42 '\000\004\000\004\000\006'               # dim 1024 1024 1536
bad 1 "huge.nii: 1024x1024x1536 of FLOAT32 need 6442450944 bytes, more than the 1073741824 allowed" \
	$R --volume "$tmp/huge.nii"
# Angle lines: a NUL is named, a line of 300 MB is cut off after 4096
# bytes (memory stays small) and the lines after it are still read.
printf '10\0junk\n20\n' | "$A" render --local --volume "$tmp/s.nrrd" --out "$tmp/x%d.exr" 2>"$tmp/err"
[ $? -eq 1 ] && grep -q -- '-:1: column 3: a NUL byte' "$tmp/err" && [ -f "$tmp/x0.exr" ] && ok ||
	no "NUL in an angle line: $(cat "$tmp/err")"
printf '10\0\n' | "$A" align --local --nodes 2 --phantom ramp --size 8 --angles - >/dev/null 2>"$tmp/err"
[ $? -eq 1 ] && grep -q -- '-:1: column 3: a NUL byte' "$tmp/err" && ok || no "align: NUL: $(cat "$tmp/err")"
rm -f "$tmp"/x*.exr
{ head -c 300000000 /dev/zero | tr '\0' ' '; printf '\n30\n'; } >"$tmp/long"
if [ -x /usr/bin/time ]; then
	/usr/bin/time -f '%M' -o "$tmp/rss" "$A" render --local --volume "$tmp/s.nrrd" --angles "$tmp/long" \
		--out "$tmp/x%d.exr" 2>"$tmp/err"
	rc=$?
	kb=$(tail -1 "$tmp/rss")
else
	"$A" render --local --volume "$tmp/s.nrrd" --angles "$tmp/long" --out "$tmp/x%d.exr" 2>"$tmp/err"
	rc=$? kb=0
fi
[ $rc -eq 1 ] && grep -q 'long:1: line longer than 4096 bytes' "$tmp/err" && [ -f "$tmp/x0.exr" ] &&
	[ "$kb" -lt 200000 ] && ok || no "a 300 MB angle line: rc $rc, $kb kB: $(cat "$tmp/err")"
rm -f "$tmp/long"

# The example scene renders as shipped.
mkdir "$tmp/e"
timeout 120 "$A" render --local --scene "$top/conf/example.scene" --out "$tmp/e/%d.exr" && ok || no "example scene"
[ "$(ls "$tmp/e" | wc -l)" -eq 7 ] && ok || no "example scene frames"

# ^C mid-stream: the frames rendered are written whole, no temporary file
# is left, and the exit status is the signal's.
mkdir "$tmp/int"
( i=0; while [ $i -lt 400 ]; do echo $i; i=$((i + 1)); done ) |
	"$A" render --local --volume phantom:marschner-lobb:48 --sampling trilinear \
	--exr-compression piz --out "$tmp/int/%d.exr" 2>/dev/null &
pid=$!
i=0
while [ -z "$(ls "$tmp/int")" ] && [ $i -lt 100 ]; do sleep 0.05; i=$((i + 1)); done
kill -INT $pid
wait $pid
rc=$?
left=$(ls "$tmp/int" | grep -c tmp)
[ $rc -eq 130 ] && [ "$left" -eq 0 ] && ok || no "SIGINT: rc $rc, $left temporary files"
for f in "$tmp/int"/*.exr; do exrheader "$f" >/dev/null 2>&1 || no "SIGINT left a broken $f"; done

# A transfer-function error names the file once.
printf '0 0 0 0 0\n1 1 1 1 1.0000001\n' > "$tmp/bad.tf"
echo 0 | "$A" render --local --volume "$tmp/s.nrrd" --tf "$tmp/bad.tf" --out - 2>"$tmp/err" >/dev/null
[ "$(grep -o 'bad.tf' "$tmp/err" | wc -l)" -eq 1 ] && grep -q 'a 1.0000001 is outside' "$tmp/err" &&
	ok || no "tf error: $(cat "$tmp/err")"

# --- render --interactive (scripted streams: tests/pacedlib.sh).  A
# preview while the stream moves, its full frame once it pauses or ends;
# --stats and the EXR attribute alignQuality say which.
. "$top/tests/pacedlib.sh"
V="--volume $tmp/s.nrrd --nodes 2 --sampling trilinear --light 1,0,1 --exr-compression none --stats"
mkdir "$tmp/ia" "$tmp/ib" "$tmp/ic" "$tmp/id"
paced_feed held "$tmp/ia" | timeout 60 "$A" render --local --interactive --pause 3600 $V \
	--out "$tmp/ia/%02d.exr" 2>"$tmp/ia.err" && ok || no "interactive: $(cat "$tmp/ia.err")"
[ "$(paced_levels "$tmp/ia.err")" = "8 preview 8 full " ] && [ "$(ls "$tmp/ia")" = "08.exr
pre08.exr" ] && ok || no "interactive, held: $(paced_levels "$tmp/ia.err") / $(ls "$tmp/ia")"
exrheader "$tmp/ia/pre08.exr" | grep -q 'alignQuality (type string): "preview"' &&
	exrheader "$tmp/ia/08.exr" | grep -q 'alignQuality (type string): "full"' && ok ||
	no "alignQuality: $(exrheader "$tmp/ia/08.exr" | grep -i quality)"
# The full frame is a plain render's pixels, bit for bit (uncompressed
# scanlines: the file's last 42 * (8 + 42 * 16) bytes); the preview is not.
echo "40 10" | "$A" render --local $V --out "$tmp/id/%02d.exr" 2>/dev/null
px=$((42 * (8 + 42 * 16)))
tail -c $px "$tmp/ia/08.exr" >"$tmp/id/a" && tail -c $px "$tmp/id/00.exr" >"$tmp/id/b" &&
	cmp -s "$tmp/id/a" "$tmp/id/b" && ok || no "interactive: the full frame differs from a plain render"
tail -c $px "$tmp/ia/pre08.exr" | cmp -s - "$tmp/id/b" && no "the preview is the full frame" || ok
# Half the rays, nearest, unlit: fewer samples.
set -- $(sed -n 's/^frame 8 [a-z]* .*(\([0-9]*\) samples.*/\1/p' "$tmp/ia.err")
[ $# -eq 2 ] && [ $(($1 * 3)) -lt $(($2 * 2)) ] && ok || no "preview samples $1 against $2"
# A pause: the full frame once it passed, then the next burst.
paced_feed pause "$tmp/ib" | timeout 60 "$A" render --local --interactive --pause 0.2 $V \
	--out "$tmp/ib/%02d.exr" 2>"$tmp/ib.err"
[ "$(paced_levels "$tmp/ib.err")" = "8 preview 8 full 10 preview 10 full " ] && ok ||
	no "interactive, a pause: $(paced_levels "$tmp/ib.err") $(grep -v '^frame' "$tmp/ib.err")"
# Views all there at once and the end: the last one only, at full level.
paced_burst 9 0 >"$tmp/ic.ang"
"$A" render --local --interactive $V --angles "$tmp/ic.ang" --out "$tmp/ic/%02d.exr" 2>"$tmp/ic.err"
[ "$(paced_levels "$tmp/ic.err")" = "8 full " ] && cmp -s "$tmp/ic/08.exr" "$tmp/ia/08.exr" && ok ||
	no "interactive, all at once: $(paced_levels "$tmp/ic.err")"
"$A" render --mpi --interactive --volume "$tmp/s.nrrd" --out - </dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "interactive is for --local and --ring" "$tmp/err" && ok || no "--mpi --interactive: $(cat "$tmp/err")"
"$A" render --local --interactive --pause -1 --volume "$tmp/s.nrrd" --out - </dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q "pause '-1'" "$tmp/err" && ok || no "--pause -1: $(cat "$tmp/err")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
