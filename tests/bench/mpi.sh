#!/bin/sh
# The same rotation on the MPI ring and the TCP ring (issue 15): a full
# turn in 1-degree steps of an N^3 sphere, slab partition, on P ranks of
# `mpirun alignctl render --mpi` and on P alignd daemons on 127.0.0.1
# (`render --ring`), frames to /dev/null (the PPM stream).  From the
# --stats lines: milliseconds per frame (mean, median), the alignment
# bytes per frame (all nodes; the same on both rings, a check), and the
# bytes each node sent per frame (TCP: alignment cells and tiles, as
# render --ring --stats counts them; MPI: every ring message, framing
# included, as align_mpi_bytes counts them).  Skipped without Open MPI.
# Environment: ALIGNCTL, ALIGND, MPI_BENCH_N (128), MPI_BENCH_NODES ("2 4").
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
ALIGND=${ALIGND:-$root/daemon/alignd}
N=${MPI_BENCH_N:-128}
if ! command -v mpirun >/dev/null 2>&1 ||
	"$ALIGNCTL" render --mpi --volume phantom:sphere:8 --out - </dev/null 2>&1 | grep -q 'without MPI'; then
	echo "mpi.sh: skipped: Open MPI is not installed, or $ALIGNCTL was built without it"
	exit 0
fi
T=$(mktemp -d "${TMPDIR:-/tmp}/bench_mpi.XXXXXX")
PIDS=""
fail() { echo "mpi.sh: $*" >&2; }
trap 'for p in $PIDS; do kill "$p" 2>/dev/null; done; rm -rf "$T"' EXIT
trap 'exit 1' INT TERM HUP
. "$root/tests/ringlib.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
seq 0 359 >"$T/turn"
opts="--volume phantom:sphere:$N --partition slab --angles $T/turn --out - --stats"

# summary FILE FRAMES P: "ms/frame mean, median; align bytes/frame; node bytes/frame"
# from the --stats lines (frame ... total X ms) and node byte lines in FILE.
summary() {
	grep '^frame ' "$1" | sed 's/.*total \([0-9.]*\) ms.*/\1/' | sort -n >"$T/ms"
	mean=$(awk '{ s += $1 } END { printf "%.2f", s / NR }' "$T/ms")
	med=$(awk '{ v[NR] = $1 } END { printf "%.2f", v[int((NR + 1) / 2)] }' "$T/ms")
	align=$(grep '^frame ' "$1" | sed 's/.*align [0-9.]* ms (\([0-9]*\) bytes.*/\1/' |
		awk -v f="$2" '{ s += $1 } END { printf "%.0f", s / f }')
	echo "$mean $med $align"
}

printf 'A full turn, 1-degree steps, %s^3 sphere, slab partition, frames to /dev/null\n' "$N"
echo "machine: $(nproc) processors, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
printf '%-4s %3s %11s %11s %16s %17s\n' ring P "ms/frame" "median ms" "align B/frame" "node B/frame"
for P in ${MPI_BENCH_NODES:-2 4}; do
	# The MPI ring.
	# shellcheck disable=SC2086
	if ! timeout 600 mpirun --oversubscribe -np "$P" "$ALIGNCTL" render --mpi $opts \
		>/dev/null 2>"$T/mpi.txt"; then
		fail "render --mpi on $P ranks failed: $(tail -n 5 "$T/mpi.txt")"
		exit 1
	fi
	frames=$(grep -c '^frame ' "$T/mpi.txt")
	node=$(awk -v f="$frames" -v p="$P" '/^rank .* for the frames$/ { s += $4 + $7 }
		END { printf "%.0f", s / f / p }' "$T/mpi.txt")
	set -- $(summary "$T/mpi.txt" "$frames" "$P")
	printf '%-4s %3s %11s %11s %16s %17s\n' MPI "$P" "$1" "$2" "$3" "$node"
	mpi_align=$3
	# The TCP ring: P alignd on loopback.
	start_ring "r$P" "$P" || { fail "the ring of $P did not come up"; exit 1; }
	# shellcheck disable=SC2086
	if ! timeout 600 "$ALIGNCTL" render --ring "$T/r$P/ring.conf" $opts >/dev/null 2>"$T/tcp.txt"; then
		fail "render --ring on $P nodes failed: $(tail -n 5 "$T/tcp.txt")"
		exit 1
	fi
	for p in $PIDS; do kill "$p" 2>/dev/null; done
	PIDS=""
	frames=$(grep -c '^frame ' "$T/tcp.txt")
	node=$(awk -v f="$frames" -v p="$P" '/^  node [0-9]* right/ { s += $4 + $6 + $8 + $9 }
		END { printf "%.0f", s / f / p }' "$T/tcp.txt")
	set -- $(summary "$T/tcp.txt" "$frames" "$P")
	printf '%-4s %3s %11s %11s %16s %17s\n' TCP "$P" "$1" "$2" "$3" "$node"
	[ "$3" = "$mpi_align" ] || { fail "$P nodes: the rings moved different alignment bytes"; exit 1; }
done
