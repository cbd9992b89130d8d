#!/bin/sh
# A ring of real hosts: four alignd, each in a network namespace of its own
# with its own address in 198.18.0.0/15 (the range set aside for such test
# networks) and a veth link onto a bridge in a namespace of its own, every
# link capped at 1 Gbit/s both ways (tc tbf) like a commodity LAN; the
# client and a stranger in namespaces too.  Off loopback the cluster key is
# required: nodes hold it, the client only the client key.  Checked: frames
# bit-identical to render --local; a link taken down mid-stream fails the
# stream within peer-timeout + 2 s naming the node, and once it is up again
# the ring renders without a new submit, frames identical; two nodes
# isolated at once, likewise; a host's daemon restarted; 400 sockets of the
# stranger that never finish their handshake while renders and a restart go
# on; the client's key opens no ring link.  Nothing leaves the namespaces
# the test made, and they are removed on every exit path.  Skips (exit 0,
# saying why) when not root or when namespaces cannot be made.  Every wait
# is bounded.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}" "${PROBE:?set PROBE}"
P=4 PT=2
NS=alh$$
skip() { echo "it_hosts: SKIP: $*"; exit 0; }
[ "$(id -u)" -eq 0 ] || skip "not root: network namespaces need root"
command -v ip > /dev/null 2>&1 && command -v tc > /dev/null 2>&1 || skip "no ip or tc (iproute2)"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_hosts 30
HOSTS=""
hosts_cleanup() {
	ring_cleanup
	for h in $HOSTS; do ip netns del "$NS$h" 2> /dev/null; done
}
trap hosts_cleanup EXIT
START=$(date +%s)

. "$(dirname "$0")/netnslib.sh"
netns_hosts n0 n1 n2 n3 c x
cctl() { ip netns exec "${NS}c" timeout 30 "$ALIGNCTL" "$@"; }
ms() { date +%s%3N; }

# The ring: every node on its own host, keyed; the client holds the
# client key only.
head -c 32 /dev/urandom > "$T/key" && chmod 600 "$T/key"
"$ALIGNCTL" client-key --key "$T/key" --out "$T/client.key" || fail "client-key"
mkdir -p "$T/h"
echo "key $T/client.key" > "$T/h/ring.conf"
for i in 0 1 2 3; do
	mkdir -p "$T/n$i"
	{
		echo "listen $(addr_of n$i):7070"
		echo "data-dir $T/n$i"
		echo "key $T/key"
		echo "peer-timeout $PT"
		echo "timeout 10"
		echo "log-level debug"
		for j in 0 1 2 3; do echo "node $(addr_of n$j):7170"; done
	} > "$T/n$i.conf"
	echo "$(addr_of n$i):7070" >> "$T/h/ring.conf"
done
# start I: node I's daemon on its host.
start() {
	ip netns exec "${NS}n$1" "$ALIGND" -d -f "$T/n$1.conf" -i "$1" 2>> "$T/n$1.log" &
	PIDS="$PIDS $!"
	echo $! > "$T/n$1.pid"
}
# up: until the whole ring answers status (up to 20 s).
RING_CTL=cctl
up() { wait_ring h 100; }
for i in 0 1 2 3; do start $i; done
up || { fail "the ring of $P hosts did not come up: $(cat "$T/h/status")"; exit 1; }
ok "a ring of $P hosts, $(addr_of n0) to $(addr_of n3), 1 Gbit/s links, keyed"

"$ALIGNCTL" phantom --kind marschner-lobb --size 40 --out "$T/ml.nrrd" > /dev/null || fail "phantom"
printf '0 0 0 0 0\n0.4 0.1 0.3 0.9 0\n0.6 1 0.8 0.3 0.86\n1 1 1 1 0.98\n' > "$T/tf"
printf '0 10\n30 10\n50 -20\n100 0\n160 30\n230 10\n' > "$T/angles"
OPTS="--tf $T/tf --sampling trilinear"
mkdir -p "$T/local"
"$ALIGNCTL" render --local --nodes $P --volume "$T/ml.nrrd" $OPTS --angles "$T/angles" \
	--out "$T/local/%d.exr" 2> /dev/null || fail "render --local"

# again NAME [ARGS]: the angles on the ring's volume (no upload), every
# frame bit-identical to --local.
again() {
	an=$1
	shift
	mkdir -p "$T/$an"
	cctl render --ring "$T/h/ring.conf" $OPTS --angles "$T/angles" --out "$T/$an/%d.exr" "$@" \
		2> "$T/$an.err" || return 1
	for f in "$T/local"/*.exr; do cmp -s "$f" "$T/$an/$(basename "$f")" || return 1; done
}

again first --volume "$T/ml.nrrd" &&
	ok "submitted from the client's host: frames bit-identical to render --local" ||
	fail "first render: $(cat "$T/first.err")"
grep -v '^key' "$T/h/ring.conf" > "$T/h/nokey.conf"
cctl status --ring "$T/h/nokey.conf" --timeout 5 > /dev/null 2> "$T/nokey.err" && fail "no key, served" ||
	{ grep -q 'authentication failed' "$T/nokey.err" && ok "off loopback the key is required" ||
		fail "without a key: $(cat "$T/nokey.err")"; }

# sever NAME HOSTS...: a stream is going when the hosts' links go down; it
# must fail within peer-timeout + 2 s naming one of them.  Then the links
# come up and the ring renders again, no upload.
sever() {
	cn=$1
	shift
	mkdir -p "$T/$cn"
	( k=0; while [ $k -lt 30 ]; do echo "$((k * 7)) 10"; sleep 0.3; k=$((k + 1)); done ) |
		ip netns exec "${NS}c" timeout 30 "$ALIGNCTL" render --ring "$T/h/ring.conf" $OPTS \
		--angles - --out "$T/$cn/%d.exr" 2> "$T/$cn.err" &
	cpid=$!
	sleep 1.5
	names=""
	for h in "$@"; do ip -n "$NS$h" link set eth0 down; names="$names|node ${h#n}"; done
	t0=$(ms)
	wait $cpid
	rc=$? t=$(( $(ms) - t0 ))
	frames=$(ls "$T/$cn" | wc -l)
	[ $rc -ne 0 ] && [ $t -le $(( (PT + 2) * 1000 )) ] && [ "$frames" -gt 0 ] &&
		grep -Eq "${names#|}" "$T/$cn.err" &&
		ok "links of $* down after $frames frames: the stream failed in $t ms: $(cut -c1-110 "$T/$cn.err")" ||
		fail "links of $* down: rc $rc after $t ms, $frames frames: $(cat "$T/$cn.err")"
	for h in "$@"; do ip -n "$NS$h" link set eth0 up; done
	t0=$(ms)
	up && again "$cn.back" &&
		ok "links of $* up: the ring renders again in $(( $(ms) - t0 )) ms, frames identical, no upload" ||
		fail "after the links of $* came back: $(cat "$T/h/status" "$T/$cn.back.err")"
}
sever down n2
sever isolated n1 n3

# --- one host's daemon restarted: back from its slab file, no upload
kill -TERM "$(cat "$T/n3.pid")"
k=0
while kill -0 "$(cat "$T/n3.pid")" 2> /dev/null && [ $k -lt 50 ]; do sleep 0.1; k=$((k + 1)); done
start 3
up && again restarted && ok "node 3's daemon restarted: frames identical, no upload" ||
	fail "after the restart: $(cat "$T/h/status" "$T/restarted.err")"

# --- a stranger on its own host: 100 idle and 100 slow handshakes on each
# of node 1's ports, dialled again whenever dropped, while node 1 serves a
# render, is killed and restarted, and serves again
apids=""
for c in idle slow; do
	for port in 7070 7170; do
		ip netns exec "${NS}x" timeout 40 "$PROBE" --to "$(addr_of n1):$port" --case $c \
			--count 100 --wait 15 > "$T/$c.$port.out" 2>&1 &
		apids="$apids $!"
		PIDS="$PIDS $!"
	done
done
sleep 1.5
again attacked --node 1 && ok "under 400 sockets of a stranger: a render through node 1, frames identical" ||
	fail "locked out: $(cat "$T/attacked.err")"
kill -9 "$(cat "$T/n1.pid")"
sleep 0.3
start 1
up && again reattacked --node 1 &&
	ok "node 1 killed and restarted under the attack: it rejoins, frames identical" ||
	fail "restart under attack: $(cat "$T/h/status" "$T/reattacked.err")"
for p in $apids; do wait "$p"; done
grep -q 'dropped [0-9]* connections still in their handshake' "$T/n1.log" &&
	ok "the stranger's handshakes were dropped: $(cut -c1-60 "$T/idle.7070.out")" ||
	fail "no handshake dropped: $(cat "$T"/*.out)"

# --- the client's key opens no ring link
out=$(ip netns exec "${NS}c" timeout 10 "$PROBE" --case ringhello --ring "$T/h/ring.conf" \
	--node 2 --to "$(addr_of n2):7170")
case "$out" in "refused: "*"wrong key (the ring port takes the nodes' key"*)
	ok "the client's key on a ring port: $out" ;;
*) fail "ringhello with the client key: $out" ;; esac

echo "it_hosts: $FAILS failures in $(( $(date +%s) - START )) s"
[ "$FAILS" -eq 0 ]
