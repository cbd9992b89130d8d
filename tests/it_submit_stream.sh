#!/bin/sh
# Submits stream the file (alignctl(1), submit): on rings of 1, 2 and 4
# alignd on 127.0.0.1, slab and cyclic, volumes sent a window of z-planes
# at a time -- an attached raw NRRD, a detached gzip one, one with x and y
# flipped by its space directions (applied plane by plane), a raw file --
# and one whose z is reversed (read whole, with a note) render
# bit-identical to render --local of the same file, in windows of a few
# planes (--window) so that every slice comes in pieces.  A 128 MiB raw file
# goes with --max-volume 8M (never read whole) and the client's maximum
# resident set stays below 64 MB (/usr/bin/time, when installed).  Every
# wait is bounded and every daemon is killed on exit.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_submit_stream 60
START=$(date +%s)

# The volumes: 40 x 36 x 44 so that no axis is mistaken for another.
ctl phantom --kind marschner-lobb --size 40 --out "$T/ml.nrrd" > /dev/null &&
	ctl phantom --kind marschner-lobb --size 40 --gzip --out "$T/gz.nhdr" > /dev/null &&
	ctl phantom --kind chiral --size 40 --out "$T/ch.nhdr" > /dev/null || fail "phantoms"
# flip.nhdr: x and y reversed; zflip.nhdr: z reversed -- over ch.raw.
for f in "flip (-1,0,0) (0,-1,0) (0,0,1)" "zflip (1,0,0) (0,1,0) (0,0,-1)"; do
	set -- $f
	printf 'NRRD0004\ntype: uint8\ndimension: 3\nspace: 3D-right-handed\nsizes: 40 40 40\nspace directions: %s %s %s\nencoding: raw\ndata file: ch.raw\n\n' \
		"$2" "$3" "$4" > "$T/$1.nhdr"
done
cp "$T/ch.raw" "$T/vol.raw"
printf '0 0 0 0 0\n0.3 0.2 0.4 0.9 0\n0.6 1 0.8 0.3 0.8\n255 1 1 1 1\n' > "$T/tf"
printf '0 10\n70 -20\n200 30\n' > "$T/angles"
OPTS="--tf $T/tf --sampling trilinear"
vol_args() {
	case $1 in
	raw) echo "--volume $T/vol.raw --raw 40,40,40,u8" ;;
	ml) echo "--volume $T/ml.nrrd" ;;
	*) echo "--volume $T/$1.nhdr" ;;
	esac
}
VOLS="ml gz flip zflip raw"
for v in $VOLS; do
	mkdir -p "$T/local_$v"
	# shellcheck disable=SC2046
	ctl render --local --nodes 2 $(vol_args $v) $OPTS --angles "$T/angles" \
		--out "$T/local_$v/%d.exr" 2> "$T/local_$v.err" || fail "render --local $v: $(cat "$T/local_$v.err")"
done
cmp -s "$T/local_flip/0.exr" "$T/local_zflip/0.exr" && fail "the flips made no difference"

# Windows of 3 planes (the last one short), pieces of 3 rows.
W=4800
RING_EXTRA="max-volume 256M"
for p in 1 2 4; do
	start_ring r$p $p || { fail "ring of $p"; continue; }
	d=$T/r$p
	for part in slab cyclic; do
		good=""
		for v in $VOLS; do
			# shellcheck disable=SC2046
			ctl submit --ring "$d/ring.conf" $(vol_args $v) --partition $part --sampling trilinear --window $W \
				> /dev/null 2> "$d/$v.err" || { fail "$p nodes $part: submit $v: $(cat "$d/$v.err")"; continue; }
			mkdir -p "$d/$part.$v"
			ctl render --ring "$d/ring.conf" $OPTS --angles "$T/angles" \
				--out "$d/$part.$v/%d.exr" 2>> "$d/$v.err" || { fail "$p nodes $part: render $v"; continue; }
			same=1
			for f in "$T/local_$v"/*.exr; do cmp -s "$f" "$d/$part.$v/$(basename "$f")" || same=0; done
			[ $same -eq 1 ] && good="$good $v" || fail "$p nodes $part: $v differs from render --local"
		done
		ok "$p nodes, $part: frames bit-identical to render --local for$good"
	done
	[ $p -eq 4 ] || kill $(cat "$d"/n*.pid) 2> /dev/null
done
grep -q 'read whole' "$T/r1/zflip.err" && ok "a reversed z is read whole, saying so: $(grep -m1 'read whole' "$T/r1/zflip.err" | cut -c1-120)" ||
	fail "zflip: no note: $(cat "$T/r1/zflip.err")"
grep -q 'read whole' "$T/r1/flip.err" && fail "x and y flips were read whole: $(cat "$T/r1/flip.err")"

# A volume 16 times --max-volume: streamed, the client's memory bounded.
truncate -s 128M "$T/big.u8"
d=$T/r4
if [ -x /usr/bin/time ]; then
	/usr/bin/time -f '%M' -o "$T/big.rss" timeout 60 "$ALIGNCTL" submit --ring "$d/ring.conf" \
		--volume "$T/big.u8" --raw 512,512,512,u8 --max-volume 8M > /dev/null 2> "$T/big.err" &&
		kb=$(tail -n 1 "$T/big.rss") && [ "$kb" -lt 65536 ] &&
		ok "128 MiB raw with --max-volume 8M: submitted, client max RSS $((kb / 1024)) MB" ||
		fail "big submit: $(cat "$T/big.err" "$T/big.rss")"
else
	ctl submit --ring "$d/ring.conf" --volume "$T/big.u8" --raw 512,512,512,u8 --max-volume 8M \
		> /dev/null 2> "$T/big.err" && ok "128 MiB raw with --max-volume 8M: submitted (no /usr/bin/time: RSS not checked)" ||
		fail "big submit: $(cat "$T/big.err")"
fi

echo "it_submit_stream: $FAILS failures in $(( $(date +%s) - START )) s"
[ "$FAILS" -eq 0 ]
