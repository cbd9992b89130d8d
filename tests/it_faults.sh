#!/bin/sh
# Faults and bad input on rings of alignd processes on 127.0.0.1: a node
# killed mid-rotation, restarted and serving from its saved slab without a
# new upload, bit for bit; a node stopped past the heartbeat; links dropped
# and restored; a corrupt slab file named and never rendered from; a client
# sending half a message, one that never reads its frames, fifty at once,
# and one sending garbage at full speed -- the daemon's memory bounded
# throughout; and a keyed ring: the right key works, a wrong or missing key
# is refused; 400 sockets of strangers that never finish their handshake
# lock out neither clients nor a restarted node; a client's key opens no
# ring link and a node's cannot replace a live one; a readable key file, a
# client key on a node or an unkeyed public address is refused at start-up.
# Every wait is bounded and every daemon is killed on exit.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}" "${PROBE:?set PROBE}"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_faults 30

# same NAME DIR: every frame of DIR as the local frames.
same() {
	n=0 s=0
	for f in "$T/local"/*.exr; do
		n=$((n + 1))
		cmp -s "$f" "$T/$1/$2/$(basename "$f")" && s=$((s + 1))
	done
	[ "$n" -gt 0 ] && [ "$s" -eq "$n" ]
}

# render_again NAME DIR [ARGS]: the angles on the ring's volume, no upload.
render_again() {
	rn=$1 rd=$2
	shift 2
	mkdir -p "$T/$rn/$rd"
	ctl render --ring "$T/$rn/ring.conf" $OPTS --angles "$T/angles" --out "$T/$rn/$rd/%02d.exr" \
		"$@" 2> "$T/$rn/$rd.err"
}

START=$(date +%s)
ctl phantom --kind marschner-lobb --size 18 --out "$T/ml.nrrd" > /dev/null || fail "phantom"
printf '0 0 0 0 0\n0.4 0.1 0.3 0.9 0\n0.6 1 0.8 0.3 0.86\n1 1 1 1 0.98\n' > "$T/tf"
OPTS="--tf $T/tf --sampling trilinear"
printf '0 10\n30 10\n50 -20\n100 0\n160 30\n230 10\n' > "$T/angles"
mkdir -p "$T/local"
ctl render --local --nodes 3 --volume "$T/ml.nrrd" $OPTS --angles "$T/angles" \
	--out "$T/local/%02d.exr" 2> /dev/null || fail "render --local"

RING_EXTRA="peer-timeout 2
client-timeout 2
max-clients 4
client-queue 1M
max-inflight 4"
start_ring f 3 || exit 1
d=$T/f
mkdir -p "$d/first"
ctl render --ring "$d/ring.conf" --volume "$T/ml.nrrd" $OPTS --angles "$T/angles" \
	--out "$d/first/%02d.exr" 2> "$d/first.err" && same f first &&
	ok "unkeyed ring of 3: frames as render --local" || fail "first render: $(cat "$d/first.err")"
for i in 0 1 2; do
	[ -s "$d/n$i/alignd.slab" ] && [ -s "$d/n$i/alignd.volume" ] || fail "node $i saved no slab"
done

# --- kill -9 mid-rotation: the client fails fast, naming the node
( echo "0 10"; sleep 0.6; echo "40 10"; sleep 0.6; echo "80 10"; sleep 1 ) |
	"$ALIGNCTL" render --ring "$d/ring.conf" $OPTS --angles - --out "$d/k%d.exr" \
	2> "$d/killed.err" &
cpid=$!
sleep 0.8
kill -9 "$(pid_of f 1)"
t0=$(date +%s)
wait $cpid
rc=$?
t=$(( $(date +%s) - t0 ))
[ $rc -ne 0 ] && [ $t -le 6 ] && grep -q 'node 1' "$d/killed.err" &&
	ok "kill -9 node 1 mid-rotation: client failed in $t s: $(cut -c1-110 "$d/killed.err")" ||
	fail "kill -9: rc $rc after $t s: $(cat "$d/killed.err")"

# --- it restarts from its slab file; no upload, the same frames
restart_node f 1
wait_ring f || fail "ring did not come back after the restart"
ids=$(sed -n 's/.*, id \([0-9a-f]*\).*/\1/p' "$d/status" | sort -u)
[ "$(grep -c 'volume 18x18x18' "$d/status")" -eq 3 ] && [ "$(echo "$ids" | wc -l)" -eq 1 ] &&
	ok "node 1 restarted: all 3 nodes hold volume $ids again" || fail "after restart: $(cat "$d/status")"
render_again f restarted && same f restarted &&
	ok "frames after the restart bit-identical to render --local, nothing resubmitted" ||
	fail "after the restart: $(cat "$d/restarted.err")"

# --- SIGSTOP past the heartbeat: detected in bounded time; after SIGCONT
# the ring serves again, still without an upload
kill -STOP "$(pid_of f 2)"
sleep 0.3
t0=$(date +%s)
ctl status --ring "$d/ring.conf" --node 0 --timeout 10 > /dev/null 2> "$d/stopped.err"
rc=$?
t=$(( $(date +%s) - t0 ))
sleep 1
grep -q 'neighbour silent for 2 s (peer-timeout)' "$d/n0.log" "$d/n1.log" && [ $rc -ne 0 ] && [ $t -le 5 ] &&
	ok "SIGSTOP node 2: silence found, request failed in $t s: $(cut -c1-100 "$d/stopped.err")" ||
	fail "SIGSTOP: rc $rc after $t s: $(cat "$d/stopped.err")"
kill -CONT "$(pid_of f 2)"
wait_ring f && render_again f resumed && same f resumed &&
	ok "SIGCONT: the ring serves again, frames bit-identical, nothing resubmitted" ||
	fail "after SIGCONT: $(cat "$d/status" "$d/resumed.err" 2>/dev/null)"

# --- links dropped and restored: node 0 restarted (SIGTERM) drops both
kill -TERM "$(pid_of f 0)"
i=0
while kill -0 "$(pid_of f 0)" 2>/dev/null && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
restart_node f 0
wait_ring f && render_again f relinked && same f relinked &&
	grep -q 'link to left neighbour node 0 .* is up' "$d/n1.log" &&
	ok "links to node 0 dropped and restored: frames bit-identical" ||
	fail "after relinking: $(cat "$d/relinked.err" 2>/dev/null)"

cport=$(sed -n 1p "$d/ring.conf")
# --- half a message, then nothing: timed out, the others served
t0=$(date +%s)
out=$(probe --to "$cport" --case half --wait 8)
t=$(( $(date +%s) - t0 ))
case "$out" in
"refused ALIGN_ETIMEDOUT: half a message"*) [ $t -le 4 ] && ctl status --ring "$d/ring.conf" > /dev/null &&
	ok "half a message: dropped after $t s ($out); the ring serves" || fail "half: $t s" ;;
*) fail "half a message: $out after $t s" ;;
esac

# --- a client that never reads its frames: paused, then dropped; memory
# bounded meanwhile, other clients served
p0=$(pid_of f 0)
before=$(rss "$p0")
probe --to "$cport" --case noread --wait 10 > "$d/noread.out" &
npid=$!
sleep 1.5
during=$(rss "$p0")
ctl status --ring "$d/ring.conf" --timeout 2 > /dev/null 2>&1 && served=1 || served=0
wait $npid
grep -q 'answers not read' "$d/n0.log" && grep -q '^dropped by the node' "$d/noread.out" &&
	[ $((during - before)) -lt 16384 ] && [ $served -eq 1 ] &&
	ok "a client not reading: $(cat "$d/noread.out"); VmRSS ${before} -> ${during} kB; others served" ||
	fail "noread: $(cat "$d/noread.out"), VmRSS $before -> $during kB, served $served"

# --- fifty clients at once: max-clients served, the rest refused cleanly
out=$(probe --to "$cport" --case many --count 50)
[ "$out" = "50 clients: 4 served, 46 refused, 0 neither" ] &&
	grep -q 'too many clients' "$d/n0.log" && ok "fifty at once: $out (max-clients 4)" ||
	fail "fifty at once: $out"

# --- garbage at full speed for 3 s: responsive, memory bounded
before=$(rss "$p0")
probe --to "$cport" --case flood --wait 3 > "$d/flood.out" &
fpid=$!
slow=0 k=0
while [ $k -lt 4 ]; do
	sleep 0.5
	ctl status --ring "$d/ring.conf" --timeout 2 > /dev/null 2>&1 || slow=$((slow + 1))
	k=$((k + 1))
done
during=$(rss "$p0")
wait $fpid
[ $slow -eq 0 ] && [ $((during - before)) -lt 16384 ] && kill -0 "$p0" &&
	ok "garbage for 3 s ($(cat "$d/flood.out")): status answered every time, VmRSS ${before} -> ${during} kB" ||
	fail "flood: $slow status failures, VmRSS $before -> $during kB"

# --- a corrupt slab file: named, never rendered from, until resubmitted
cp "$d/n1/alignd.slab" "$T/old.slab"
printf '\377' | dd of="$d/n1/alignd.slab" bs=1 seek=100 conv=notrunc 2> /dev/null
kill -9 "$(pid_of f 1)"
sleep 0.2
restart_node f 1
wait_ring f
grep -q 'node 1: no volume.*saved volume unusable: slab file corrupt' "$d/status" &&
	ok "corrupt slab: $(grep '^node 1' "$d/status" | sed 's/, sent.*unusable/: .../')" ||
	fail "corrupt slab, status: $(cat "$d/status")"
render_again f corrupt && fail "rendered from a corrupt slab"
grep -q 'node 1' "$d/corrupt.err" && ! ls "$d/corrupt"/*.exr > /dev/null 2>&1 &&
	ok "render refused: $(cut -c1-140 "$d/corrupt.err")" || fail "corrupt: $(cat "$d/corrupt.err")"
render_again f resubmitted --volume "$T/ml.nrrd" && same f resubmitted &&
	ok "resubmitted: frames bit-identical again" || fail "resubmit: $(cat "$d/resubmitted.err")"

# --- the slab of another volume (the same geometry) put back: refused
ctl submit --ring "$d/ring.conf" --phantom sphere --size 18 --pad 2 > /dev/null 2>&1 || fail "sphere submit"
kill -9 "$(pid_of f 1)"
cp "$T/old.slab" "$d/n1/alignd.slab"
sleep 0.2
restart_node f 1
wait_ring f
grep -q 'node 1: no volume.*saved volume unusable: slab file of another volume' "$d/status" &&
	! render_again f other && grep -q 'node 1' "$d/other.err" &&
	ok "another volume's slab: named in status, render refused" ||
	fail "another volume's slab: $(cat "$d/status" "$d/other.err")"

# --- node 0's saved files copied to node 1: named as another node's
kill -9 "$(pid_of f 1)"
cp "$d/n0/alignd.volume" "$d/n1/alignd.volume"
cp "$d/n0/alignd.slab" "$d/n1/alignd.slab"
sleep 0.2
restart_node f 1
wait_ring f
grep -q 'alignd.volume: saved by node 0 of this ring of 3 nodes' "$d/n1.log" &&
	ok "node 0's files on node 1: named as node 0's of this ring" ||
	fail "node 0's files on node 1: $(grep -i saved "$d/n1.log" | tail -2)"
stop_ring f

# --- a keyed ring
RING_EXTRA="peer-timeout 2
client-timeout 2"
head -c 32 /dev/urandom > "$T/key" && chmod 600 "$T/key"
head -c 32 /dev/urandom > "$T/wrong" && chmod 600 "$T/wrong"
RING_KEY=$T/key
start_ring k 3 || exit 1
RING_KEY=
d=$T/k
mkdir -p "$d/frames"
ctl render --ring "$d/ring.conf" --volume "$T/ml.nrrd" $OPTS --angles "$T/angles" \
	--out "$d/frames/%02d.exr" 2> "$d/frames.err" && same k frames &&
	ok "keyed ring of 3: submit and render, frames as render --local" ||
	fail "keyed render: $(cat "$d/frames.err")"
t0=$(date +%s)
ctl status --ring "$d/ring.conf" --key "$T/wrong" --timeout 5 > /dev/null 2> "$d/wrong.err"
rc=$?
t=$(( $(date +%s) - t0 ))
[ $rc -ne 0 ] && [ $t -le 3 ] && grep -q 'authentication failed' "$d/wrong.err" &&
	ok "wrong key refused in $t s: $(cat "$d/wrong.err")" || fail "wrong key: rc $rc: $(cat "$d/wrong.err")"
grep -v '^key' "$d/ring.conf" > "$d/nokey.conf"
t0=$(date +%s)
ctl status --ring "$d/nokey.conf" --timeout 5 > /dev/null 2> "$d/nokey.err"
rc=$?
t=$(( $(date +%s) - t0 ))
[ $rc -ne 0 ] && [ $t -le 3 ] && grep -q 'authentication failed' "$d/nokey.err" &&
	ok "no key refused in $t s: $(cat "$d/nokey.err")" || fail "no key: rc $rc: $(cat "$d/nokey.err")"
out=$(probe --to "$(sed -n 2p "$d/ring.conf")" --case garbage)
case "$out" in "refused ALIGN_EPROTO"*) ok "keyed: garbage before AUTH refused" ;;
*) fail "keyed garbage: $out" ;; esac

# --- strangers without the key: 100 idle and 100 slow-handshake sockets on
# each port of node 1, from another address and dialled again whenever
# dropped, while a status, renders and node 1's restart all succeed
cport1=$(sed -n 3p "$d/ring.conf")
rport1=127.0.0.1:$(awk '/^ring/ {print $2}' "$d/n1/alignd.ports")
apids=""
for c in idle slow; do
	for to in "$cport1" "$rport1"; do
		"$PROBE" --to "$to" --case $c --count 100 --wait 12 --from 127.0.0.2 \
			> "$d/$c.${to##*:}.out" 2>&1 &
		apids="$apids $!"
	done
done
sleep 1.5
t0=$(date +%s)
ctl status --ring "$d/ring.conf" --node 1 --timeout 5 > /dev/null 2> "$d/locked.err" &&
	render_again k locked --node 1 && same k locked &&
	ok "under 400 strangers' sockets: status and render through node 1 as ever" ||
	fail "locked out: $(cat "$d/locked.err" "$d/locked.err" 2> /dev/null)"
kill -9 "$(pid_of k 1)"
sleep 0.2
restart_node k 1
wait_ring k && render_again k relocked --node 1 && same k relocked &&
	ok "node 1 restarted under the same attack rejoins; frames bit-identical, in $(( $(date +%s) - t0 )) s" ||
	fail "restart under attack: $(cat "$d/status" "$d/relocked.err")"
for p in $apids; do wait "$p"; done
grep -q 'dropped [0-9]* connections still in their handshake' "$d/n1.log" &&
	ok "strangers dropped: $(cat "$d"/idle.*.out "$d"/slow.*.out | cut -c1-70 | tr '\n' ';')" ||
	fail "no handshake was dropped: $(cat "$d"/*.out)"

# --- a client's key opens the client port only; a node's cannot replace
# a live link
ctl client-key --key "$T/key" --out "$T/client.key" &&
	! ctl client-key --key "$T/key" --out "$T/client.key" 2> /dev/null ||
	fail "client-key: made no new key, or wrote over one"
sed "s|^key .*|key $T/client.key|" "$d/ring.conf" > "$d/client.conf"
ctl status --ring "$d/client.conf" > /dev/null 2> "$d/client.err" &&
	ok "the client key (alignctl client-key) works on the client port" ||
	fail "client key: $(cat "$d/client.err")"
out=$(probe --case ringhello --ring "$d/client.conf" --node 1 --to "$rport1")
case "$out" in "refused: "*"authentication failed: wrong key (the ring port takes the nodes' key"*)
	ok "a client's key on the ring port: $out" ;;
*) fail "ringhello with the client key: $out" ;; esac
out=$(probe --case ringhello --ring "$d/ring.conf" --node 1 --to "$rport1")
case "$out" in "refused ALIGN_ESTATE: node 1 already has a live link from node 0"*)
	ok "a node's HELLO does not replace a live link: $out" ;;
*) fail "ringhello with the cluster key: $out" ;; esac
render_again k kept && same k kept && ! grep -q 'replaced' "$d/n1.log" &&
	ok "the ring kept its links and volume: frames bit-identical" ||
	fail "after the HELLOs: $(cat "$d/kept.err")"
sed "s|^key .*|key $T/client.key|" "$d/n0.conf" > "$d/clientkey.conf"
"$ALIGND" -n -f "$d/clientkey.conf" -i 0 2> "$d/clientkey.err" && fail "a node took a client key" ||
	{ grep -q 'is a client key' "$d/clientkey.err" &&
		ok "a node refuses a client key: $(cat "$d/clientkey.err")" ||
		fail "client key as a node's: $(cat "$d/clientkey.err")"; }
kill "$(pid_of k 0)"
i=0
while kill -0 "$(pid_of k 0)" 2>/dev/null && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
sed "s|^key .*|key $T/wrong|" "$d/n0.conf" > "$d/wrong.conf"
"$ALIGND" -d -f "$d/wrong.conf" -i 0 2> "$d/wrongnode.log" &
wpid=$!
PIDS="$PIDS $wpid"
sleep 2.5
kill "$wpid" 2>/dev/null
grep -q 'authentication failed: wrong key' "$d/n1.log" &&
	grep -q 'refused us: authentication failed' "$d/n2.log" &&
	ok "a node with another key is refused by both neighbours" ||
	fail "a node with the wrong key was not refused"
stop_ring k

# --- refused at start-up: a readable key, an unkeyed public address
cp "$T/key" "$T/open.key" && chmod 644 "$T/open.key"
printf 'node 127.0.0.1:1\nindex 0\nlisten 127.0.0.1:0\ndata-dir none\nkey %s\n' "$T/open.key" > "$T/open.conf"
"$ALIGND" -n -f "$T/open.conf" 2> "$T/open.err" && fail "a readable key file was accepted" ||
	{ grep -q 'accessible by group or others' "$T/open.err" &&
		ok "readable key file refused: $(cat "$T/open.err")" || fail "open key: $(cat "$T/open.err")"; }
printf 'node 127.0.0.1:1\nindex 0\nlisten 0.0.0.0:0\ndata-dir none\n' > "$T/public.conf"
"$ALIGND" -n -f "$T/public.conf" 2> "$T/public.err" && fail "unkeyed 0.0.0.0 accepted" ||
	{ grep -q 'not a loopback address' "$T/public.err" &&
		ok "unkeyed public address refused: $(cat "$T/public.err")" || fail "public: $(cat "$T/public.err")"; }

echo "it_faults: $FAILS failures in $(( $(date +%s) - START )) s"
[ "$FAILS" -eq 0 ]
