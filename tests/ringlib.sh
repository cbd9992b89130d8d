# Rings of alignd processes on 127.0.0.1 for the integration drivers
# (sourced).  The caller defines ALIGND and ALIGNCTL, and either calls
# ring_harness or defines T (a scratch directory), PIDS (every daemon
# started, for its exit trap) and fail itself.  Optional:
# RING_KEY (a key file: the ring is keyed, and so is its ring file),
# RING_EXTRA (more alignd.conf lines for every node) and RING_TMPFS (a size:
# each node's data-dir is a tmpfs of that size, unmounted on exit; root only).

# ring_harness NAME [SECONDS]: the scratch directory $T, PIDS and FAILS; an
# exit trap that stops every daemon (SIGCONT first, in case one is stopped)
# and keeps the logs only if something failed; fail, ok, and ctl (alignctl
# bounded to SECONDS, default 20).
ring_harness() {
	T=$(mktemp -d "${TMPDIR:-/tmp}/$1.XXXXXX")
	PIDS=""
	FAILS=0
	CTL_SECONDS=${2:-20}
	trap ring_cleanup EXIT
	trap 'exit 1' INT TERM HUP
	fail() { echo "FAIL: $*"; FAILS=$((FAILS + 1)); }
	ok() { echo "ok: $*"; }
	ctl() { timeout "$CTL_SECONDS" "$ALIGNCTL" "$@"; }
	# The fault injector (tests/probe.c, built by make test).
	probe() { timeout "$CTL_SECONDS" "${PROBE:?set PROBE (make test builds it)}" "$@"; }
}

# Under AddressSanitizer (make check) freed memory is held in quarantine;
# keep it small so that VmRSS shows what a daemon really holds.
ASAN_OPTIONS=quarantine_size_mb=4${ASAN_OPTIONS:+:$ASAN_OPTIONS}
export ASAN_OPTIONS
# rss PID: its VmRSS in kB; pid_of NAME I: node I of ring NAME.
rss() { awk '/^VmRSS/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }
pid_of() { cat "$T/$1/n$2.pid"; }

# wait_ring NAME [TRIES]: until status answers, into $T/NAME/status (TRIES
# times 0.2 s, default 50: 10 s), through $RING_CTL (default ctl).
wait_ring() {
	i=0
	until ${RING_CTL:-ctl} status --ring "$T/$1/ring.conf" --timeout 2 > "$T/$1/status" 2>&1 ||
		[ $i -ge "${2:-50}" ]; do
		sleep 0.2; i=$((i + 1))
	done
	[ $i -lt "${2:-50}" ]
}

ring_cleanup() {
	for p in $PIDS; do kill "$p" 2>/dev/null; kill -CONT "$p" 2>/dev/null; done
	sleep 0.2
	for p in $PIDS; do kill -9 "$p" 2>/dev/null; done
	for m in ${MOUNTS:-}; do umount "$m" 2>/dev/null; done
	if [ "$FAILS" -eq 0 ]; then rm -rf "$T"; else echo "logs kept in $T"; fi
}

# start_ring NAME P: daemons for nodes 0..P-1 of ring NAME, ring file
# $T/NAME/ring.conf.  Client ports come from the kernel (port 0, read back
# from alignd.ports); ring ports are probed: a base is drawn, and if any
# node cannot bind, the whole ring is stopped and another base is drawn.
start_ring() {
	name=$1 p=$2 attempt=0
	while [ $attempt -lt 6 ]; do
		attempt=$((attempt + 1))
		d=$T/$name
		[ -n "${RING_TMPFS:-}" ] && for m in "$d"/n*/; do umount "$m" 2>/dev/null; done
		rm -rf "$d"
		mkdir -p "$d"
		base=$(( ( $(od -An -N2 -tu2 /dev/urandom) % 30000 ) + 20000 ))
		i=0
		while [ $i -lt "$p" ]; do
			mkdir -p "$d/n$i"
			if [ -n "${RING_TMPFS:-}" ]; then
				mount -t tmpfs -o size="$RING_TMPFS",mode=700 tmpfs "$d/n$i" || return 1
				MOUNTS="${MOUNTS:-} $d/n$i"
			fi
			{
				echo "listen 127.0.0.1:0"
				echo "data-dir $d/n$i"
				echo "timeout 5"
				echo "log-level debug"
				[ -n "${RING_KEY:-}" ] && echo "key $RING_KEY"
				[ -n "${RING_EXTRA:-}" ] && printf '%s\n' "$RING_EXTRA"
				j=0
				while [ $j -lt "$p" ]; do echo "node 127.0.0.1:$((base + j))"; j=$((j + 1)); done
			} > "$d/n$i.conf"
			i=$((i + 1))
		done
		ring_pids=""
		i=0
		while [ $i -lt "$p" ]; do
			"$ALIGND" -d -f "$d/n$i.conf" -i $i 2> "$d/n$i.log" &
			ring_pids="$ring_pids $!"
			PIDS="$PIDS $!"
			echo $! > "$d/n$i.pid"
			i=$((i + 1))
		done
		# Up to 5 s for every node to bind and write its ports.
		tries=0 up=0
		while [ $tries -lt 50 ]; do
			up=0
			for i in $(seq 0 $((p - 1))); do [ -s "$d/n$i/alignd.ports" ] && up=$((up + 1)); done
			[ $up -eq "$p" ] && break
			dead=0
			for pid in $ring_pids; do kill -0 "$pid" 2>/dev/null || dead=1; done
			[ $dead -eq 1 ] && break
			sleep 0.1
			tries=$((tries + 1))
		done
		if [ $up -eq "$p" ]; then
			: > "$d/ring.conf"
			[ -n "${RING_KEY:-}" ] && echo "key $RING_KEY" >> "$d/ring.conf"
			for i in $(seq 0 $((p - 1))); do
				echo "127.0.0.1:$(awk '/^client/ {print $2}' "$d/n$i/alignd.ports")" >> "$d/ring.conf"
			done
			# Up to 5 s for the ring to close: status answers once it has.
			tries=0
			while [ $tries -lt 50 ]; do
				"$ALIGNCTL" status --ring "$d/ring.conf" --timeout 2 > /dev/null 2>&1 && return 0
				sleep 0.1
				tries=$((tries + 1))
			done
		fi
		for pid in $ring_pids; do kill "$pid" 2>/dev/null; done
		sleep 0.2
	done
	fail "ring $name of $p did not come up"
	return 1
}

# unmount_ring NAME: its tmpfs data-dirs (after stop_ring).
unmount_ring() {
	for f in "$T/$1"/n*.pid; do
		k=0
		while kill -0 "$(cat "$f")" 2>/dev/null && [ $k -lt 50 ]; do sleep 0.1; k=$((k + 1)); done
	done
	for m in "$T/$1"/n*/; do umount "$m" 2>/dev/null; done
}

stop_ring() {
	for f in "$T/$1"/n*.pid; do kill "$(cat "$f")" 2>/dev/null; done
}

# restart_node NAME I: start node I of ring NAME again from its config and
# put its new client port into the ring file.
restart_node() {
	d=$T/$1 i=$2
	rm -f "$d/n$i/alignd.ports"
	"$ALIGND" -d -f "$d/n$i.conf" -i "$i" 2>> "$d/n$i.log" &
	PIDS="$PIDS $!"
	echo $! > "$d/n$i.pid"
	tries=0
	while [ ! -s "$d/n$i/alignd.ports" ] && [ $tries -lt 50 ]; do sleep 0.1; tries=$((tries + 1)); done
	port=$(awk '/^client/ {print $2}' "$d/n$i/alignd.ports")
	awk -v n=$((i + 1)) -v a="127.0.0.1:$port" '/^key / {print; next} {k++} k == n {print a; next} {print}' \
		"$d/ring.conf" > "$d/ring.new" && mv "$d/ring.new" "$d/ring.conf"
}
