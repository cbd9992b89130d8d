#!/bin/sh
# Bytes per frame on the ring's links (issue 12, section 2): an N^3
# Marschner-Lobb volume, trilinear, 12 views 3 degrees apart (each one a
# ring render), on P alignd on 127.0.0.1.  For each output -- float EXR,
# --half EXR, PNG, PPM -- the bytes the entry sent the client per frame
# (the FRAME as it went, deflate included: render --ring --stats, "client
# N bytes"), and, per frame, the tile bytes on the busiest link between
# nodes ("tiles R L" of each node's record: its links right and left).
# Environment: ALIGNCTL, ALIGND, FRAME_BYTES_N (128), FRAME_BYTES_NODES ("2 4").
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
ALIGND=${ALIGND:-$root/daemon/alignd}
N=${FRAME_BYTES_N:-128}
T=$(mktemp -d "${TMPDIR:-/tmp}/frame_bytes.XXXXXX")
PIDS=""
fail() { echo "frame_bytes.sh: $*" >&2; }
trap 'for p in $PIDS; do kill "$p" 2>/dev/null; done; rm -rf "$T"' EXIT
trap 'exit 1' INT TERM HUP
. "$root/tests/ringlib.sh"
awk 'BEGIN { for (i = 0; i < 12; i++) print 3 * i, 10 }' >"$T/views"
printf '0 0 0 0 0\n0.4 0.1 0.3 0.9 0\n0.5 0.3 0.7 1 0.5\n0.6 1 0.8 0.3 0.86\n1 1 1 1 0.98\n' >"$T/tf"
"$ALIGNCTL" phantom --kind marschner-lobb --size "$N" --out "$T/ml.nrrd" >/dev/null ||
	{ fail "phantom"; exit 1; }
printf 'Bytes per frame, %s^3 Marschner-Lobb, trilinear, 12 views\n' "$N"
printf '%3s %-9s %14s %18s\n' P output "client B/frame" "busiest tile link"
for P in ${FRAME_BYTES_NODES:-2 4}; do
	start_ring "r$P" "$P" || { fail "the ring of $P did not come up"; exit 1; }
	timeout 120 "$ALIGNCTL" submit --ring "$T/r$P/ring.conf" --volume "$T/ml.nrrd" --pad 2 \
		>/dev/null || { fail "submit on $P nodes"; exit 1; }
	for k in exr half png ppm; do
		case $k in half) ext=exr X=--half ;; *) ext=$k X= ;; esac
		# shellcheck disable=SC2086
		timeout 300 "$ALIGNCTL" render --ring "$T/r$P/ring.conf" --sampling trilinear $X \
			--tf "$T/tf" --angles "$T/views" --out "$T/o$P$k/%d.$ext" --stats \
			2>"$T/s$P$k" >/dev/null || { fail "$k on $P nodes: $(tail -n 3 "$T/s$P$k")"; exit 1; }
		# Per frame: the client line, then a record per node; the busiest
		# link of the frame, averaged over the frames.
		awk -v P="$P" -v k="$k" '
			/^frame / { f++ }
			/^  client / { c += $2 }
			/^  node / { for (i = 8; i <= NF; i++) if ($i > m[f]) m[f] = $i }
			END { for (i = 1; i <= f; i++) t += m[i]
			      printf "%3s %-9s %14s %18.0f\n", P, k, c ? sprintf("%.0f", c / f) : "-", f ? t / f : 0 }' \
			"$T/s$P$k"
	done
	for p in $PIDS; do kill "$p" 2>/dev/null; done
	PIDS=""
done
