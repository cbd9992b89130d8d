#!/bin/sh
# Rings of 1 to 4 alignd processes on 127.0.0.1: submit, align through
# 45/135/225/315 and back, bit for bit against align_dvol in alignctl, bytes
# per link equal to align_plan_count; malformed messages on both ports; a
# client hanging up mid-stream; a killed node.  Every wait is bounded and
# every daemon is killed on exit.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}" "${PROBE:?set PROBE}"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_ring 20

# The rotation: small steps, onto, across and off every boundary, a full
# turn and beyond, and back.
cat > "$T/angles" <<'EOF'
# yaw [pitch [roll]]
0
10
30
44
45
46
90
134.5
135
136
180
224
225
226.5
270
314
315
316
359
360 0 0
-30
405
0
EOF

# align_ring NAME P VOLUME-OPTIONS...: submit, align, diff with --local.
check_ring() {
	name=$1 p=$2 entry=$3
	shift 3
	d=$T/$name
	if ! ctl submit --ring "$d/ring.conf" --node "$entry" "$@" > "$d/submit.out" 2> "$d/submit.err"; then
		fail "$name: submit: $(cat "$d/submit.err")"
		return
	fi
	ctl align --ring "$d/ring.conf" --node "$entry" --angles "$T/angles" --checksums \
		> "$d/ring.out" 2> "$d/align.err" || fail "$name: align: $(cat "$d/align.err")"
	ctl align --local --nodes "$p" "$@" --angles "$T/angles" --checksums \
		> "$d/local.out" 2>&1 || fail "$name: align --local: $(cat "$d/local.out")"
	if cmp -s "$d/ring.out" "$d/local.out" && [ -s "$d/ring.out" ]; then
		ok "$name: $(grep -c '^yaw' "$d/ring.out") angles bit-exact, bytes per link as predicted"
	else
		fail "$name: ring and align_dvol differ"
		diff "$d/ring.out" "$d/local.out" | head -10
	fi
	# 360 degrees later every node holds what it was given.
	first=$(sed -n 's/.*node \([0-9]*\) slots.* crc \(0x[0-9a-f]*\)/\1 \2/p' "$d/submit.out")
	now=$(ctl status --ring "$d/ring.conf" --checksums | sed -n 's/^node \([0-9]*\):.*crc \(0x[0-9a-f]*\)$/\1 \2/p')
	[ "$first" = "$now" ] && ok "$name: back at 0 degrees, the submitted bits" ||
		fail "$name: after the turn: '$now', submitted '$first'"
}

START=$(date +%s)

# --- configuration check
printf 'node 127.0.0.1:1\nindex 0\nlisten 127.0.0.1:0\ndata-dir none\n' > "$T/good.conf"
printf 'node 127.0.0.1:1\nlisen 127.0.0.1:0\ntimeout 0\nlisten\n' > "$T/bad.conf"
"$ALIGND" -n -f "$T/good.conf" 2> /dev/null && ok "alignd -n accepts a good file" ||
	fail "alignd -n refused a good file"
if "$ALIGND" -n -f "$T/bad.conf" -i 0 2> "$T/bad.err"; then
	fail "alignd -n accepted a bad file"
else
	grep -q "bad.conf:2: unknown directive 'lisen'" "$T/bad.err" &&
		grep -q "bad.conf:3: timeout must be" "$T/bad.err" &&
		grep -q "bad.conf:4: 'listen' needs a value" "$T/bad.err" &&
		ok "alignd -n names each bad line" || fail "alignd -n said: $(cat "$T/bad.err")"
fi
printf 'node 127.0.0.1:1\nindex 0\nlisten 0.0.0.0:0\ndata-dir none\n' > "$T/open.conf"
"$ALIGND" -n -f "$T/open.conf" 2> "$T/open.err" && fail "alignd -n took 0.0.0.0 with no key" ||
	{ grep -q "open.conf:3: 0.0.0.0:0 is not a loopback address" "$T/open.err" &&
		ok "alignd -n names the line of an address open without a key" ||
		fail "alignd -n, 0.0.0.0 without a key: $(cat "$T/open.err")"; }

# --- rings of 1 to 4, slab and cyclic, pads 0 to 2, entries anywhere
start_ring r1 1 && check_ring r1 1 0 --phantom ramp --size 9 --pad 0 && stop_ring r1
start_ring r2 2 && check_ring r2 2 1 --phantom ramp --size 12 --pad 2 && stop_ring r2
start_ring r3 3 && check_ring r3 3 0 --phantom ramp --size 13 --partition cyclic --pad 1
# 13 slots rounded up to 15: node 1 owns 1, 4, 7, 10, 13 and, with its
# pads, holds all 15.
grep -q '^  node 1 slots 1, 4, \.\.\., 13 (5 owned, one in 3; 15 held)' "$T/r3/submit.out" &&
	ok "r3: submit names a cyclic node's slots" ||
	fail "r3: cyclic slots: $(grep 'node 1' "$T/r3/submit.out")"
ctl status --ring "$T/r3/ring.conf" | grep -q '^node 2: volume 13x.*slots 2, 5, \.\.\., 14 (5 owned' &&
	ok "r3: status names a cyclic node's slots" ||
	fail "r3: status: $(ctl status --ring "$T/r3/ring.conf" | grep 'node 2')"
start_ring r4 4 && check_ring r4 4 2 --phantom ramp --size 14 --pad 1

# --- malformed messages on a client port and a ring port
d=$T/r3
cport=$(sed -n 1p "$d/ring.conf")
rport=127.0.0.1:$(awk '/^ring/ {print $2}' "$d/n1/alignd.ports")
for c in magic version length checksum garbage type nohello; do
	for to in "$cport" "$rport"; do
		out=$(probe --to "$to" --case "$c")
		case "$c:$out" in
		magic:"refused ALIGN_EPROTO"*|garbage:"refused ALIGN_EPROTO"*|version:"refused ALIGN_EUNSUPPORTED"*|\
		length:"refused ALIGN_ELIMIT"*|checksum:"refused ALIGN_ECHECKSUM"*|type:"refused"*|nohello:"refused"*)
			;;
		*) fail "probe $c on $to: $out" ;;
		esac
	done
done
probe --to "$cport" --case truncated > /dev/null
probe --to "$rport" --case truncated > /dev/null
if ctl status --ring "$d/ring.conf" --checksums > "$d/after-probe" 2>&1 &&
	grep -q 'volume 13x13x13' "$d/after-probe"; then
	ok "malformed messages refused with the right codes; the ring kept its volume and serves"
else
	fail "after the probes: $(cat "$d/after-probe")"
fi

# --- a client that hangs up in the middle of a submit
probe --to "$cport" --case midstream > /dev/null
sleep 0.3
if ctl status --ring "$d/ring.conf" > "$d/mid" 2>&1 && ! grep -q busy "$d/mid" &&
	[ "$(grep -c 'volume 13x13x13' "$d/mid")" -eq 3 ]; then
	ok "client gone mid-submit: the ring serves, every node kept the volume it held"
else
	fail "after a client left mid-submit: $(cat "$d/mid")"
fi
ctl submit --ring "$d/ring.conf" --phantom sphere --size 16 > /dev/null 2> "$d/resubmit.err" &&
	printf '20\n100\n' | ctl align --ring "$d/ring.conf" --node 1 --angles - > /dev/null 2>&1 &&
	ok "resubmit and align after the abandoned submit" || fail "resubmit: $(cat "$d/resubmit.err")"
stop_ring r3

# --- a killed node: the client fails fast, naming it
d=$T/r4
kill -9 "$(cat "$d/n2.pid")"
t0=$(date +%s)
printf '10\n' | ctl align --ring "$d/ring.conf" --node 0 --angles - > /dev/null 2> "$d/killed.err"
rc=$?
t1=$(date +%s)
if [ $rc -ne 0 ] && [ $((t1 - t0)) -le 5 ] && grep -q 'node 2' "$d/killed.err"; then
	ok "killed node 2: client failed in $((t1 - t0)) s: $(cat "$d/killed.err")"
else
	fail "killed node: rc $rc after $((t1 - t0)) s: $(cat "$d/killed.err")"
fi
ctl status --ring "$d/ring.conf" --node 3 > /dev/null 2> "$d/killed2.err"
grep -q 'node 2' "$d/killed2.err" && ok "status names the dead node: $(cat "$d/killed2.err")" ||
	fail "status after the kill: $(cat "$d/killed2.err")"
stop_ring r4

# --- SIGTERM shuts down cleanly
start_ring term 2 && {
	kill -TERM "$(cat "$T/term/n0.pid")"
	i=0
	while kill -0 "$(cat "$T/term/n0.pid")" 2>/dev/null && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
	if ! kill -0 "$(cat "$T/term/n0.pid")" 2>/dev/null && grep -q stopped "$T/term/n0.log"; then
		ok "SIGTERM: clean shutdown"
	else
		fail "SIGTERM did not stop node 0"
	fi
	stop_ring term
}

echo "it_ring: $FAILS failures in $(( $(date +%s) - START )) s"
[ "$FAILS" -eq 0 ]
