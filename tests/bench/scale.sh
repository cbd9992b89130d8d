#!/bin/sh
# Large rings by model and by measurement (issue 12, section 5):
#   man/figures/scale.calib      this machine's costs (alignctl model scale
#                                --calibrate), remade only with SCALE_CALIBRATE=1
#                                so that the figure is the same from run to run
#   man/figures/scale.csv        alignctl model scale --csv from that file:
#                                align, shear3, bswap, radixk for N = 256..2048,
#                                P = 1..64, 1/10/100 Gbit/s
#   man/figures/scale.svg        frames per second against P, N = 256 and 1024
#   man/figures/scale_check.csv  the model against rings of 1..4 alignd on this
#                                machine (--check; skipped with SCALE_CHECK=0)
# Needs gnuplot (gnuplot-nox) for the plot; without it the CSVs are still
# written.  Environment: ALIGNCTL, ALIGND (default: the one beside
# alignctl), FIGURES_OUT (default man/figures),
# SCALE_CALIBRATE, SCALE_CHECK, SCALE_RUNS (runs per ring, best taken; 5).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
out=${FIGURES_OUT:-$root/man/figures}
[ -x "$ALIGNCTL" ] || { echo "scale.sh: $ALIGNCTL not found; run make first" >&2; exit 1; }
mkdir -p "$out"
calib=$out/scale.calib
if [ "${SCALE_CALIBRATE:-0}" = 1 ] || [ ! -f "$calib" ]; then
	"$ALIGNCTL" model scale --calibrate "$calib"
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' INT TERM
"$ALIGNCTL" model scale --calibration "$calib" --csv >"$tmp/scale.csv"
cp "$tmp/scale.csv" "$out/scale.csv"
if [ "${SCALE_CHECK:-1}" = 1 ]; then
	echo "machine: $(nproc) processors, load average $(cut -d' ' -f1-3 /proc/loadavg)"
	"$ALIGNCTL" model scale --calibration "$calib" --n 256 --nodes 1 --links 1 --check \
		--runs "${SCALE_RUNS:-5}" --csv |
		sed -n '/^n,nodes,cpu_share/,$p' >"$tmp/check.csv"
	cp "$tmp/check.csv" "$out/scale_check.csv"
	cat "$out/scale_check.csv"
fi
if ! command -v gnuplot >/dev/null 2>&1; then
	echo "scale.sh: gnuplot is not installed (apt-get install gnuplot-nox); no plot" >&2
	exit 0
fi
# One file per algorithm, N and link: nodes, fps.
for a in align shear3 bswap radixk; do
	for n in 256 1024; do
		for l in 1 10 100; do
			awk -F, -v a=$a -v n=$n -v l=$l '$1 == a && $2 == n && $4 == l { print $3, $6 }' \
				"$tmp/scale.csv" >"$tmp/$a-$n-$l.dat"
		done
	done
done
gnuplot <<PLOT
set terminal svg size 1200,760 dynamic noenhanced font "sans,12"
set output "$out/scale.svg"
set multiplot layout 2,3 title "Predicted frames per second, an N^3 u8 volume turned 0..45 degrees in 1-degree steps (model scale, costs of $(basename "$calib"))"
set logscale xy
set xrange [1:64]
set xtics (1, 2, 4, 8, 16, 32, 64)
set grid
set xlabel "machines P"
set ylabel "frames per second"
set key bottom right
set style line 1 lc rgb "#1b9e77" lw 2 pt 7 ps 0.6
set style line 2 lc rgb "#d95f02" lw 2 pt 5 ps 0.6
set style line 3 lc rgb "#7570b3" lw 2 pt 9 ps 0.6
set style line 4 lc rgb "#e7298a" lw 1 pt 6 ps 0.8
do for [n in "256 1024"] {
	do for [l in "1 10 100"] {
		set title sprintf("N = %s, %s Gbit/s links", n, l)
		plot "$tmp/align-".n."-".l.".dat" with linespoints ls 1 title "incremental alignment (ours)", \
		     "$tmp/shear3-".n."-".l.".dat" with linespoints ls 2 title "three-pass shear", \
		     "$tmp/bswap-".n."-".l.".dat" with linespoints ls 3 title "sort-last, binary swap", \
		     "$tmp/radixk-".n."-".l.".dat" with linespoints ls 4 title "sort-last, radix-k"
	}
}
unset multiplot
PLOT
echo "scale.sh: wrote $out/scale.csv and $out/scale.svg"
