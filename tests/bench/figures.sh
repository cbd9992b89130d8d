#!/bin/sh
# The paper's Figures 8-10 and the non-destructiveness plot, as SVG:
#   man/figures/fig8.svg   voxels communicated per step, three algorithms
#   man/figures/fig9.svg   shift operations per step (ring rounds, unit shifts)
#   man/figures/fig10.svg  alignment's voxels per 1-degree step, per angle
#   man/figures/rmse.svg   RMSE after incremental rotation: shear vs alignment
# from `alignctl model figures --csv` (N = 128 on 128 PUs, 1-degree steps)
# and `alignctl model rmse --csv` (N = 32; 1 and 10 degrees, a full turn).
#
# Needs gnuplot (Debian/Ubuntu package gnuplot-nox).  Without it the script
# says so and exits 0 without writing plots.
# Environment: ALIGNCTL (default client/alignctl of this tree), FIGURES_OUT
# (default man/figures).
set -eu
if ! command -v gnuplot >/dev/null 2>&1; then
	echo "figures.sh: gnuplot is not installed (apt-get install gnuplot-nox);" \
	     "no plots written" >&2
	exit 0
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
out=${FIGURES_OUT:-$root/man/figures}

if [ ! -x "$ALIGNCTL" ]; then
	echo "figures.sh: $ALIGNCTL not found; run make first" >&2
	exit 1
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
trap 'exit 1' INT TERM
"$ALIGNCTL" model figures --n 128 --step 1 --csv >"$tmp/fig.csv"
"$ALIGNCTL" model rmse --n 32 --step 1 --csv >"$tmp/rmse1.csv"
"$ALIGNCTL" model rmse --n 32 --step 10 --csv >"$tmp/rmse10.csv"
mkdir -p "$out"

gnuplot <<PLOT
set datafile separator ","
set key autotitle columnhead
set terminal svg size 800,500 dynamic noenhanced font "sans,12"
set grid
set xlabel "viewing angle (degrees)"
set xrange [0:45]
pos(v) = v > 0 ? v : 1/0
set style line 1 lc rgb "#1b9e77" lw 2 pt 7 ps 0.5
set style line 2 lc rgb "#d95f02" lw 2 pt 5 ps 0.5
set style line 3 lc rgb "#7570b3" lw 2 pt 9 ps 0.5
set key bottom right

set output "$out/fig8.svg"
set title "Figure 8: voxels communicated per step, N = 128 on 128 PUs, 1-degree steps"
set ylabel "voxels (voxel-hops between PUs)"
set logscale y
set format y "%.0e"
plot "$tmp/fig.csv" using "angle_deg":(pos(column("align_voxels"))) with linespoints ls 1 title "incremental alignment (step to this angle)", \
     "" using "angle_deg":(pos(column("shear3_voxels"))) with linespoints ls 2 title "three-pass shear (frame from the initial state)", \
     "" using "angle_deg":(pos(column("line_voxels"))) with linespoints ls 3 title "line drawing (ray accumulators, 1 voxel each)"

set output "$out/fig9.svg"
set terminal svg size 1000,450 dynamic noenhanced font "sans,12"
set multiplot layout 1,2 title "Figure 9: shift operations per step, N = 128 on 128 PUs, 1-degree steps"
set key top left
set format y "%g"
set yrange [0.7:*]
set title "ring rounds (global shift operations)"
set ylabel "rounds"
plot "$tmp/fig.csv" using "angle_deg":(pos(column("align_rounds"))) with linespoints ls 1 title "alignment", \
     "" using "angle_deg":(pos(column("shear3_rounds"))) with linespoints ls 2 title "three-pass shear", \
     "" using "angle_deg":(pos(column("line_rounds"))) with linespoints ls 3 title "line drawing"
set key bottom right
set title "unit shifts (planes moved one slot)"
set ylabel "unit shifts"
plot "$tmp/fig.csv" using "angle_deg":(pos(column("align_unit_shifts"))) with linespoints ls 1 title "alignment", \
     "" using "angle_deg":(pos(column("shear3_unit_shifts"))) with linespoints ls 2 title "three-pass shear", \
     "" using "angle_deg":(pos(column("line_unit_shifts"))) with linespoints ls 3 title "line drawing"
unset multiplot

set terminal svg size 800,500 dynamic noenhanced font "sans,12"
set output "$out/fig10.svg"
unset logscale y
set key top left
set yrange [0:*]
set title "Figure 10: voxels communicated by alignment at each angle, 1-degree steps, N = 128"
set ylabel "million voxels per step"
plot "$tmp/fig.csv" using "angle_deg":(column("angle_deg") > 0 ? column("align_voxels") / 1e6 : 1/0) with linespoints ls 1 title "incremental alignment"

set output "$out/rmse.svg"
set xrange [0:360]
set xtics 45
set xlabel "total rotation (degrees)"
set ylabel "RMSE against the original transformed once"
set key bottom right
set yrange [-0.0015:*]  # lift the axis off alignment's line at exactly 0
set title "Non-destructiveness: incremental rotation of a 32x32x32 volume"
plot "$tmp/rmse1.csv" using "angle_deg":"shear_rmse" with lines ls 2 title "three-pass shear, 360 steps of 1 degree", \
     "$tmp/rmse10.csv" using "angle_deg":"shear_rmse" with linespoints ls 3 title "three-pass shear, 36 steps of 10 degrees", \
     "$tmp/rmse1.csv" using "angle_deg":"align_rmse" with linespoints ls 1 pi 10 title "alignment, 1 and 10 degrees (exactly 0)"
PLOT
echo "figures.sh: wrote $out/fig8.svg fig9.svg fig10.svg rmse.svg"
