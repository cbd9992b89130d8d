#!/bin/sh
# Submit at line rate? (issue 12): a client and 4 alignd, each in a network
# namespace of its own on a bridge, every link capped at 1 Gbit/s both
# ways (tc tbf, as tests/it_hosts.sh); raw TCP from the client's namespace
# to node 0's against `alignctl submit` of a 512^3 u8 NRRD of noise (128
# MiB that does not deflate: the link is measured, not zlib), in the same
# run, and the client's maximum resident set (/usr/bin/time).  Prints one
# row like bench speed's and, with CSV=FILE, appends it there as CSV.
# Needs root (namespaces), ip and tc, python3 (the raw TCP pair); skips,
# saying why, without them.  Every namespace is removed on exit.
# Environment: ALIGNCTL, ALIGND (default: this tree's), CSV, RUNS (3),
# SUBMIT_DATA_DIR (every node's data-dir; "none" leaves the disk out).
set -u
root=$(cd "$(dirname "$0")/../../.." && pwd)
ALIGNCTL=${ALIGNCTL:-$root/client/alignctl}
ALIGND=${ALIGND:-$root/daemon/alignd}
RUNS=${RUNS:-3}
skip() { echo "submit.sh: SKIP: $*"; exit 0; }
[ "$(id -u)" -eq 0 ] || skip "not root: network namespaces need root"
command -v ip > /dev/null 2>&1 && command -v tc > /dev/null 2>&1 || skip "no ip or tc (iproute2)"
command -v python3 > /dev/null 2>&1 || skip "no python3 for the raw TCP reference"
[ -x /usr/bin/time ] || skip "no /usr/bin/time (package time)"
NS=als$$
T=$(mktemp -d "${TMPDIR:-/tmp}/submit-bench.XXXXXX")
HOSTS=""
cleanup() {
	for p in $(cat "$T"/n*.pid 2> /dev/null); do kill "$p" 2> /dev/null; done
	sleep 0.3
	for h in $HOSTS; do ip netns del "$NS$h" 2> /dev/null; done
	rm -rf "$T"
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP
. "$root/tests/netnslib.sh"
netns_hosts n0 n1 n2 n3 c

# The ring, keyed (off loopback the key is required).
head -c 32 /dev/urandom > "$T/key" && chmod 600 "$T/key"
"$ALIGNCTL" client-key --key "$T/key" --out "$T/client.key" || exit 1
echo "key $T/client.key" > "$T/ring.conf"
for i in 0 1 2 3; do
	mkdir -p "$T/n$i"
	{
		echo "listen $(addr_of n$i):7070"
		echo "data-dir ${SUBMIT_DATA_DIR-$T/n$i}"
		echo "key $T/key"
		echo "timeout 30"
		echo "max-volume 1G"
		echo "log-level warn"
		for j in 0 1 2 3; do echo "node $(addr_of n$j):7170"; done
	} > "$T/n$i.conf"
	echo "$(addr_of n$i):7070" >> "$T/ring.conf"
	ip netns exec "${NS}n$i" "$ALIGND" -d -f "$T/n$i.conf" -i $i 2> "$T/n$i.log" &
	echo $! > "$T/n$i.pid"
done
k=0
until ip netns exec "${NS}c" "$ALIGNCTL" status --ring "$T/ring.conf" --timeout 2 > /dev/null 2>&1; do
	k=$((k + 1))
	[ $k -lt 50 ] || { echo "submit.sh: the ring did not come up" >&2; cat "$T"/n*.log >&2; exit 1; }
	sleep 0.2
done

# 512^3 u8 of noise: a NRRD header and 128 MiB from /dev/urandom.
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 512 512 512\nencoding: raw\n\n' > "$T/v.nrrd"
head -c 134217728 /dev/urandom >> "$T/v.nrrd"
BYTES=134217728
cat > "$T/tcp.py" << 'EOF'
import socket, sys, time
if sys.argv[1] == "recv":
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind((sys.argv[2], int(sys.argv[3])))
    s.listen(1)
    s.settimeout(20)
    c, _ = s.accept()
    t, n = time.monotonic(), 0
    while True:
        b = c.recv(1 << 20)
        if not b:
            break
        n += len(b)
    print("%.6f %d" % (time.monotonic() - t, n))
else:
    s = socket.create_connection((sys.argv[2], int(sys.argv[3])), timeout=20)
    b = b"\x5a" * (1 << 20)
    for i in range(int(sys.argv[4])):
        s.sendall(b)
    s.close()
EOF
# Best of RUNS each, alternating, so both see the same machine.
best_tcp=0 best_sub=0 rss=0
r=0
while [ $r -lt "$RUNS" ]; do
	r=$((r + 1))
	ip netns exec "${NS}n0" timeout 30 python3 "$T/tcp.py" recv "$(addr_of n0)" 9000 > "$T/tcp.out" &
	rp=$!
	sleep 0.5
	ip netns exec "${NS}c" timeout 30 python3 "$T/tcp.py" send "$(addr_of n0)" 9000 128
	wait $rp
	tcp=$(awk -v b=$BYTES '$2 == b {printf "%.1f", b / $1 / 1e6}' "$T/tcp.out")
	t0=$(date +%s.%N)
	ip netns exec "${NS}c" /usr/bin/time -f '%M' -o "$T/rss" timeout 120 "$ALIGNCTL" submit \
		--ring "$T/ring.conf" --volume "$T/v.nrrd" > /dev/null 2> "$T/submit.err" ||
		{ echo "submit.sh: submit failed: $(cat "$T/submit.err")" >&2; exit 1; }
	t1=$(date +%s.%N)
	sub=$(echo "$t0 $t1" | awk -v b=$BYTES '{printf "%.1f", b / ($2 - $1) / 1e6}')
	kb=$(tail -n 1 "$T/rss")
	echo "  run $r: raw TCP $tcp MB/s, submit $sub MB/s, client max RSS $((kb / 1024)) MB"
	best_tcp=$(echo "$best_tcp $tcp" | awk '{print ($2 > $1) ? $2 : $1}')
	best_sub=$(echo "$best_sub $sub" | awk '{print ($2 > $1) ? $2 : $1}')
	[ "$kb" -gt "$rss" ] && rss=$kb
done
ratio=$(echo "$best_sub $best_tcp" | awk '{printf "%.3g", $1 / $2}')
met=$(echo "$ratio" | awk '{print ($1 >= 0.8) ? "yes" : "NO"}')
rmet=$([ $((rss / 1024)) -le 64 ] && echo yes || echo NO)
load=$(cut -d' ' -f1 /proc/loadavg)
metric="submit 512^3 u8 NRRD, 4 netns nodes, 1 Gbit/s"
printf '%-46s %10s %-6s %10s %7s %6s %-4s\n' "$metric" "$best_sub" "MB/s" "$best_tcp" "$ratio" ">=0.8" "$met"
printf '%-46s %10s %-6s %10s %7s %6s %-4s\n' "submit client max RSS, 128 MiB volume" "$((rss / 1024))" "MB" "" "" "<=64" "$rmet"
echo "  (best of $RUNS; raw TCP: python3 sender and receiver on the same path; load $load at the end)"
if [ -n "${CSV:-}" ]; then
	echo "\"$metric\",MB/s,$best_sub,$best_tcp,$ratio,>=0.8,$met,\"best of $RUNS, raw TCP client->node 0 on the same links; load $load\"" >> "$CSV"
	echo "\"submit client max RSS, 128 MiB volume\",MB,$((rss / 1024)),,,<=64,$rmet,\"/usr/bin/time %M\"" >> "$CSV"
fi
