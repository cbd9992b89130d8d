#!/bin/sh
# libalign_mpi: the node core on MPI ranks (Open MPI), P = 1..4, slab and
# cyclic, the volume given by the root or registered in place by every
# rank; each frame bit for bit the in-process renderer's.  Skipped where
# Open MPI (libopenmpi-dev, openmpi-bin) is not installed.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v mpicc >/dev/null 2>&1 || ! command -v mpirun >/dev/null 2>&1 ||
	[ ! -e "$top/lib/libalign_mpi.so" ]; then
	echo "skipped: Open MPI is not installed (apt-get install libopenmpi-dev openmpi-bin)"
	exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mpicc -std=c11 -Wall -Wextra -Wpedantic -Werror -I"$top/include" "$top/tests/mpi/mpi_frames.c" \
	-L"$top/lib" -lalign_mpi -lalign -o "$tmp/mpi_frames"
# As root (CI) Open MPI wants to be told; two cores run four ranks.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
export LD_LIBRARY_PATH="$top/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
pass=0 fail=0
for p in 1 2 3 4; do
	for part in slab cyclic; do
		for how in distribute register; do
			if out=$(timeout 60 mpirun --oversubscribe -np "$p" "$tmp/mpi_frames" "$part" "$how" 12 2>&1) &&
				echo "$out" | grep -q '^ok:'; then
				echo "$out" | grep '^ok:'
				pass=$((pass + 1))
			else
				echo "FAIL: $p ranks, $part, $how: $out"
				fail=$((fail + 1))
			fi
		done
	done
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
