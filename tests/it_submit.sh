#!/bin/sh
# Submits are atomic and streams keep their volume, on a ring of 3 alignd
# on 127.0.0.1 (each data-dir a 1 MB tmpfs when root): the volume held stays
# served and saved, bit for bit, through a SUBMIT_BEGIN for a gigabyte and
# a hang-up, a client gone mid-upload, a node killed mid-upload and a
# data-dir too full for the new volume -- each named, and the ring renders
# the old volume, after a restart too; a complete submit then switches
# every node.  A stream is bound to the volume it began on: another
# client's submit ends it with an error.  Frames past max-frame-pixels are
# refused, and a big frame's memory goes with it.  A node whose state file
# was deleted is named, with what to do.  Every wait
# is bounded and every daemon is killed (and tmpfs unmounted) on exit.
#
# env: ALIGNCTL, ALIGND (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}" "${PROBE:?set PROBE}"

. "$(dirname "$0")/ringlib.sh"
ring_harness it_submit 30
START=$(date +%s)

ctl phantom --kind marschner-lobb --size 32 --out "$T/a.nrrd" > /dev/null &&
	ctl phantom --kind marschner-lobb --size 96 --out "$T/b.nrrd" > /dev/null &&
	ctl phantom --kind sphere --size 48 --out "$T/c.nrrd" > /dev/null || fail "phantoms"
printf '0 0 0 0 0\n0.3 0.2 0.4 0.9 0\n0.6 1 0.8 0.3 0.8\n255 1 1 1 1\n' > "$T/tf"
printf '0 10\n70 -20\n200 30\n' > "$T/angles"
OPTS="--tf $T/tf --sampling trilinear"
SOPTS="--sampling trilinear"
for v in a c; do
	mkdir -p "$T/local_$v"
	ctl render --local --nodes 3 --volume "$T/$v.nrrd" $OPTS --angles "$T/angles" \
		--out "$T/local_$v/%d.exr" 2> /dev/null || fail "render --local $v"
done

# A tmpfs per data-dir, when this may mount one.
mkdir -p "$T/probe"
if [ "$(id -u)" -eq 0 ] && mount -t tmpfs -o size=1m tmpfs "$T/probe" 2> /dev/null; then
	umount "$T/probe"
	RING_TMPFS=1m
else
	RING_TMPFS=
	echo "it_submit: not root or no tmpfs: the full data-dir case is skipped"
fi
RING_EXTRA="peer-timeout 2
client-timeout 4
max-frame-pixels 1M"
start_ring s 3 || exit 1
d=$T/s

# holds V LABEL: every node holds the volume of id $V and the ring renders
# the frames of local_$V's volume, without an upload.
# holds WANT VOL LABEL: every node serves volume WANT, renders as VOL does
# locally, and no prepared or temporary files are left: a submit that
# failed before its commit is aborted round the ring (alignd(8)).
holds() {
	want=$1 vol=$2 label=$3
	ctl status --ring "$d/ring.conf" > "$d/status" 2>&1
	ids=$(sed -n 's/.*, id \([0-9a-f]*\).*/\1/p' "$d/status" | sort -u)
	mkdir -p "$d/h_$label"
	ctl render --ring "$d/ring.conf" $OPTS --angles "$T/angles" --out "$d/h_$label/%d.exr" \
		2> "$d/h_$label.err"
	n=0
	for f in "$T/local_$vol"/*.exr; do cmp -s "$f" "$d/h_$label/$(basename "$f")" && n=$((n + 1)); done
	[ "$ids" = "$want" ] && [ "$(grep -c 'volume' "$d/status")" -eq 3 ] && [ $n -eq 3 ] &&
		! ls "$d"/n*/alignd.*.tmp > /dev/null 2>&1 &&
		! ls "$d"/n*/alignd.*.new > /dev/null 2>&1
}


mkdir -p "$d/first"
ctl render --ring "$d/ring.conf" --volume "$T/a.nrrd" $OPTS --angles "$T/angles" \
	--out "$d/first/%d.exr" 2> "$d/first.err" || fail "first render: $(cat "$d/first.err")"
A=$(ctl status --ring "$d/ring.conf" | sed -n 's/^node 0:.*, id \([0-9a-f]*\).*/\1/p')
holds "$A" a first0 && ok "volume A ($A) submitted and rendered as render --local" ||
	fail "volume A: $(cat "$d/status" "$d/h_first0.err")"

# --- a SUBMIT_BEGIN for a gigabyte, then a hang-up: no memory taken, A kept
before=$(( $(rss "$(pid_of s 0)") + $(rss "$(pid_of s 1)") + $(rss "$(pid_of s 2)") ))
out=$(probe --case bigsubmit --ring "$d/ring.conf")
sleep 0.5
after=$(( $(rss "$(pid_of s 0)") + $(rss "$(pid_of s 1)") + $(rss "$(pid_of s 2)") ))
case "$out" in "hung up after a SUBMIT_BEGIN for 1024x1024x1024 was accepted") ;;
*) fail "bigsubmit: $out" ;; esac
[ $((after - before)) -lt 16384 ] && holds "$A" a big &&
	ok "1024^3 announced, then a hang-up: VmRSS of the nodes $before -> $after kB, A still served" ||
	fail "after bigsubmit: VmRSS $before -> $after kB; $(cat "$d/status" "$d/h_big.err")"

# --- a client gone mid-upload
probe --to "$(sed -n 1p "$d/ring.conf")" --case midstream > /dev/null
sleep 0.3
holds "$A" a gone && ok "a client gone mid-upload: A still served and saved" ||
	fail "after a client left mid-upload: $(cat "$d/status" "$d/h_gone.err")"

# --- a node killed mid-upload: the client told, naming it; A everywhere,
# after the node's restart too
probe --case slowsubmit --count 40 --wait 4 --ring "$d/ring.conf" > "$d/slow.out" 2>&1 &
spid=$!
sleep 1.2
kill -9 "$(pid_of s 2)"
t0=$(date +%s)
wait $spid
rc=$? t=$(( $(date +%s) - t0 ))
restart_node s 2
wait_ring s
[ $rc -ne 0 ] && [ $t -le 4 ] && grep -q 'node 2' "$d/slow.out" && holds "$A" a killed &&
	ok "node 2 killed mid-upload: failed in $t s ($(cut -c1-90 "$d/slow.out")); A everywhere after its restart" ||
	fail "killed mid-upload: rc $rc in $t s: $(cat "$d/slow.out" "$d/status" "$d/h_killed.err")"

# --- a data-dir too small for the new volume beside the old
if [ -n "$RING_TMPFS" ]; then
	ctl submit --ring "$d/ring.conf" --volume "$T/b.nrrd" $SOPTS > /dev/null 2> "$d/full.err"
	rc=$?
	# Every node saves at once: the client hears of whichever failed first.
	[ $rc -ne 0 ] && grep -q 'node [0-9]: cannot save the new volume.*No space left on device' "$d/full.err" &&
		holds "$A" a full && ok "data-dir full: refused ($(cut -c1-120 "$d/full.err")); A served" ||
		fail "full data-dir: rc $rc: $(cat "$d/full.err" "$d/status")"
	# Room on every node but node 2: it fails as the ring prepares, and
	# every node keeps A.
	ctl phantom --kind sphere --size 96 --out "$T/d.nrrd" > /dev/null || fail "phantom d"
	head -c 700000 /dev/zero > "$d/n2/junk"
	ctl submit --ring "$d/ring.conf" --volume "$T/d.nrrd" $SOPTS > /dev/null 2> "$d/full2.err"
	rc=$?
	rm -f "$d/n2/junk"
	[ $rc -ne 0 ] && grep -q 'node 2: cannot save the new volume.*No space left on device' "$d/full2.err" &&
		holds "$A" a full2 && ok "node 2's data-dir full: refused ($(cut -c1-110 "$d/full2.err")); A served" ||
		fail "node 2 full: rc $rc: $(cat "$d/full2.err" "$d/status")"
	kill -TERM "$(pid_of s 1)"
	i=0
	while kill -0 "$(pid_of s 1)" 2> /dev/null && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
	restart_node s 1
	wait_ring s
	holds "$A" a fullrestart && ok "and after node 1's restart: A, bit for bit" ||
		fail "after the restart: $(cat "$d/status" "$d/h_fullrestart.err")"
fi

# --- a complete submit switches every node
ctl submit --ring "$d/ring.conf" --node 1 --volume "$T/c.nrrd" $SOPTS > /dev/null 2> "$d/c.err" ||
	fail "submit C: $(cat "$d/c.err")"
C=$(ctl status --ring "$d/ring.conf" | sed -n 's/^node 0:.*, id \([0-9a-f]*\).*/\1/p')
[ "$C" != "$A" ] && holds "$C" c switched && ok "volume C ($C) submitted: every node switched to it" ||
	fail "after submitting C: $(cat "$d/c.err" "$d/status" "$d/h_switched.err")"

# --- a stream is bound to its volume: another client's submit ends it
mkdir -p "$d/bound"
( echo "0 10"; sleep 1.5; echo "70 -20"; sleep 1.5; echo "200 30"; sleep 0.5 ) |
	"$ALIGNCTL" render --ring "$d/ring.conf" $OPTS --angles - --out "$d/bound/%d.exr" \
	2> "$d/bound.err" &
bpid=$!
sleep 0.6
ctl submit --ring "$d/ring.conf" --node 2 --volume "$T/a.nrrd" $SOPTS > /dev/null 2>&1 ||
	fail "the submit amid a stream"
wait $bpid
rc=$?
[ $rc -ne 0 ] && grep -q "volume changed during this stream" "$d/bound.err" &&
	cmp -s "$d/bound/0.exr" "$T/local_c/0.exr" && [ ! -f "$d/bound/1.exr" ] &&
	ok "a submit amid a stream ends it: $(cut -c1-150 "$d/bound.err")" ||
	fail "stream across a submit: rc $rc, $(ls "$d/bound"): $(cat "$d/bound.err")"
A=$(ctl status --ring "$d/ring.conf" | sed -n 's/^node 0:.*, id \([0-9a-f]*\).*/\1/p')

# --- frames past max-frame-pixels refused; a big frame's memory goes with
# its client
p0=$(pid_of s 0)
before=$(rss "$p0")
for size in 6000x6000 1100x1000; do
	echo 10 | ctl render --ring "$d/ring.conf" --node 0 $OPTS --size $size --out "$d/x%d.exr" \
		2> "$d/size.err"
	[ $? -eq 1 ] && grep -q "more than max-frame-pixels (1048576)" "$d/size.err" && [ ! -f "$d/x0.exr" ] &&
		ok "a $size frame refused: $(cat "$d/size.err")" || fail "$size: $(cat "$d/size.err")"
done
( printf '10\n20 5\n'; sleep 3 ) | ctl render --ring "$d/ring.conf" --node 0 $OPTS \
	--size 1024x1024 --out "$d/x%d.exr" 2> "$d/frames.err" &
fpid=$!
i=0
while [ ! -s "$d/x1.exr" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
sleep 0.5
idle=$(rss "$p0")
wait $fpid || fail "1024x1024 frames: $(cat "$d/frames.err")"
sleep 0.3
after=$(rss "$p0")
[ -f "$d/x1.exr" ] && [ $((idle - before)) -lt 8192 ] && [ $((after - before)) -lt 8192 ] &&
	holds "$A" a afterbig &&
	ok "1024x1024 frames (16 MB each): the entry's VmRSS $before -> $idle kB with the client idle, $after kB once it left" ||
	fail "big frames: VmRSS $before -> $idle -> $after kB; $(cat "$d/frames.err" "$d/h_afterbig.err")"

# --- a node whose state file was deleted: named, with what to do
rm "$d/n1/alignd.volume"
kill -9 "$(pid_of s 1)"
sleep 0.2
restart_node s 1
wait_ring s
echo 10 | ctl render --ring "$d/ring.conf" $OPTS --out "$d/y%d.exr" 2> "$d/nostate.err"
printf '10\n' | ctl align --ring "$d/ring.conf" --angles - > /dev/null 2> "$d/nostate2.err"
grep -q '^node 1: no volume, none saved (submit one)' "$d/status" &&
	grep -q 'node 1 holds no volume and none is saved in .*n1 (no alignd.volume): submit one' "$d/nostate.err" &&
	grep -q 'node 1 holds no volume and none is saved' "$d/nostate2.err" &&
	ok "a deleted state file: $(cut -c1-160 "$d/nostate.err")" ||
	fail "deleted state file: $(cat "$d/status" "$d/nostate.err" "$d/nostate2.err")"

stop_ring s
[ -n "$RING_TMPFS" ] && unmount_ring s
echo "it_submit: $FAILS failures in $(( $(date +%s) - START )) s"
[ "$FAILS" -eq 0 ]
