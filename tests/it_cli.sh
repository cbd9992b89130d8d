#!/bin/sh
# alignctl's command line: help, exit codes, the Table 1 CSV, values that
# must be wholly numbers.
set -u
A=${ALIGNCTL:?}
pass=0 fail=0
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
expect() { # expect CODE CMD... : exit status
	want=$1; shift
	"$@" >/dev/null 2>&1; got=$?
	[ "$got" -eq "$want" ] && ok || no "$* exited $got, wanted $want"
}
says() { # says CODE TEXT CMD... : exit status CODE, and stderr holds TEXT
	want=$1 text=$2
	shift 2
	out=$("$@" </dev/null 2>&1 >/dev/null)
	got=$?
	[ "$got" -eq "$want" ] && case $out in *"$text"*) true ;; *) false ;; esac && ok ||
		no "$*: exited $got, wanted $want and '$text': $out"
}
expect 0 "$A" --help
expect 0 "$A" --version
# One volume source, a phantom that exists, demo's ranges: usage errors.
says 2 "submit: --volume and --phantom: give one" "$A" submit --ring /dev/null --volume x.nrrd --phantom sphere
says 2 "align --local: --volume and --phantom: give one" "$A" align --local --nodes 2 --volume x.nrrd --phantom sphere --angles -
says 2 "phantom: --kind: unknown phantom 'bogus'" "$A" phantom --kind bogus --size 3 --out "$T/p.nrrd"
says 2 "demo: --nodes '17': want a whole number, 1..16" "$A" demo --nodes 17
says 2 "demo: --size '1025': want a whole number, 2..1024" "$A" demo --size 1025
says 2 "every --nodes is above every --n (512 > 256)" "$A" model scale --n 256 --nodes 512
# A frame past the machine's memory is refused before it is made (32768^2:
# 51.5 GB with the writer's copies), where the machine has less.
if [ "$(awk '/^MemTotal/ {print ($2 * 1024 < 51539607552)}' /proc/meminfo)" = 1 ]; then
	echo 0 | "$A" render --local --volume phantom:sphere:8 --size 32768x32768 --out "$T/big%d.png" \
		2>"$T/big.err" >/dev/null
	[ $? -eq 1 ] && grep -q "a 32768x32768 frame takes 51.5 GB" "$T/big.err" && [ ! -e "$T/big0.png" ] &&
		ok || no "a frame past memory: $(cat "$T/big.err")"
fi
mkfifo "$T/calib.fifo"
says 1 "calib.fifo is a FIFO, not a regular file" timeout 10 "$A" model scale --calibration "$T/calib.fifo"
says 1 "nonexistent.calib: No such file or directory" "$A" model scale --calibration "$T/nonexistent.calib"
expect 2 "$A"
expect 2 "$A" frobnicate
expect 0 "$A" model --help
expect 2 "$A" model
expect 2 "$A" model nosuchtable
expect 2 "$A" model table1 --bogus
"$A" --help | grep -q 'model' && ok || no "--help lists no commands"
"$A" --help | grep -qw 'probe' && no "--help lists the test rig's probe" || ok
expect 2 "$A" probe
# Options as getopt_long reads them: --opt=value, a unique prefix, and a
# stray argument, a missing value or an unknown option as usage errors.
expect 0 "$A" phantom --kind=sphere --size=4 --out=/dev/null.nrrd --help
expect 0 "$A" model table1 --cs
expect 2 "$A" phantom --kind sphere --size 4 stray
expect 2 "$A" render --local --volume
expect 2 "$A" bench accuracy --bogus
"$A" model scale --links 2>&1 | grep -q "model scale: --links needs a value" && ok ||
	no "a missing value is not named"
"$A" frobnicate 2>&1 | grep -q "unknown command 'frobnicate'" && ok || no "unknown command not named"
says 2 "model scale: --check takes no value ('--check=1')" "$A" model scale --check=1
"$A" render --local --volume phantom:sphere:8 --sam 2 2>&1 |
	grep -q "ambiguous option '--sam' (--sampling, --samples)" && ok ||
	no "an ambiguous prefix is not named as one"
csv=$("$A" model table1 --csv)
[ "$(echo "$csv" | head -n 1)" = "step_deg,n,unit_shifts,long_shifts,max_shift,ring_rounds" ] && ok || no "CSV header"
[ "$(echo "$csv" | wc -l)" -eq 9 ] && ok || no "CSV rows"
echo "$csv" | grep -q '^1,128,89\.' && ok || no "1-degree N=128 row"
# Every numeric value is wholly a number (client/input.c), or a usage error
# naming it: trailing junk, a sign where none belongs, hexadecimal, blanks.
junk() { # OPTION VALUE [COMMAND...]: exit 2, and the message quotes VALUE
	opt=$1 val=$2
	shift 2
	out=$("$@" "$opt" "$val" </dev/null 2>&1 >/dev/null)
	got=$?
	[ "$got" -eq 2 ] && case $out in *"'$val'"*) true ;; *) false ;; esac && ok ||
		no "$* $opt '$val': exited $got: $out"
}
R="$A render --local --volume phantom:sphere:8"
for v in 10x12junk 10x-12 -10x12 "10x12 " 0x10x12; do junk --size "$v" $R; done
for v in 1.5x 0x2 nan 1e999 -inf; do junk --zoom "$v" $R; done
for v in 1,2,3junk 1,,2,3 1,2, 0x1,2,3; do junk --light "$v" $R; done
for v in 0.3,0.7,0.3,20x "0.3 0.7 0.3"; do junk --shading "$v" $R; done
junk --ert 0.5junk $R
junk --samples 2x $R
junk --nodes 2.5 $R
junk --background 0,0,1junk $R
junk --spacing 1,2,3junk $R
junk --max-volume 4Kjunk $R
junk --raw 16,16,16x,u8 $R
# A crop in voxel indices takes whole numbers; one that is not a number is
# not blamed on its order.
junk --crop 0,1.5,0,3,0,3 $R
"$A" render --local --volume phantom:sphere:8 --crop 0,-inf,0,3,0,3 2>&1 |
	grep -q 'six finite numbers' && ok || no "--crop -inf: misleading message"
# A cut that keeps nothing says so (and renders the empty frames asked for).
for cut in "--crop 40,50,0,3,0,3" "--clip 1,0,0,-5"; do
	out=$(echo 0 0 | "$A" render --local --volume phantom:sphere:8 $cut --out - 2>&1 >/dev/null)
	[ $? -eq 0 ] && case $out in *"leaves nothing"*) true ;; *) false ;; esac && ok ||
		no "render $cut: no note that nothing is left: $out"
done
out=$(echo 0 0 | "$A" render --local --volume phantom:sphere:8 --clip 1,0,0,4 --out - 2>&1 >/dev/null)
case $out in *"leaves nothing"*) no "a half-cut is said to leave nothing" ;; *) ok ;; esac
# --pause paces --interactive only.
expect 2 "$A" render --local --volume phantom:sphere:8 --pause 1 --out -
# World cuts on a ring need the volume: a usage error before connecting.
expect 2 "$A" render --ring /nonexistent --tf /dev/null --clip 1,0,0,5 --out -
junk --timeout 5s "$A" render --ring /dev/null
junk --node +1 "$A" render --ring /dev/null
junk --size 16x "$A" phantom --kind sphere --out /dev/null
junk --size 16x "$A" demo
junk --frames 3junk "$A" demo
junk --spacing 1,2,3junk "$A" submit --ring /dev/null --volume x
junk --sizes 16,32x "$A" bench accuracy
for v in 8x -8 " 8" +8 ""; do
	echo 0 | "$A" render --local --volume "phantom:sphere:$v" --out - >/dev/null 2>err
	[ $? -eq 1 ] && grep -q "want phantom:KIND:N" err && ok || no "phantom:sphere:'$v': $(cat err)"
done
rm -f err
# A ring command without a volume is a usage error that names every form
# --volume takes (client/volsrc.c).
printf '127.0.0.1:1\n' > "$T/ring.conf"
for cmd in "submit --ring $T/ring.conf" "align --local --nodes 2 --angles -"; do
	says 2 "NIfTI .nii/.nii.gz, raw with --raw NX,NY,NZ,TYPE, or phantom:KIND:N" $A $cmd
done
# A value out of an integer option's range names the range.
S="$A submit --ring $T/ring.conf --volume x"
says 2 "submit: --pad '4': want a whole number of pad slices, 0..3" $S --pad 4
says 2 "submit: --node '1024': want a node index, 0..1023" $S --node 1024
says 2 "submit: --timeout '0': want a whole number of seconds, 1..86400" $S --timeout 0
says 2 "align: --nodes '0': want a whole number of nodes, 1 up to the volume's x size" \
	$A align --local --volume x --angles - --nodes 0
says 2 "render: --node '1024': want a node index, 0..1023" $A render --ring /dev/null --node 1024
# An option of another mode is a usage error naming the mode it is for,
# as --latest is.
L="$A render --local --volume phantom:sphere:8 --out -"
for o in "--key x" "--node 1" "--timeout 5"; do
	says 2 "render: ${o% *} is for --ring" $L $o
	says 2 "align: ${o% *} is for --ring" $A align --local --nodes 2 --volume x --angles - $o
done
says 2 "render: --node is for --ring" $A render --mpi --volume x --out - --node 1
says 2 "render: --nodes is for --local and --mpi" $A render --ring "$T/ring.conf" --tf x \
	--out - --nodes 3
says 2 "align: --nodes is for --local" $A align --ring "$T/ring.conf" --angles - --nodes 3
for o in "--volume x" "--pad 1" "--partition cyclic" "--sampling trilinear"; do
	says 2 "align: ${o% *} is for --local" $A align --ring "$T/ring.conf" --angles - $o
	says 2 "status: ${o% *} is for submit and align --local" $A status --ring "$T/ring.conf" $o
done
says 2 "submit: --nodes is for align --local" $S --nodes 3
says 2 "submit: --angles is for align" $S --angles -
says 2 "align: say one of --local, --ring FILE" $A align --local --ring "$T/ring.conf" \
	--nodes 2 --volume x --angles -
# More nodes than the volume is wide: the limit, and where it comes from.
echo 0 >"$T/a"
says 1 "render: --nodes 17: want 1..16, the x size of phantom:sphere:16" \
	$A render --local --volume phantom:sphere:16 --nodes 17 --angles "$T/a" --out -
says 1 "align: --nodes 9: want 1..8, the x size of --phantom ramp" \
	$A align --local --phantom ramp --size 8 --nodes 9 --angles "$T/a"
# alignd's node index: digits only, else a usage error (2) before the
# configuration is looked at.
if [ -n "${ALIGND:-}" ]; then
	"$ALIGND" -n -i 0 -f /nonexistent >/dev/null 2>&1
	[ $? -eq 1 ] && ok || no "alignd -i 0 is not taken"
	for v in "" " 1" +1 1x -1; do
		"$ALIGND" -n -i "$v" -f /nonexistent >/dev/null 2>&1
		[ $? -eq 2 ] && ok || no "alignd -i '$v' taken"
	done
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
