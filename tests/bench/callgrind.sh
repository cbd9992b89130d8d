#!/bin/sh
# Instructions per sample of the ray casting (issue 12): `alignctl bench
# speed --only volpack --quick` under valgrind --tool=callgrind, rows one
# after another (BENCH_SERIAL), a profile dumped as each of our renderers
# is created, so that every dump holds one row's frames (its warm-up pass
# and its measured one, as many frames each).  Per row:
# render_owned's inclusive instructions per frame and per sample taken
# (the samples the bench reports per frame).  Instruction counts do not
# depend on what else the machine runs; the 2-thread rows count both threads.
# Environment: ALIGNCTL (default: this tree's), CALLGRIND_KEEP=DIR keeps the
# profiles (callgrind_annotate --inclusive=yes DIR/cg.out.N).
# Takes about a minute.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
if ! command -v valgrind >/dev/null || ! command -v callgrind_annotate >/dev/null; then
	echo "callgrind.sh: skipped: valgrind not installed (apt-get install valgrind)" >&2
	exit 0
fi
if [ ! -x "$ALIGNCTL" ]; then
	echo "callgrind.sh: $ALIGNCTL not found; run make first" >&2
	exit 1
fi
tmp=${CALLGRIND_KEEP:-$(mktemp -d)}
mkdir -p "$tmp"
[ -n "${CALLGRIND_KEEP:-}" ] || trap 'rm -rf "$tmp"' EXIT
rm -f "$tmp"/cg.out*
BENCH_SERIAL=1 valgrind --tool=callgrind --dump-before=align_renderer_create \
	--callgrind-out-file="$tmp/cg.out" \
	"$ALIGNCTL" bench speed --only volpack --quick --csv "$tmp/speed.csv" \
	>"$tmp/bench.txt" 2>"$tmp/valgrind.txt" || {
	cat "$tmp/valgrind.txt" >&2
	exit 1
}
# The bench's rows of ours, in order, with their samples per frame and
# measured frames: dump 1 ends as the first renderer starts, dump N + 1
# holds row N, and the profile at exit (cg.out) the last row.  The frames
# of a row under callgrind: the measured pass and the warm-up, as many.
grep '^"ours' "$tmp/speed.csv" |
	sed 's/^"\([^"]*\)".* \([0-9][0-9]*\) samples.* \([0-9][0-9]*\) frames.*/\1|\2|\3/' >"$tmp/rows"
printf '%-58s %12s %10s\n' "row (render_owned, inclusive)" "M instr/frame" "per sample"
n=1
while IFS='|' read -r name samples measured; do
	frames=$((2 * measured))
	f=$tmp/cg.out.$((n + 1))
	[ -f "$f" ] || f=$tmp/cg.out
	ir=$(callgrind_annotate --inclusive=yes --threshold=100 "$f" </dev/null 2>/dev/null |
		awk '/:render_owned \[/ { gsub(",", "", $1); print $1; exit }')
	awk -v n="$name" -v ir="${ir:-0}" -v s="$samples" -v fr="$frames" 'BEGIN {
		printf "%-58s %12.2f %10.1f\n", n, ir / fr / 1e6, (s > 0 ? ir / fr / s : 0) }'
	n=$((n + 1))
done <"$tmp/rows"
