#!/bin/sh
# alignctl model scale with a fixed calibration: the structure of its
# predictions, never wall-clock numbers.  Monotonic in link speed, binary
# swap's log2 P rounds, alignment's bytes equal to the library's plans as
# `model figures` reports them, tiles the shorter way, no communication on one node, radix-k never
# worse than binary swap, the same output twice, clear errors.
set -u
A=${ALIGNCTL:?}
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
T=$(mktemp -d "${TMPDIR:-/tmp}/it_model_scale.XXXXXX")
trap 'rm -rf "$T"' EXIT
cat >"$T/calib" <<'EOF'
# a made-up machine, so that every number below is the model's alone
ns_sample 10
samples_per_voxel 0.8
ns_local 0.1
ns_warp 5
ns_composite 2
ns_resample 3
ns_client 6
round_us 20
tcp_mbps 20000
cores 2
load 0
EOF
run() { "$A" model scale --calibration "$T/calib" --n 32,64 --nodes 1,2,3,4,6,8,16 \
	--links 1,10,100 "$@"; }
run --csv >"$T/a.csv" 2>"$T/err" && ok || no "model scale --csv failed: $(cat "$T/err")"
run --csv >"$T/b.csv" 2>&1
cmp -s "$T/a.csv" "$T/b.csv" && ok || no "two runs differ"
head -n 1 "$T/a.csv" | grep -q '^algo,n,nodes,link_gbps,frame_ms,fps,' && ok || no "CSV header"
rows=$(awk 'END { print NR - 1 }' "$T/a.csv")
[ "$rows" -eq $((4 * 2 * 7 * 3)) ] && ok || no "expected 168 rows, got $rows"

# Faster links never make a frame slower (rows come by N, link, P).
awk -F, 'NR > 1 { k = $1 "," $2 "," $3; if ((k in last) && $6 < last[k] * (1 - 1e-9))
	{ print "slower at " k " " $4 " Gbit/s"; bad = 1 } last[k] = $6 } END { exit bad }' \
	"$T/a.csv" && ok || no "fps not monotonic in link speed"
# ... and the slowest link is slower than the fastest wherever bytes move.
awk -F, 'NR > 1 && $3 > 1 { k = $1 "," $2 "," $3; if ($4 == 1) s[k] = $6; if ($4 == 100) f[k] = $6 }
	END { for (k in s) if (!(f[k] > s[k])) { print k; bad = 1 } exit bad }' "$T/a.csv" &&
	ok || no "100 Gbit/s is not faster than 1 Gbit/s"
# Binary swap: log2 P rounds for powers of two, one more (the fold) otherwise.
awk -F, 'NR > 1 && $1 == "bswap" { p = $3; r = 0; while (2 ^ (r + 1) <= p) r++;
	if (2 ^ r < p) r++; if ($13 != r) { print "P=" p " rounds " $13 " want " r; bad = 1 } }
	END { exit bad }' "$T/a.csv" && ok || no "binary-swap round count"
# Radix-k's factors multiply to P, and on powers of two it is never slower
# than binary swap (all-2 factors are binary swap; elsewhere binary swap's
# fold gathers from fewer nodes, which can win on latency).
awk -F, 'NR > 1 && $1 == "radixk" { n = split($18, k, "x"); p = 1; for (i = 1; i <= n; i++) p *= k[i];
	if (p != $3) { print "P=" $3 " factors " $18; bad = 1 } } END { exit bad }' "$T/a.csv" &&
	ok || no "radix-k factors"
awk -F, 'NR > 1 && ($3 == 1 || $3 == 2 || $3 == 4 || $3 == 8 || $3 == 16) {
	k = $2 "," $3 "," $4; if ($1 == "bswap") b[k] = $6; if ($1 == "radixk") r[k] = $6 }
	END { for (k in b) if (r[k] < b[k] * (1 - 1e-9)) { print k; bad = 1 } exit bad }' "$T/a.csv" &&
	ok || no "radix-k slower than binary swap"
# One node: nothing crosses a link, for every algorithm.
awk -F, 'NR > 1 && $3 == 1 && ($9 != 0 || $10 != 0 || $13 != 0 || $14 != 0 || $15 != 0 || $17 != 0) {
	print; bad = 1 } END { exit bad }' "$T/a.csv" && ok || no "communication on one node"
# More nodes than one: alignment moves bytes, the others too.
awk -F, 'NR > 1 && $3 > 1 && !($15 > 0) { print; bad = 1 } END { exit bad }' "$T/a.csv" &&
	ok || no "no bytes on a ring"
# Alignment's bytes are the plans' (model figures: mean over 1..45 degrees).
for n in 32 64; do
	for p in 2 3 8; do
		want=$("$A" model figures --n $n --nodes $p --step 1 --csv |
			awk -F, 'NR > 2 { s += $6; k++ } END { printf "%.6g", s / k }')
		got=$(awk -F, -v n=$n -v p=$p '$1 == "align" && $2 == n && $3 == p && $4 == 10 { print $16 }' "$T/a.csv")
		[ "$got" = "$want" ] && ok || no "N=$n P=$p: plan bytes $got, model figures says $want"
	done
done
# Tiles go to the entry the shorter way (as test_node sees alignd send
# them): the busiest link carries floor(P/2) of the P tiles of the base
# image beside the alignment's bytes (the base image: twice P = 2's tile).
awk -F, 'NR > 1 && $1 == "align" && $4 == 10 { t[$2 "," $3] = $15 - $17 }
	END { for (k in t) { split(k, a, ","); b = 2 * t[a[1] ",2"]; want = int(a[2] / 2) * b / a[2];
		if (t[k] - want > 1e-4 * b || want - t[k] > 1e-4 * b) {
			print "N=" a[1] " P=" a[2] ": tile bytes " t[k] " want " want; bad = 1 } }
		exit bad }' "$T/a.csv" && ok || no "tile bytes on the busiest link"
# The text table names what it read and every algorithm.
run >"$T/table" 2>&1 && ok || no "text table failed"
grep -q "costs from $T/calib" "$T/table" && ok || no "table does not name its calibration"
for w in align shear3 bswap radixk; do grep -q "$w" "$T/table" && ok || no "table lacks $w"; done
# A calibration round-trips through --calibrate's file format.
"$A" model scale --calibration "$T/calib" --calibrate "$T/copy" >/dev/null 2>&1
"$A" model scale --calibration "$T/copy" --n 32,64 --nodes 1,2,3,4,6,8,16 --links 1,10,100 --csv \
	>"$T/c.csv" 2>&1
cmp -s "$T/a.csv" "$T/c.csv" && ok || no "calibration file does not round-trip"

# Errors: what was wrong, by name.
expect() { # expect CODE PATTERN CMD...
	want=$1 pat=$2; shift 2
	"$@" >"$T/out" 2>&1; got=$?
	[ "$got" -eq "$want" ] && grep -q -- "$pat" "$T/out" && ok ||
		no "$* exited $got (wanted $want) saying: $(head -c 300 "$T/out")"
}
sed 's/^round_us.*/round_us fast/' "$T/calib" >"$T/bad1"
expect 1 "bad1:9: round_us needs one positive number" "$A" model scale --calibration "$T/bad1"
grep -v '^tcp_mbps' "$T/calib" >"$T/bad2"
expect 1 "no 'tcp_mbps' line" "$A" model scale --calibration "$T/bad2"
echo "frobs 3" >>"$T/bad2"
expect 1 "unknown key 'frobs'" "$A" model scale --calibration "$T/bad2"
expect 1 "none: No such file or directory" "$A" model scale --calibration "$T/none"
expect 2 "unknown option '--bogus'" "$A" model scale --bogus
expect 2 "bad value 'x' for --links" "$A" model scale --links x
expect 2 "not in 2..4096" "$A" model scale --calibration "$T/calib" --n 8192
expect 2 "--links needs a value" "$A" model scale --links
expect 0 "radix-k" "$A" model scale --help
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
