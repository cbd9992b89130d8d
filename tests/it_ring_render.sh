#!/bin/sh
# Rendering over rings of 1 to 5 alignd processes on 127.0.0.1: every frame
# bit for bit the frame of `alignctl render --local` with the same settings
# and node count, through all four major-axis switches with pitch, roll and
# zoom; alignment bytes per link as the library counts them; angles from a
# pipe with pauses; --latest skipping but never reordering; a client leaving
# mid-stream; two streams at once on one entry; a killed node named within
# seconds; a restarted node serving again once the volume is back.  Every
# wait is bounded and every daemon is killed on exit.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_ring_render 30

START=$(date +%s)
ctl phantom --kind marschner-lobb --size 18 --out "$T/ml.nrrd" || fail "phantom"
cat > "$T/tf" <<'TF'
0 0 0 0 0
0.4 0.1 0.3 0.9 0
0.5 0.3 0.7 1 0.5
0.6 1 0.8 0.3 0.86
1 1 1 1 0.98
TF
OPTS="--tf $T/tf --sampling trilinear --light 1,1,-1 --light -1,0,0"

# Through 45, 135, 225, 315 and back, with pitch; a roll, a pitch and a
# zoom-free repeat that need no alignment; a steep pitch (rays along y).
cat > "$T/angles" <<'ANG'
# yaw pitch roll
0 10
30 20
44 20
45 20
46 20
46 20 30
46 -5 30
90 -30
134.5 10
135 10
136 10
180 0
224 40
225 40
226.5 40
270 -20
300 75
314 15
315 15
316 15
359 0
360 0 10
ANG
# The yaws that go round the ring: each view whose yaw or pitch changed.
awk '!/^#/ && ($1 != y || $2 != p) {print $1; y = $1; p = $2}' "$T/angles" > "$T/yaws"

# check NAME P ENTRY [PARTITION]: render on the ring and locally, compare.
check() {
	name=$1 p=$2 entry=$3 part=${4:-slab}
	d=$T/$name
	mkdir -p "$d/ring" "$d/local"
	if ! ctl render --ring "$d/ring.conf" --node "$entry" --volume "$T/ml.nrrd" $OPTS \
		--partition "$part" --angles "$T/angles" --out "$d/ring/%03d.exr" --stats \
		2> "$d/ring.stats"; then
		fail "$name: render --ring: $(grep -v '^ *\(frame\|node\)' "$d/ring.stats" | head -3)"
		return
	fi
	ctl render --local --nodes "$p" --partition "$part" --volume "$T/ml.nrrd" $OPTS \
		--angles "$T/angles" --out "$d/local/%03d.exr" --stats 2> "$d/local.stats" ||
		fail "$name: render --local: $(head -3 "$d/local.stats")"
	n=0 same=0
	for f in "$d/local"/*.exr; do
		n=$((n + 1))
		cmp -s "$f" "$d/ring/$(basename "$f")" && same=$((same + 1))
	done
	[ "$n" -eq 22 ] && [ "$same" -eq "$n" ] &&
		ok "$name: $same frames bit-identical to render --local --nodes $p" ||
		fail "$name: $same of $n frames identical"
	# The same work: bytes, rounds, samples (times aside).
	strip='s/ [0-9.]* ms//g'
	grep '^frame' "$d/ring.stats" | sed "$strip" > "$d/ring.work"
	sed "$strip" "$d/local.stats" > "$d/local.work"
	if cmp -s "$d/ring.work" "$d/local.work"; then
		ok "$name: stages, bytes, rounds and samples as render --local"
	else
		fail "$name: stats differ"
		diff "$d/ring.work" "$d/local.work" | head -6
	fi
	# Bytes on each link, as the library's plans count them.
	ctl align --local --nodes "$p" --partition "$part" --volume "$T/ml.nrrd" --pad 3 \
		--angles "$T/yaws" | grep '^  node' > "$d/model" || fail "$name: align --local"
	sed -n 's/^\(  node [0-9]* right [0-9]* left [0-9]*\) tiles [0-9]* [0-9]*$/\1/p' "$d/ring.stats" > "$d/links"
	cmp -s "$d/links" "$d/model" && [ -s "$d/links" ] &&
		ok "$name: bytes per link equal align_plan's accounting ($(wc -l < "$d/links") node-views)" ||
		fail "$name: bytes per link differ from the library's"
}

start_ring r1 1 && check r1 1 0 && stop_ring r1
start_ring r2 2 && check r2 2 1 && stop_ring r2
start_ring r3 3 && check r3 3 2 cyclic && stop_ring r3
start_ring r5 5 && check r5 5 3 && stop_ring r5
start_ring r4 4 && check r4 4 0

d=$T/r4
# --- yaws next to 0 (tiny, denormal, -0): the frames of --local, and no
# undefined behaviour in any node (make check's daemons abort on one)
printf '1e-30\n-1e-30 30\n1e-300\n4.9e-324 10\n-4.9e-324\n2.2e-308 -45\n-0\n-0 -0 -0\n' > "$T/tiny"
mkdir -p "$d/tiny" "$d/tinyl"
ctl render --ring "$d/ring.conf" $OPTS --angles "$T/tiny" --out "$d/tiny/%d.exr" 2> "$d/tiny.err" ||
	fail "tiny yaws on the ring: $(cat "$d/tiny.err")"
ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS --angles "$T/tiny" \
	--out "$d/tinyl/%d.exr" 2> /dev/null || fail "tiny yaws, --local"
same=0
for i in 0 1 2 3 4 5 6 7; do cmp -s "$d/tiny/$i.exr" "$d/tinyl/$i.exr" && same=$((same + 1)); done
alive=0
for f in "$d"/n*.pid; do kill -0 "$(cat "$f")" 2> /dev/null && alive=$((alive + 1)); done
[ $same -eq 8 ] && [ $alive -eq 4 ] && ok "yaws 1e-30, 1e-300, denormals, -0: 8 frames as --local, 4 nodes alive" ||
	fail "tiny yaws: $same of 8 frames as --local, $alive nodes alive"

# --- angles from a pipe, with pauses: every line a frame, in order
mkdir -p "$d/pipe"
( for a in "0 10" "40 10" "80 -10" "120 30"; do echo "$a"; sleep 0.3; done ) |
	ctl render --ring "$d/ring.conf" $OPTS --angles - --out "$d/pipe/%d.exr" 2> "$d/pipe.err" ||
	fail "pipe: $(cat "$d/pipe.err")"
printf '0 10\n40 10\n80 -10\n120 30\n' | ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS \
	--out "$d/pipe/l%d.exr" 2>/dev/null
same=0
for i in 0 1 2 3; do cmp -s "$d/pipe/$i.exr" "$d/pipe/l$i.exr" && same=$((same + 1)); done
[ $same -eq 4 ] && ok "a pipe with pauses: 4 frames, in order, as --local" ||
	fail "a pipe with pauses: $same of 4 frames as --local ($(ls "$d/pipe"))"

# --- 8-bit outputs: the ring writes the PNG files (directories made) and the
# sRGB PPM stream of render --local, byte for byte
printf '0 10\n100 20\n' > "$T/two"
B="--background 0.2,0.3,0.4"
ctl render --ring "$d/ring.conf" $OPTS $B --angles "$T/two" --out "$d/8/ring/png/%d.png" \
	2> "$d/8.err" && ctl render --ring "$d/ring.conf" $OPTS $B --angles "$T/two" --out - \
	> "$d/ring.ppm" 2>> "$d/8.err" || fail "8-bit over the ring: $(cat "$d/8.err")"
ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS $B --angles "$T/two" \
	--out "$d/8/local/%d.png" 2>/dev/null
ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS $B --angles "$T/two" --out - \
	> "$d/local.ppm" 2>/dev/null
cmp -s "$d/8/ring/png/1.png" "$d/8/local/1.png" && cmp -s "$d/ring.ppm" "$d/local.ppm" &&
	[ -s "$d/ring.ppm" ] && ok "8-bit outputs: PNG files and the PPM stream as --local" ||
	fail "8-bit outputs differ from --local ($(ls "$d/8/ring/png" 2>&1))"

# --- each output's pixels from the entry in its own precision: --half EXR,
# PPM files and PNG as --local byte for byte, floats for a float EXR, and
# fewer bytes on the client's link in that order
for k in exr half png ppm; do
	case $k in half) ext=exr X=--half ;; *) ext=$k X= ;; esac
	ctl render --ring "$d/ring.conf" $OPTS $B $X --angles "$T/two" --out "$d/px/$k/%d.$ext" \
		--stats 2> "$d/px-$k.err" || fail "$k over the ring: $(cat "$d/px-$k.err")"
	ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS $B $X --angles "$T/two" \
		--out "$d/px/l$k/%d.$ext" 2>/dev/null || fail "$k, --local"
	cmp -s "$d/px/$k/0.$ext" "$d/px/l$k/0.$ext" && cmp -s "$d/px/$k/1.$ext" "$d/px/l$k/1.$ext" ||
		fail "$k frames over the ring differ from --local"
	awk '/^  client/ { s += $2; p = $5 } END { print p, s }' "$d/px-$k.err" > "$d/px-$k.bytes"
done
set -- $(cat "$d/px-exr.bytes" "$d/px-half.bytes" "$d/px-png.bytes" "$d/px-ppm.bytes")
[ "$1 $3 $5 $7" = "float half srgb8a srgb8" ] && [ "$2" -gt "$4" ] && [ "$4" -gt "$6" ] &&
	[ "$6" -gt "$8" ] &&
	ok "pixels as each output needs, as --local: client bytes for 2 frames float $2, half $4, PNG $6, PPM $8" ||
	fail "pixels to the client: $*"

# --- --latest drops what queued up, keeps the newest, never reorders
awk 'BEGIN {for (i = 0; i < 30; i++) print 12 * i, 15}' > "$T/burst"
mkdir -p "$d/latest" "$d/all"
( sed -n 1p "$T/burst"; sleep 0.5; sed -n 2,29p "$T/burst"; sleep 0.5; sed -n 30p "$T/burst" ) |
	ctl render --ring "$d/ring.conf" $OPTS --latest --angles - --out "$d/latest/%02d.exr" \
	2> "$d/latest.err" || fail "--latest: $(cat "$d/latest.err")"
ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS --angles "$T/burst" \
	--out "$d/all/%02d.exr" 2>/dev/null
got=$(ls "$d/latest" | tr '\n' ' ')
bad=0
for f in "$d/latest"/*.exr; do cmp -s "$f" "$d/all/$(basename "$f")" || bad=1; done
case "$got" in
"00.exr "*"29.exr ") [ $bad -eq 0 ] && [ "$(ls "$d/latest" | wc -l)" -lt 30 ] &&
	ok "--latest: frames $got(the rest dropped), each the frame of its angle" ||
	fail "--latest: frames $got, mismatch $bad" ;;
*) fail "--latest: frames $got" ;;
esac

# --- --interactive: previews and full frames, each as render --local's
# (scripted streams, tests/pacedlib.sh)
. "$(dirname "$0")/pacedlib.sh"
for sc in held pause; do
	pz=3600
	[ $sc = pause ] && pz=0.2
	for w in ring local; do
		mkdir -p "$d/i$sc/$w"
		if [ $w = ring ]; then
			paced_feed $sc "$d/i$sc/$w" | ctl render --ring "$d/ring.conf" $OPTS --interactive \
				--pause $pz --stats --out "$d/i$sc/$w/%02d.exr" 2> "$d/i$sc/$w.err"
		else
			paced_feed $sc "$d/i$sc/$w" | ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS \
				--interactive --pause $pz --stats --out "$d/i$sc/$w/%02d.exr" 2> "$d/i$sc/$w.err"
		fi
	done
	same=0 n=0
	for f in "$d/i$sc/local"/*.exr; do
		n=$((n + 1))
		cmp -s "$f" "$d/i$sc/ring/$(basename "$f")" && same=$((same + 1))
	done
	lv=$(paced_levels "$d/i$sc/ring.err")
	[ "$lv" = "$(paced_levels "$d/i$sc/local.err")" ] && [ $n -ge 2 ] && [ $same -eq $n ] &&
		ok "--interactive ($sc): frames $lv- previews and full frames as --local" ||
		fail "--interactive ($sc): $lv against $(paced_levels "$d/i$sc/local.err"), $same of $n frames as --local"
done

# --- two streams at once on one entry, each one view ahead: every view
# waits its turn, and both get all their frames, in order, as --local
grep -v '^#' "$T/angles" | sed '1!G;h;$!d' > "$T/back"
mkdir -p "$d/two/a" "$d/two/b" "$d/two/la" "$d/two/lb"
ctl render --ring "$d/ring.conf" --node 1 $OPTS --angles "$T/angles" --out "$d/two/a/%03d.exr" \
	2> "$d/two/a.err" &
pa=$!
ctl render --ring "$d/ring.conf" --node 1 $OPTS --angles "$T/back" --out "$d/two/b/%03d.exr" \
	2> "$d/two/b.err" &
pb=$!
wait $pa
ra=$?
wait $pb
rb=$?
ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS --angles "$T/back" \
	--out "$d/two/lb/%03d.exr" 2>/dev/null || fail "two streams: render --local"
same=0
for f in "$d/local"/*.exr; do cmp -s "$f" "$d/two/a/$(basename "$f")" && same=$((same + 1)); done
for f in "$d/two/lb"/*.exr; do cmp -s "$f" "$d/two/b/$(basename "$f")" && same=$((same + 1)); done
[ $ra -eq 0 ] && [ $rb -eq 0 ] && [ $same -eq 44 ] &&
	ok "two streams on node 1 at once: 2 x 22 frames as --local" ||
	fail "two streams on one entry: rc $ra $rb, $same of 44 frames as --local: $(cat "$d/two/a.err" "$d/two/b.err")"

# --- settings that need more pads than the volume has: a clear error
ctl submit --ring "$d/ring.conf" --volume "$T/ml.nrrd" > /dev/null 2>&1
echo 10 | ctl render --ring "$d/ring.conf" $OPTS --out "$d/x%d.exr" 2> "$d/pad.err"
[ $? -eq 1 ] && grep -q 'pad' "$d/pad.err" && ok "too few pads named: $(cat "$d/pad.err")" ||
	fail "too few pads: $(cat "$d/pad.err")"

# --- a voxel type the ray caster does not take (ramp: u32), named
ctl submit --ring "$d/ring.conf" --phantom ramp --size 16 > /dev/null 2>&1
echo 10 | ctl render --ring "$d/ring.conf" --tf "$T/tf" --out "$d/x%d.exr" 2> "$d/u32.err"
[ $? -eq 1 ] && grep -q 'voxel type u32 cannot be rendered' "$d/u32.err" &&
	ok "a u32 volume's type named: $(cat "$d/u32.err")" || fail "u32 render: $(cat "$d/u32.err")"

# --- a thin volume whose torus is past max-volume (1G): refused, named
head -c 80000 /dev/zero > "$T/thin.raw"
ctl submit --ring "$d/ring.conf" --volume "$T/thin.raw" --raw 40000,1,2,u8 2> "$d/thin.err"
[ $? -eq 1 ] && grep -q 'volume 40000x1x2 is stored as a 40000x40000 torus.*max-volume' "$d/thin.err" &&
	ok "a thin volume's torus is held to max-volume: $(cat "$d/thin.err")" ||
	fail "thin volume: $(cat "$d/thin.err")"

# --- a client that leaves mid-stream; the next one is served
mkdir -p "$d/gone" "$d/next"
( echo "0 10"; sleep 0.4; echo "50 10"; echo "60 10"; sleep 10 ) |
	"$ALIGNCTL" render --ring "$d/ring.conf" --volume "$T/ml.nrrd" $OPTS --angles - \
	--out "$d/gone/%d.exr" 2>/dev/null &
cpid=$!
i=0
while [ ! -f "$d/gone/0.exr" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.45
kill -9 $cpid 2>/dev/null
wait $cpid 2>/dev/null
printf '70 10\n80 10\n' | ctl render --ring "$d/ring.conf" --node 1 $OPTS --out "$d/next/%d.exr" \
	2> "$d/next.err"
rc=$?
printf '70 10\n80 10\n' | ctl render --local --nodes 4 --volume "$T/ml.nrrd" $OPTS \
	--out "$d/next/l%d.exr" 2>/dev/null
if [ $rc -eq 0 ] && cmp -s "$d/next/1.exr" "$d/next/l1.exr" &&
	ctl status --ring "$d/ring.conf" > "$d/st" && ! grep -q busy "$d/st"; then
	ok "a client gone mid-stream: the next client's frames are right"
else
	fail "after a client left: rc $rc $(cat "$d/next.err")"
fi

# --- a killed node: the client fails within seconds, naming it
( echo "0 10"; sleep 1; echo "20 10"; sleep 1; echo "40 10" ) |
	"$ALIGNCTL" render --ring "$d/ring.conf" $OPTS --angles - --out "$d/k%d.exr" \
	2> "$d/killed.err" &
cpid=$!
sleep 0.5
kill -9 "$(cat "$d/n2.pid")"
t0=$(date +%s)
wait $cpid
rc=$?
t1=$(date +%s)
if [ $rc -ne 0 ] && [ $((t1 - t0)) -le 5 ] && grep -q 'node 2' "$d/killed.err"; then
	ok "killed node 2: client failed in $((t1 - t0)) s: $(cat "$d/killed.err")"
else
	fail "killed node: rc $rc after $((t1 - t0)) s: $(cat "$d/killed.err")"
fi

# --- the node restarts, rejoins, and with the volume back the ring renders
restart_node r4 2
i=0
until ctl status --ring "$d/ring.conf" --timeout 2 > /dev/null 2>&1 || [ $i -ge 50 ]; do
	sleep 0.2; i=$((i + 1))
done
mkdir -p "$d/again"
ctl render --ring "$d/ring.conf" --node 2 --volume "$T/ml.nrrd" $OPTS --angles "$T/angles" \
	--out "$d/again/%03d.exr" 2> "$d/again.err" || fail "after the restart: $(cat "$d/again.err")"
same=0
for f in "$d/local"/*.exr; do cmp -s "$f" "$d/again/$(basename "$f")" && same=$((same + 1)); done
[ $same -eq 22 ] && ok "node 2 restarted: the ring renders again, all 22 frames as --local" ||
	fail "after the restart: $same of 22 frames"

# --- the chiral phantom (its pictures are checked by hand in
# test_conventions): the ring's front, back, side and top views are the
# frames of --local
ctl phantom --kind chiral --size 32 --out "$T/chiral.nrrd" || fail "chiral phantom"
printf '0 0 0 0 0\n100 0 0 0 0\n100 1 0 0 1\n200 1 0 0 1\n200 0 1 0 1\n255 0 1 0 1\n' > "$T/chiral.tf"
printf '0\n90\n180\n270\n0 90\n0 -90\n' > "$T/chiral.angles"
mkdir -p "$d/chiral"
ctl render --ring "$d/ring.conf" --volume "$T/chiral.nrrd" --tf "$T/chiral.tf" --size 32x32 \
	--angles "$T/chiral.angles" --out "$d/chiral/r%d.exr" 2> "$d/chiral.err" ||
	fail "chiral: $(cat "$d/chiral.err")"
ctl render --local --volume "$T/chiral.nrrd" --tf "$T/chiral.tf" --size 32x32 \
	--angles "$T/chiral.angles" --out "$d/chiral/l%d.exr" 2> /dev/null
same=0
for i in 0 1 2 3 4 5; do cmp -s "$d/chiral/r$i.exr" "$d/chiral/l$i.exr" && same=$((same + 1)); done
[ $same -eq 6 ] && ok "chiral phantom: 6 views on the ring as --local" ||
	fail "chiral phantom: $same of 6 views as --local"
stop_ring r4

# --- alignctl demo: a small turn, a summary, the ring stopped; and on SIGINT
if ctl demo --nodes 2 --size 20 --frames 8 --out "$T/demo" > "$T/demo.out" 2> "$T/demo.err" &&
	[ "$(ls "$T/demo" | wc -l)" -eq 8 ] && grep -q '^demo: 8 frames' "$T/demo.out"; then
	dir=$(sed -n 's/^demo: ring of .* in \(.*\)$/\1/p' "$T/demo.err")
	[ -n "$dir" ] && [ ! -d "$dir" ] && ! pgrep -f "$dir/" > /dev/null &&
		ok "demo: $(head -1 "$T/demo.out")" || fail "demo left $dir or its nodes"
else
	fail "demo: $(cat "$T/demo.err")"
fi
TMPDIR=$T "$ALIGNCTL" demo --nodes 3 --size 64 --frames 100000 --out "$T/demo2" \
	> /dev/null 2> "$T/demo2.err" &
dpid=$!
i=0
until [ -n "$(ls "$T/demo2" 2>/dev/null)" ] || [ $i -ge 100 ]; do sleep 0.1; i=$((i + 1)); done
kill -INT $dpid
i=0
while kill -0 $dpid 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.3
if ! kill -0 $dpid 2>/dev/null && ! pgrep -f "$T/alignctl-demo" > /dev/null &&
	[ -z "$(ls -d "$T"/alignctl-demo.* 2>/dev/null)" ]; then
	ok "demo stopped by SIGINT: its ring and scratch directory are gone"
else
	fail "demo after SIGINT: still running, or nodes or $(ls -d "$T"/alignctl-demo.* 2>/dev/null) left"
	kill -9 $dpid 2>/dev/null
fi
# The same while the ring is still starting, and by SIGTERM; the status
# says the signal (128 + its number).
for sn in INT:2 TERM:15; do
	sig=${sn%:*}
	mkdir -p "$T/early" # before demo starts: its mkdtemp needs it
	TMPDIR=$T/early "$ALIGNCTL" demo --nodes 3 --size 24 --frames 10 --out "$T/demo3" \
		> /dev/null 2> "$T/demo3.err" &
	dpid=$!
	i=0
	until [ -n "$(ls "$T/early" 2>/dev/null)" ] || [ $i -ge 100 ]; do sleep 0.02; i=$((i + 1)); done
	kill -$sig $dpid
	wait $dpid
	st=$?
	sleep 0.3
	if [ $st -eq $((128 + ${sn#*:})) ] && ! pgrep -f "$T/early/" > /dev/null &&
		[ -z "$(ls "$T/early")" ]; then
		ok "demo stopped by SIG$sig while starting: exit $st, nothing left"
	else
		fail "demo after an early SIG$sig: exit $st, left $(ls "$T/early") $(pgrep -f "$T/early/")"
	fi
done

echo "it_ring_render: $FAILS failures in $(( $(date +%s) - START )) s"
[ "$FAILS" -eq 0 ]
