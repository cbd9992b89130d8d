#!/bin/sh
# Near this machine's limits? (issue 7): `alignctl bench speed` -- the local
# shear against memcpy, ring shifts on 2 alignd against raw TCP, render time
# against VolPack (when libvolpack1-dev is installed), end-to-end frames per
# second on rings of 1, 2 and 4, the ring's memory and the 1 -> 2 node
# speed-up -- then `alignctl submit` on 4 network namespaces with 1 Gbit/s
# links against raw TCP on the same path (tests/bench/helpers/
# submit_netns.sh, root only) -- the table on stdout and as CSV in
# man/figures/speed.csv.
# Takes a few minutes; the numbers are only as quiet as the machine.
# Environment: ALIGNCTL, ALIGND (default: this tree's), FIGURES_OUT (default
# man/figures), SPEED_ARGS (extra options, e.g. --quick or --only shear,net).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
ALIGND=${ALIGND:-$root/daemon/alignd}
out=${FIGURES_OUT:-$root/man/figures}
export ALIGND
for b in "$ALIGNCTL" "$ALIGND"; do
	if [ ! -x "$b" ]; then
		echo "speed.sh: $b not found; run make first" >&2
		exit 1
	fi
done
echo "machine: $(nproc) processors, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'),"\
     "$(awk '/MemTotal/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck disable=SC2086
"$ALIGNCTL" bench speed --csv "$tmp/speed.csv" ${SPEED_ARGS:-}
# Submit at line rate: namespaces and tc need root; the helper skips
# without them, saying why.
echo
echo "submit over 1 Gbit/s links (tests/bench/helpers/submit_netns.sh):"
CSV="$tmp/speed.csv" ALIGNCTL="$ALIGNCTL" sh "$root/tests/bench/helpers/submit_netns.sh"
mkdir -p "$out"
cp "$tmp/speed.csv" "$out/speed.csv"
echo "speed.sh: wrote $out/speed.csv"
