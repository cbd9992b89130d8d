#!/bin/sh
# Cutting away from the command line and scene files: --crop in voxels and
# --crop-world the same box in world coordinates give the same frames; six
# --clip planes are the box; scene keys equal the options; rings of 2 and 4
# alignd (slab, cyclic) give render --local's frames bit for bit with a
# crop, clip planes and --clip-view, and a cut alone moves no data; bad cuts
# get errors that name them.  Every wait is bounded.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_crop 30

# A volume with an origin and spacings: a phantom's data under a header of
# our own (the data are a raw NRRD's last 20^3 floats).
ctl phantom --kind marschner-lobb --size 20 --out "$T/ml.nrrd" || fail "phantom"
tail -c 32000 "$T/ml.nrrd" > "$T/ml.raw"
cat > "$T/vol.nhdr" <<'H'
NRRD0004
type: float
dimension: 3
space: 3D-right-handed
sizes: 20 20 20
space directions: (1.5,0,0) (0,1,0) (0,0,0.75)
space origin: (10,-5,2.5)
endian: little
encoding: raw
data file: ml.raw
H
cat > "$T/tf" <<'TF'
0 0 0 0 0
0.3 0.2 0.3 0.9 0
0.5 0.9 0.6 0.3 0.4
1 1 1 1 0.8
TF
printf '0 0\n30 20\n45 0\n100 -30\n200 10 20\n300 70\n' > "$T/angles"
V="--volume $T/vol.nhdr --tf $T/tf --angles $T/angles"

# same DIR1 DIR2: whether every frame of DIR1 is in DIR2, byte for byte (6).
same() {
	n=0
	for f in "$1"/*.exr; do cmp -s "$f" "$2/$(basename "$f")" && n=$((n + 1)); done
	[ "$n" -eq 6 ]
}
render() { # DIR OPTIONS...: render --local into DIR
	dir=$1
	shift
	mkdir -p "$dir"
	ctl render --local $V --out "$dir/%d.exr" "$@" 2> "$dir.err" || fail "render $*: $(cat "$dir.err")"
}

# Voxels 3..15, 2..14, 4..17 are x 14.5..32.5, y -3..9, z 5.5..15.25.
BOX=3,15,2,14,4,17
WBOX=14.5,32.5,-3,9,5.5,15.25
render "$T/full" --sampling trilinear
render "$T/vox" --sampling trilinear --crop $BOX
render "$T/world" --sampling trilinear --crop-world $WBOX --nodes 3
same "$T/vox" "$T/world" && ok "--crop in voxels and --crop-world: the same 6 frames" ||
	fail "--crop and --crop-world differ"
same "$T/vox" "$T/full" && fail "the crop changed nothing"

# Six world planes around the box, nearest: each voxel tested exactly.
render "$T/nbox" --crop $BOX
render "$T/nplanes" --nodes 2 --partition cyclic --clip -1,0,0,-14.5 --clip 1,0,0,32.5 \
	--clip 0,-1,0,3 --clip 0,1,0,9 --clip 0,0,-1,-5.5 --clip 0,0,1,15.25
same "$T/nbox" "$T/nplanes" && ok "six --clip planes are --crop with their box" ||
	fail "six --clip planes differ from --crop"

# Scene keys are the options; a --clip on the command line replaces the
# scene's planes.
cat > "$T/cut.scene" <<S
crop       $BOX
clip       1,1,0,30
clip       0,0,1,100
clip-view  -2
S
CUT="--crop $BOX --clip 1,1,0,30 --clip-view -2"
render "$T/opts" --sampling bilinear $CUT
render "$T/scene" --sampling bilinear --scene "$T/cut.scene" --clip 1,1,0,30
same "$T/opts" "$T/scene" && ok "scene keys crop, clip, clip-view are the options" ||
	fail "the scene's cut differs from the options'"

# Bad cuts are named.
bad() { # WANT OPTIONS...
	want=$1
	shift
	if ctl render --local $V --out "$T/bad/%d.exr" "$@" > /dev/null 2> "$T/bad.err"; then
		fail "accepted: $*"
	elif grep -q -- "$want" "$T/bad.err"; then
		ok "refused $*: $(head -1 "$T/bad.err")"
	else
		fail "$*: $(cat "$T/bad.err")"
	fi
}
bad "crop '5,1" --crop 5,1,0,9,0,9
bad "clip '0,0,0,1'" --clip 0,0,0,1
bad "clip-view 'x'" --clip-view x
bad "at most 6 clip planes" --clip 1,0,0,1 --clip 1,0,0,2 --clip 1,0,0,3 --clip 1,0,0,4 \
	--clip 1,0,0,5 --clip 1,0,0,6 --clip 1,0,0,7

# On rings: the frames of render --local with the same nodes.
ring_check() { # NAME P PARTITION SAMPLING
	d=$T/$1
	mkdir -p "$d/ring" "$d/local"
	if ! ctl render --ring "$d/ring.conf" $V --partition "$3" --sampling "$4" $CUT \
		--clip 0,-1,1,12 --out "$d/ring/%d.exr" 2> "$d/ring.err"; then
		fail "$1: render --ring: $(head -3 "$d/ring.err")"
		return
	fi
	ctl render --local $V --nodes "$2" --partition "$3" --sampling "$4" $CUT --clip 0,-1,1,12 \
		--out "$d/local/%d.exr" 2> "$d/local.err" || fail "$1: --local: $(cat "$d/local.err")"
	same "$d/local" "$d/ring" && ok "$1: crop, clip planes and --clip-view on the ring: 6 frames as --local" ||
		fail "$1: ring frames differ from --local"
	# The volume is on the ring, aligned to the last view: a cut alone
	# renders again and moves nothing.
	printf '300 70\n' > "$T/last"
	ctl render --ring "$d/ring.conf" --tf "$T/tf" --sampling "$4" --crop 0,9,0,19,0,19 \
		--angles "$T/last" --out "$d/again%d.exr" --stats 2> "$d/again.err" ||
		fail "$1: a new crop on the ring: $(cat "$d/again.err")"
	grep -q '^frame 0 .*align [0-9.]* ms (0 bytes, 0 rounds) render' "$d/again.err" &&
		ok "$1: a new crop renders again without moving data" ||
		fail "$1: a new crop: $(head -2 "$d/again.err")"
	ctl render --ring "$d/ring.conf" --tf "$T/tf" --clip 1,0,0,0 --angles "$T/last" \
		--out "$d/x%d.exr" > /dev/null 2> "$d/world.err" && fail "$1: a world plane without the volume"
	grep -q "world coordinates" "$d/world.err" && ok "$1: a world plane without --volume is refused" ||
		fail "$1: $(cat "$d/world.err")"
}
start_ring r2 2 && ring_check r2 2 slab trilinear && stop_ring r2
start_ring r4 4 && ring_check r4 4 cyclic nearest && stop_ring r4

[ "$FAILS" -eq 0 ] && echo "it_crop: all passed" || { echo "it_crop: $FAILS failed"; exit 1; }
