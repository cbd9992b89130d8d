#!/bin/sh
# Pictures anyone can open: --out picks EXR, PNG or PPM by extension and
# refuses anything else; the 8-bit outputs are sRGB over the background
# (known bytes from a volume that is opaque 0.5 grey at once); missing
# directories are made.  --tf reads ParaView's JSON presets: the same
# frames as the same transfer function written as text.
set -u
A=${ALIGNCTL:?}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }

# byte N of file F, as a decimal number
byte() { od -An -tu1 -j"$2" -N1 "$1" | tr -d ' '; }
# pixel I,J of a 16-wide P6 file with a 13-byte header: "R G B"
pix() { o=$((13 + ($3 * 16 + $2) * 3)); echo "$(byte "$1" $o) $(byte "$1" $((o + 1))) $(byte "$1" $((o + 2)))"; }

# 8^3 voxels of 0, and a transfer function that makes them opaque linear
# 0.5 grey: every ray inside the volume is that colour at its first sample.
head -c 512 /dev/zero >"$tmp/z.raw"
echo "0 0.5 0.5 0.5 1" >"$tmp/grey.tf"
R() { "$A" render --local --volume "$tmp/z.raw" --raw 8,8,8,u8 --tf "$tmp/grey.tf" --size 16x16 "$@"; }

# The stream: sRGB, over the background (linear 0, 0, 1 is 0, 0, 255).
echo 0 | R --background 0,0,1 --out - >"$tmp/s.ppm" 2>"$tmp/err" && ok || no "stream: $(cat "$tmp/err")"
[ "$(head -c 13 "$tmp/s.ppm")" = "$(printf 'P6\n16 16\n255\n')" ] && ok || no "stream header"
[ "$(pix "$tmp/s.ppm" 8 8)" = "188 188 188" ] && ok || no "stream: 0.5 grey is $(pix "$tmp/s.ppm" 8 8), want 188 (sRGB)"
[ "$(pix "$tmp/s.ppm" 0 0)" = "0 0 255" ] && ok || no "stream: background is $(pix "$tmp/s.ppm" 0 0)"
# A background of linear 0.5 shows as 188 too.
echo 0 | R --background 0.5,0.5,0.5 --out - >"$tmp/s2.ppm" && [ "$(pix "$tmp/s2.ppm" 0 0)" = "188 188 188" ] &&
	ok || no "background 0.5: $(pix "$tmp/s2.ppm" 0 0)"

# A .ppm file holds the stream's bytes, in directories made as needed.
echo 0 | R --background 0,0,1 --out "$tmp/p/q/r/%d.ppm" 2>"$tmp/err" && ok || no "ppm file: $(cat "$tmp/err")"
cmp -s "$tmp/s.ppm" "$tmp/p/q/r/0.ppm" && ok || no "the .ppm file differs from the stream"

# PNG: the signature, 16 x 16, 8-bit RGBA (bytes are checked in test_frameout).
printf '0\n90\n' | R --out "$tmp/n/e/s/t/f%02d.png" 2>"$tmp/err" && ok || no "png: $(cat "$tmp/err")"
[ -f "$tmp/n/e/s/t/f01.png" ] && ok || no "png frames: $(ls -R "$tmp/n" 2>&1)"
[ "$(od -An -tx1 -N8 "$tmp/n/e/s/t/f00.png" | tr -d ' ')" = 89504e470d0a1a0a ] && ok || no "not a PNG"
[ "$(byte "$tmp/n/e/s/t/f00.png" 19) $(byte "$tmp/n/e/s/t/f00.png" 23) $(byte "$tmp/n/e/s/t/f00.png" 24) $(byte "$tmp/n/e/s/t/f00.png" 25)" = "16 16 8 6" ] &&
	ok || no "PNG header"
[ -z "$(find "$tmp/n" -name '*.tmp-*')" ] && ok || no "temporary files left"

# EXR stays linear and premultiplied: the background changes nothing.
echo 0 | R --out "$tmp/e%d.exr" && echo 0 | R --background 1,0,0 --out "$tmp/b%d.exr" &&
	cmp -s "$tmp/e0.exr" "$tmp/b0.exr" && ok || no "EXR depends on --background"

# Other extensions, or none: a usage error naming the pattern and the choices.
for bad in "frame%d.jpg" "frame%d" "f%d.png.gz"; do
	echo 0 | R --out "$tmp/$bad" 2>"$tmp/err" >/dev/null
	[ $? -eq 2 ] && grep -qF "$tmp/$bad" "$tmp/err" && grep -q '\.exr, \.png or \.ppm' "$tmp/err" &&
		ok || no "--out $bad: $(cat "$tmp/err")"
done
[ -z "$(ls "$tmp" | grep '^frame')" ] && ok || no "a refused pattern wrote something"
printf 'volume phantom:dot:8\nout x%%d.bmp\n' >"$tmp/s.scene"
"$A" render --local --scene "$tmp/s.scene" </dev/null 2>"$tmp/err"
[ $? -eq 1 ] && grep -q "s.scene:2: out '.*x%d.bmp'" "$tmp/err" && ok || no "scene out: $(cat "$tmp/err")"
# A file where a directory is needed: named as no directory (not "File
# exists"), before any frame.
: >"$tmp/file"
for d in "$tmp/file" /dev/full; do
	echo 0 | R --out "$d/%d.png" 2>"$tmp/err"
	[ $? -eq 1 ] && grep -q "^alignctl: $d (for $d/0.png) is a .*, not a directory$" "$tmp/err" &&
		ok || no "dir over a file: $(cat "$tmp/err")"
done

# A ParaView preset, as its Export writes one, and the same function as
# text: colour and opacity points merged where either has one.
cat >"$tmp/glow.json" <<'JSON'
[
   {
      "ColorSpace" : "RGB",
      "Name" : "glow",
      "NanColor" : [ 1, 1, 0 ],
      "Points" : [ 0, 0, 0.5, 0, 0.5, 0.25, 0.5, 0, 1, 0.75, 0.5, 0 ],
      "RGBPoints" : [ 0, 0, 0, 1, 0.25, 0, 1, 0, 0.75, 1, 0.5, 0 ]
   }
]
JSON
cat >"$tmp/glow.tf" <<'TF'
0    0    0    1  0
0.25 0    1    0  0.125
0.5  0.5  0.75 0  0.25
0.75 1    0.5  0  0.5
1    1    0.5  0  0.75
TF
cp "$tmp/glow.json" "$tmp/glow.preset"  # no extension: read by its first byte
for tf in glow.tf glow.json glow.preset; do
	echo "30 20" | "$A" render --local --volume phantom:marschner-lobb:24 --sampling trilinear \
		--tf "$tmp/$tf" --out "$tmp/j/$tf%d.exr" 2>"$tmp/err" || no "--tf $tf: $(cat "$tmp/err")"
done
cmp -s "$tmp/j/glow.tf0.exr" "$tmp/j/glow.json0.exr" && cmp -s "$tmp/j/glow.tf0.exr" "$tmp/j/glow.preset0.exr" &&
	ok || no "the ParaView preset renders other frames than the same function as text"
sed 's/"RGB"/"Diverging"/' "$tmp/glow.json" >"$tmp/div.json"
echo 0 | "$A" render --local --volume phantom:marschner-lobb:24 --tf "$tmp/div.json" --out "$tmp/j/d%d.exr" 2>"$tmp/err" &&
	grep -q "note: .*div.json: ColorSpace 'Diverging' is interpolated in RGB" "$tmp/err" && ok ||
	no "non-RGB colour space: $(cat "$tmp/err")"
# Bad JSON: the file, line and column.
sed '5s/\]/,]/' "$tmp/glow.json" >"$tmp/bad.json"
echo 0 | "$A" render --local --volume phantom:marschner-lobb:24 --tf "$tmp/bad.json" --out - 2>"$tmp/err" >/dev/null
[ $? -eq 1 ] && grep -q "bad.json:5:[0-9]*: " "$tmp/err" && ok || no "bad JSON: $(cat "$tmp/err")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
