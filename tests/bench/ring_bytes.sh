#!/bin/sh
# The paper's rotation on a real ring: 0 to 45 degrees in 1-degree steps on
# P alignd processes over loopback, the bytes the daemons say they sent per
# step beside what the communication model predicts for the same layout
# (alignctl model figures: slab partition, 1-byte voxels).  Writes
# man/figures/ring_bytes.csv (angle, model bytes, ring bytes, ring rounds)
# and fails if any step differs.
# Environment: ALIGNCTL, ALIGND, RING_NODES (8), RING_N (128), FIGURES_OUT.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
ALIGND=${ALIGND:-$root/daemon/alignd}
P=${RING_NODES:-8} N=${RING_N:-128}
out=${FIGURES_OUT:-$root/man/figures}
T=$(mktemp -d "${TMPDIR:-/tmp}/ring_bytes.XXXXXX")
PIDS=""
fail() { echo "ring_bytes.sh: $*" >&2; }
trap 'for p in $PIDS; do kill -9 "$p" 2>/dev/null; done; rm -rf "$T"' EXIT
trap 'exit 1' INT TERM HUP
. "$root/tests/ringlib.sh"
start_ring r "$P" || { fail "the ring did not come up"; exit 1; }
timeout 120 "$ALIGNCTL" submit --ring "$T/r/ring.conf" --volume "phantom:sphere:$N" \
	--partition slab --pad 0 >/dev/null || { fail "submit failed"; exit 1; }
seq 1 45 | timeout 120 "$ALIGNCTL" align --ring "$T/r/ring.conf" --angles - >"$T/ring.txt" ||
	{ fail "align failed"; exit 1; }
"$ALIGNCTL" model figures --n "$N" --nodes "$P" --step 1 --csv >"$T/model.csv"
awk '/^yaw / { print $2 "," $8 "," $4 }' "$T/ring.txt" >"$T/ring.csv"
echo "angle_deg,model_bytes,ring_bytes,ring_rounds" >"$T/both.csv"
awk -F, 'NR == FNR { ring[$1] = $2 "," $3; next }
	FNR > 1 && ($1 in ring) { split(ring[$1], r, ","); print $1 "," $6 "," r[1] "," r[2] }' \
	"$T/ring.csv" "$T/model.csv" >>"$T/both.csv"
printf 'The rotation on a real ring: %s^3 on %s alignd over loopback, 1-degree steps\n' "$N" "$P"
printf '%5s %14s %14s %7s\n' angle model ring rounds
awk -F, 'NR > 1 { printf "%5s %14s %14s %7s%s\n", $1, $2, $3, $4, ($2 == $3 ? "" : "  <- differs") }' "$T/both.csv"
mkdir -p "$out" && cp "$T/both.csv" "$out/ring_bytes.csv"
bad=$(awk -F, 'NR > 1 && $2 != $3' "$T/both.csv" | wc -l)
rows=$(awk 'END { print NR - 1 }' "$T/both.csv")
[ "$rows" -eq 45 ] || { fail "expected 45 steps, got $rows"; exit 1; }
[ "$bad" -eq 0 ] || { fail "$bad steps differ from the model"; exit 1; }
echo "ring_bytes.sh: all 45 steps sent exactly the bytes the model predicts"
