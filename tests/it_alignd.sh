#!/bin/sh
# alignd's command line and start-up: --help and --version; what -n accepts
# is what starts, and every configuration the daemon would refuse or
# misbehave on is refused by both, naming file:line; the key as a systemd
# credential; the journal and sd_notify when systemd runs it.
# env: ALIGND, ALIGNCTL (absolute paths to the binaries)
set -u
: "${ALIGNCTL:?set ALIGNCTL}" "${ALIGND:?set ALIGND}"
. "$(dirname "$0")/ringlib.sh"
ring_harness it_alignd
cd "$T"

"$ALIGND" --help >out 2>err && grep -q '^usage: alignd' out && [ ! -s err ] &&
	ok "--help: usage on stdout, exit 0" || fail "--help"
"$ALIGND" --version >out 2>&1 && grep -q '^alignd [0-9]' out && ok "--version: $(cat out)" ||
	fail "--version: $(cat out)"
"$ALIGND" --frobnicate >/dev/null 2>&1
[ $? -eq 2 ] && ok "an unknown option is a usage error" || fail "--frobnicate did not exit 2"

port=$(( ( $(od -An -N2 -tu2 /dev/urandom) % 30000 ) + 20000 ))
mkdir d
# refuse NAME WANT LINES...: -n and start-up both fail, naming WANT.
refuse() {
	name=$1 want=$2
	shift 2
	printf '%s\n' "$@" >"$name.conf"
	"$ALIGND" -n -f "$name.conf" -i 0 >/dev/null 2>"$name.n"
	rn=$?
	timeout 10 "$ALIGND" -d -f "$name.conf" -i 0 >/dev/null 2>"$name.d"
	rd=$?
	if [ $rn -ne 0 ] && [ $rd -ne 0 ] && grep -q -- "$want" "$name.n" && grep -q -- "$want" "$name.d"; then
		ok "$name refused: $(cat "$name.n")"
	else
		fail "$name: -n rc $rn ($(cat "$name.n")), start rc $rd ($(cat "$name.d"))"
	fi
}
n0="node 127.0.0.1:$port"
refuse missing-data-dir "missing-data-dir.conf:3: data-dir $T/nowhere: No such file" \
	"$n0" "listen 127.0.0.1:0" "data-dir nowhere"
refuse default-data-dir "the default; .*'data-dir none'" "$n0" "listen 127.0.0.1:0"
: >afile
refuse file-data-dir "file-data-dir.conf:2: data-dir $T/afile is not a directory" \
	"$n0" "data-dir afile"
refuse duplicate-node "duplicate-node.conf:2: node 127.0.0.1:$port is node 0's endpoint" \
	"$n0" "$n0" "data-dir d"
refuse aliased-node "aliased-node.conf:2: node localhost:$port is node 0's" \
	"$n0" "node localhost:$port" "data-dir d"
refuse listen-ring "listen-ring.conf:3: listen 127.0.0.1:$((port + 1)) takes node 1's ring port" \
	"$n0" "node 127.0.0.1:$((port + 1))" "listen 127.0.0.1:$((port + 1))" "data-dir d"
refuse listen-wildcard "listen-wildcard.conf:2: listen 0.0.0.0:$port takes node 0's" \
	"$n0" "listen 0.0.0.0:$port" "data-dir d"
refuse log-file "log-file.conf:3: log-file's directory /nonexistent: No such file" \
	"$n0" "data-dir d" "log-file /nonexistent/alignd.log"
refuse credential "credential.conf:3: key credential:alignd.key, but no \$CREDENTIALS_DIRECTORY" \
	"$n0" "data-dir d" "key credential:alignd.key"
refuse credential-name "credential-name.conf:3: key credential:../k: not a credential name" \
	"$n0" "data-dir d" "key credential:../k"
# Permissions bind only other users than root: the unwritable cases as nobody.
if [ "$(id -u)" -eq 0 ] && command -v setpriv >/dev/null 2>&1; then
	mkdir ro && chmod 755 ro
	printf '%s\n' "$n0" "listen 127.0.0.1:0" "data-dir $T/ro" >ro.conf
	chmod 755 "$T"
	setpriv --reuid=nobody --regid=nogroup --clear-groups "$ALIGND" -n -f "$T/ro.conf" -i 0 2>ro.err &&
		fail "an unwritable data-dir was accepted" ||
		{ grep -q "ro.conf:3: data-dir $T/ro is not writable" ro.err &&
			ok "unwritable data-dir refused: $(cat ro.err)" || fail "unwritable: $(cat ro.err)"; }
	printf '%s\n' "$n0" "data-dir none" "log-file $T/ro/alignd.log" >rolog.conf
	setpriv --reuid=nobody --regid=nogroup --clear-groups "$ALIGND" -n -f "$T/rolog.conf" -i 0 2>rolog.err &&
		fail "an unwritable log-file was accepted" ||
		{ grep -q "rolog.conf:3: log-file's directory $T/ro is not writable" rolog.err &&
			ok "unwritable log-file refused" || fail "unwritable log: $(cat rolog.err)"; }
else
	echo "skipped: unwritable data-dir and log-file (needs root and setpriv)"
fi

# Accepted: data-dir none; the default data-dir from systemd's StateDirectory=.
printf '%s\n' "$n0" "listen 127.0.0.1:0" "data-dir none" >none.conf
"$ALIGND" -n -f none.conf -i 0 2>none.err && grep -q 'data-dir none: nothing saved' none.err &&
	ok "data-dir none: $(cat none.err)" || fail "data-dir none: $(cat none.err)"
printf '%s\n' "$n0" "listen 127.0.0.1:0" >state.conf
STATE_DIRECTORY=$T/d "$ALIGND" -n -f state.conf -i 0 2>state.err &&
	grep -q "slabs saved in $T/d\$" state.err && ok "data-dir from \$STATE_DIRECTORY" ||
	fail "STATE_DIRECTORY: $(cat state.err)"

# serve_once NAME: run node 0 with data-dir $T/NAME (NAME.conf, NAME.err)
# until it serves (at most 10 s), then stop it; NAME.err holds its log.
serve_once() {
	printf '%s\n' "$n0" "listen 127.0.0.1:0" "data-dir $T/$1" >"$1.conf"
	"$ALIGND" -d -f "$1.conf" -i 0 2>"$1.err" &
	spid=$!
	PIDS="$PIDS $spid"
	i=0
	while ! grep -q 'clients on port' "$1.err" && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
	kill "$spid" 2>/dev/null
	wait "$spid" 2>/dev/null
}

# A FIFO where the saved state belongs: named, never waited on; the node
# starts and serves with nothing saved.
mkdir fifo
mkfifo fifo/alignd.volume
serve_once fifo
grep -q "state file '$T/fifo/alignd.volume' is a FIFO, not a regular file" fifo.err &&
	grep -q 'clients on port' fifo.err && ok "a FIFO for the saved state: named, the node serves" ||
	fail "a FIFO for the saved state: $(cat fifo.err)"
# Ports it cannot write (here a directory where their temporary file goes;
# a full disk alike): no alignd.ports of a process that is gone is left.
mkdir stale stale/alignd.ports.tmp
printf 'client 1\nring 2\npid 1\n' >stale/alignd.ports
serve_once stale
[ ! -e stale/alignd.ports ] && grep -q 'clients on port' stale.err &&
	grep -q "cannot write $T/stale/alignd.ports (any earlier one removed)" stale.err &&
	ok "ports it cannot write: the stale alignd.ports removed" ||
	fail "stale alignd.ports: $(cat stale.err; cat stale/alignd.ports 2>&1)"

# The key as systemd passes it: credential:NAME in $CREDENTIALS_DIRECTORY, a
# 0400 file of the service's user (or root's, with an ACL entry for it).
mkdir creds
head -c 32 /dev/urandom >creds/alignd.key
chmod 400 creds/alignd.key
printf '%s\n' "node 127.0.0.1:$port" "listen 127.0.0.1:0" "data-dir none" "key credential:alignd.key" >cred.conf
CREDENTIALS_DIRECTORY=$T/creds "$ALIGND" -n -f cred.conf -i 0 2>cred.err &&
	ok "key credential:alignd.key, a 0400 credential" || fail "credential: $(cat cred.err)"
chmod 440 creds/alignd.key
CREDENTIALS_DIRECTORY=$T/creds "$ALIGND" -n -f cred.conf -i 0 2>cred.err &&
	fail "a group-readable credential was accepted" ||
	{ grep -q "cred.conf:4: key file $T/creds/alignd.key is accessible by group" cred.err &&
		ok "group-readable credential refused: $(cat cred.err)" || fail "0440: $(cat cred.err)"; }
chmod 400 creds/alignd.key
if [ "$(id -u)" -eq 0 ] && command -v setpriv >/dev/null 2>&1 && command -v setfacl >/dev/null 2>&1 &&
	setfacl -m u:nobody:r creds/alignd.key 2>/dev/null; then
	chmod 755 "$T" creds
	setpriv --reuid=nobody --regid=nogroup --clear-groups env CREDENTIALS_DIRECTORY="$T/creds" \
		"$ALIGND" -n -f "$T/cred.conf" -i 0 2>cred.err &&
		ok "a root-owned credential with an ACL entry for the service's user" ||
		fail "ACL credential: $(cat cred.err)"
	setfacl -m u:daemon:r creds/alignd.key
	setpriv --reuid=nobody --regid=nogroup --clear-groups env CREDENTIALS_DIRECTORY="$T/creds" \
		"$ALIGND" -n -f "$T/cred.conf" -i 0 2>cred.err &&
		fail "a credential that another user may read was accepted" ||
		{ grep -q 'has an ACL that lets user' cred.err && ok "another user in the ACL refused" ||
			fail "ACL other user: $(cat cred.err)"; }
else
	echo "skipped: the ACL'd credential as another user (needs root, setpriv and setfacl)"
fi

# Under systemd: stderr is the journal ($JOURNAL_STREAM names it), so lines
# carry sd-daemon priorities and no time stamps; READY=1 goes to
# $NOTIFY_SOCKET once the ports are bound, STOPPING=1 on SIGTERM.
: >journal
js=$(stat -c '%d:%i' journal)
perl -MIO::Socket::UNIX -e '
	my $s = IO::Socket::UNIX->new(Type => SOCK_DGRAM, Local => $ARGV[0]) or die "$!";
	open(my $o, ">", $ARGV[1]) or die; $o->autoflush(1);
	for (1 .. 2) { $s->recv(my $m, 4096); print $o "$m\n"; }' "$T/notify.sock" "$T/notify.out" &
lpid=$!
PIDS="$PIDS $lpid"
i=0
while [ ! -S notify.sock ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
JOURNAL_STREAM=$js NOTIFY_SOCKET=$T/notify.sock "$ALIGND" -d -f none.conf -i 0 2>>journal &
apid=$!
PIDS="$PIDS $apid"
i=0
while ! grep -q READY=1 notify.out 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
grep -q '^READY=1$' notify.out && grep -q '^STATUS=node 0 of 1: clients on port [1-9]' notify.out &&
	ok "sd_notify: $(tr '\n' ' ' <notify.out)" || fail "no READY=1: $(cat notify.out 2>/dev/null)"
kill "$apid"
wait "$apid"
wait "$lpid"
grep -q '^STOPPING=1$' notify.out && ok "STOPPING=1 on SIGTERM" || fail "no STOPPING=1"
grep -Eq '^<6>alignd: alignd .* starting \(the ray caster.s (avx512|avx2|baseline) build\)$' journal && ! grep -qv '^<[0-7]>alignd: ' journal &&
	ok "journal lines: $(head -n 1 journal)" || fail "journal: $(cat journal)"
"$ALIGND" -d -f none.conf -i 0 2>plain &
apid=$!
PIDS="$PIDS $apid"
sleep 0.5
kill "$apid"
wait "$apid"
grep -Eq '^alignd: alignd .* starting \(the ray caster.s (avx512|avx2|baseline) build\)$' plain && ok "no priorities outside the journal" ||
	fail "plain stderr: $(cat plain)"

# Detaching: the parent returns once the child listens, and fails when it
# cannot (the port is taken), saying why on the terminal.
mkdir bg
printf '%s\n' "$n0" "listen 127.0.0.1:0" "data-dir $T/bg" >bg.conf
"$ALIGND" -f bg.conf -i 0 2>bg.err && [ -s bg/alignd.ports ] && ok "detached once listening" ||
	fail "detach: $(cat bg.err)"
bpid=$(awk '/^pid/ { print $2 }' bg/alignd.ports)
PIDS="$PIDS $bpid"
"$ALIGND" -f bg.conf -i 0 2>bg2.err && fail "a second node on the same port started" ||
	{ grep -q "cannot listen on 127.0.0.1:$port" bg2.err && ok "bind failure: $(cat bg2.err)" ||
		fail "second start: $(cat bg2.err)"; }
kill "$bpid"

echo "it_alignd: $FAILS failures"
[ "$FAILS" -eq 0 ]
