#!/bin/sh
# alignctl's command line: help, exit codes, the Table 1 CSV.
set -u
A=${ALIGNCTL:?}
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
expect() { # expect CODE CMD... : exit status
	want=$1; shift
	"$@" >/dev/null 2>&1; got=$?
	[ "$got" -eq "$want" ] && ok || no "$* exited $got, wanted $want"
}
expect 0 "$A" --help
expect 0 "$A" --version
expect 2 "$A"
expect 2 "$A" frobnicate
expect 0 "$A" model --help
expect 2 "$A" model
expect 2 "$A" model nosuchtable
expect 2 "$A" model table1 --bogus
"$A" --help | grep -q 'model' && ok || no "--help lists no commands"
"$A" frobnicate 2>&1 | grep -q "unknown command 'frobnicate'" && ok || no "unknown command not named"
csv=$("$A" model table1 --csv)
[ "$(echo "$csv" | head -n 1)" = "step_deg,n,unit_shifts,long_shifts,max_shift,ring_rounds" ] && ok || no "CSV header"
[ "$(echo "$csv" | wc -l)" -eq 9 ] && ok || no "CSV rows"
echo "$csv" | grep -q '^1,128,89\.' && ok || no "1-degree N=128 row"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
