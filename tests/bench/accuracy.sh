#!/bin/sh
# What accuracy costs in time (issue: render): `alignctl bench accuracy` at
# 128^3 and 256^3, its table on stdout and a plot of image error against
# render time per frame in man/figures/accuracy.svg (needs gnuplot-nox;
# without it the table is still printed).
# Environment: ALIGNCTL, FIGURES_OUT (default man/figures), ACCURACY_SIZES
# (default 128,256).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
out=${FIGURES_OUT:-$root/man/figures}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$ALIGNCTL" bench accuracy --sizes "${ACCURACY_SIZES:-128,256}" --csv "$tmp/acc.csv"
cp "$tmp/acc.csv" "$out/accuracy.csv"
if ! command -v gnuplot >/dev/null 2>&1; then
	echo "accuracy.sh: gnuplot is not installed (apt-get install gnuplot-nox); no plot" >&2
	exit 0
fi
for n in $(cut -d, -f1 "$tmp/acc.csv" | sed 1d | sort -un); do
	for s in nearest bilinear trilinear; do
		awk -F, -v n="$n" -v s="$s" '$1 == n && $2 == s { print $6, $7 }' "$tmp/acc.csv" >"$tmp/$n-$s.dat"
	done
done
plots=""
for f in "$tmp"/*.dat; do
	t=$(basename "$f" .dat | sed 's/-/^3 /')
	plots="$plots${plots:+, }'$f' using 1:2 with points pointsize 1.2 title '$t'"
done
gnuplot <<PLOT
set terminal svg size 800,500 dynamic noenhanced font "sans,12"
set output "$out/accuracy.svg"
set title "Image error against the analytic Marschner-Lobb image vs render time (1 node)"
set xlabel "render time per frame (ms, log)"
set ylabel "RMSE of premultiplied RGBA"
set logscale x
set grid
set key outside right
plot $plots
PLOT
echo "accuracy.sh: wrote $out/accuracy.svg"
