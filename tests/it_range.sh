#!/bin/sh
# Extreme numbers on render's command line: a frame that can be computed is
# the one of ordinary numbers (finite: the writers refuse NaN and
# infinity), and one that cannot is refused with a message naming the
# option.
set -u
A=${ALIGNCTL:?}
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
R="$A render --local --volume phantom:marschner-lobb:12 --size 24x24 --sampling trilinear"
frame() { # NAME OPTION...: one frame (yaw 30, pitch 20) as PPM into $tmp/NAME
	name=$1; shift
	echo "30 20 0" | $R "$@" --out - >"$tmp/$name" 2>"$tmp/err" && ok ||
		no "$*: exited $?: $(cat "$tmp/err")"
}
refused() { # WORD OPTION...: exit 1, the message holding WORD
	word=$1; shift
	echo "30 20 0" | $R "$@" --out - >/dev/null 2>"$tmp/err"
	got=$?
	[ "$got" -ne 0 ] && grep -q -- "$word" "$tmp/err" && ok ||
		no "$*: exited $got, no '$word' in: $(cat "$tmp/err")"
}
# Spacing s, opacity unit s, zoom 1/s: the frame of s = 1.
frame ref
for e in -300 -155 155 300 307; do
	frame "s$e" --spacing "1e$e,1e$e,1e$e" --opacity-unit "1e$e" --zoom "1e$((-e))"
	cmp -s "$tmp/ref" "$tmp/s$e" && ok || no "spacing 1e$e: not the frame of spacing 1"
done
refused --opacity-unit --spacing 1e-300,1e-300,1e-300 --opacity-unit 1e300
refused --spacing --spacing 1.5e308,1.5e308,1.5e308
refused --zoom --spacing 1e-300,1e-300,1e-300 --opacity-unit 1e-300 --zoom 1e-300
# Blinn-Phong's coefficients are in [0, 1] (VTK's), the power in [0, 1e4]:
# else a usage error naming --shading and the range, before rendering.
for v in 1e200,0,0,20 5,5,5,20 -0.1,0.7,0.3,20 0.3,0.7,1.5,20 0.3,0.7,0.3,1e300 \
	0.3,0.7,0.3,-1; do
	echo "30 20 0" | $R --light 1,0,0 --shading "$v" --out - >/dev/null 2>"$tmp/err"
	got=$?
	[ "$got" -eq 2 ] && grep -q -- "shading '$v'.*\[0, 1" "$tmp/err" && ok ||
		no "--shading $v: exited $got: $(cat "$tmp/err")"
done
frame shade-edge --light 1,0,0 --shading 0,1,1,1e4
frame shade-zero --light 1,0,0 --shading 0,0,0,0
# A light is a direction, whatever its length.
frame light --light 0.3,-0.5,1
for e in -300 -200 200 300; do
	frame "light$e" --light "0.3e$e,-0.5e$e,1e$e"
	cmp -s "$tmp/light" "$tmp/light$e" && ok || no "--light scaled by 1e$e is another light"
done
# Messages that say what is wrong and what to do: a volume without a
# finite value needs --tf; a default frame size past the limit, --size.
for k in nan inf; do # eight f32 voxels, little-endian
	[ $k = nan ] && b='\300' || b='\200'
	printf "\\000\\000$b\\177%.0s" 1 2 3 4 5 6 7 8 >"$tmp/$k.raw"
	echo 0 | "$A" render --local --volume "$tmp/$k.raw" --raw 2,2,2,f32 --out - \
		>/dev/null 2>"$tmp/err"
	[ $? -eq 1 ] && grep -q "no finite value.*give --tf" "$tmp/err" && ok ||
		no "an all-$k volume: $(cat "$tmp/err")"
done
for sp in 1e-6,1,1e6 1e-6,1e-6,1e-6; do
	echo 0 | "$A" render --local --volume phantom:sphere:8 --spacing $sp --out - \
		>/dev/null 2>"$tmp/err"
	[ $? -eq 1 ] && grep -q "default frame size.*give --size" "$tmp/err" && ok ||
		no "--spacing $sp without --size: $(cat "$tmp/err")"
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
