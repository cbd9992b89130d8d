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
grep -q 'zip' "$tmp/hdr" && grep -q '(0 0) - (41 41)' "$tmp/hdr" && ok || no "EXR header: $(cat "$tmp/hdr")"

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

# The example scene renders as shipped.
mkdir "$tmp/e"
timeout 120 "$A" render --local --scene "$top/conf/example.scene" --out "$tmp/e/%d.exr" && ok || no "example scene"
[ "$(ls "$tmp/e" | wc -l)" -eq 7 ] && ok || no "example scene frames"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
