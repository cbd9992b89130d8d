#!/bin/sh
# Every shell block of README.md runs as shown: in order, in a scratch
# directory holding a copy of conf/, with this build installed (make install
# into a scratch prefix) on PATH, and the ring on a loopback of its own
# (a network namespace) where unshare allows one.  A block marked
# "<!-- not run by tests/it_readme.sh: REASON -->" is skipped only for one
# of the reasons below.  The quick start is two commands that .ci/run runs,
# and deps.sh installs through sudo exactly when not root.
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
. "$top/tests/readmelib.sh"
S=$(mktemp -d "${TMPDIR:-/tmp}/it_readme.XXXXXX")
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok: $*"; }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
cleanup() {
	# Daemons a failed block left running: their ids are in alignd.ports.
	for f in "$S"/work/*/alignd.ports; do
		[ -f "$f" ] && kill "$(awk '/^pid/ { print $2 }' "$f")" 2>/dev/null
	done
	if [ "$fail" -eq 0 ]; then rm -rf "$S"; else echo "kept $S"; fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP
REASONS="the quick start itself; .ci/run runs it
needs a viewer (ffplay, from ffmpeg)
needs the ring's other machines and a viewer
needs root on a machine booted with systemd
is a benchmark: minutes on an idle machine"

mkdir "$S/blocks"
readme_blocks "$S/blocks"
n=$(ls "$S"/blocks/*.sh | wc -l)
[ "$n" -ge 5 ] && ok "$n shell blocks in README.md" || no "only $n shell blocks found"
for s in "$S"/blocks/*.skip; do
	[ -f "$s" ] || continue
	echo "$REASONS" | grep -qxF "$(cat "$s")" || no "block ${s##*/}: unknown reason '$(cat "$s")'"
done

# The quick start: the first block, two commands, both run by CI as written.
q=$S/blocks/01.sh
[ "$(grep -c . "$q")" -eq 2 ] && ok "quick start: two commands" || no "quick start: $(cat "$q")"
while read -r line; do
	grep -qxF "$line" "$top/.ci/run" && ok ".ci/run runs '$line'" || no ".ci/run does not run '$line'"
done <"$q"
# deps.sh: CI installs all it does; sudo exactly when not root.
pk=$(sed -n '/^packages="/,/"$/p' "$top/deps.sh" | tr -d '"' | sed 's/^packages=//')
for p in $pk; do
	grep -q "[ ]$p\\( \\|$\\)" "$top/.ci/run" || no "deps.sh installs $p, .ci/run does not"
done
ok "deps.sh's packages are in .ci/run"
mkdir "$S/stubs"
for c in apt-get sudo; do
	printf '#!/bin/sh\necho "%s $*" >>"%s/calls"\n[ %s = sudo ] && exec "$@"\nexit 0\n' \
		"$c" "$S" "$c" >"$S/stubs/$c"
done
for uid in 0 1000; do
	printf '#!/bin/sh\necho %s\n' "$uid" >"$S/stubs/id"
	chmod 755 "$S"/stubs/*
	: >"$S/calls"
	PATH="$S/stubs:$PATH" sh "$top/deps.sh" >/dev/null 2>&1 || no "deps.sh as uid $uid failed"
	if [ "$uid" -eq 0 ]; then
		! grep -q '^sudo' "$S/calls" && grep -q '^apt-get .*install' "$S/calls" &&
			ok "deps.sh as root: apt-get, no sudo" || no "as root: $(cat "$S/calls")"
	else
		grep -q '^sudo env DEBIAN_FRONTEND=noninteractive apt-get .*install' "$S/calls" &&
			ok "deps.sh as a user: sudo apt-get" || no "as a user: $(cat "$S/calls")"
	fi
done

# This build, installed as make install would for a user.
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u SAN make -s -C "$top" install PREFIX="$S/usr" >"$S/install.log" 2>&1 ||
	{ no "make install: $(cat "$S/install.log")"; exit 1; }
mkdir "$S/work"
cp -r "$top/conf" "$S/work/conf"
readme_example "$S/work/example.c" || no "no example.c in README.md"
cat >"$S/run.sh" <<RUN
export PATH="$S/usr/bin:$S/usr/sbin:\$PATH" PKG_CONFIG_PATH="$S/usr/lib/pkgconfig" \\
	LD_LIBRARY_PATH="$S/usr/lib"
cd "$S/work"
for b in "$S"/blocks/*.sh; do
	if [ -f "\${b%.sh}.skip" ]; then
		echo "skipped \${b##*/} (\$(cat "\${b%.sh}.skip")): \$(head -n 1 "\$b")"
		continue
	fi
	if timeout 600 sh -e "\$b" >"\${b%.sh}.log" 2>&1; then
		echo "ok: block \${b##*/}: \$(head -n 1 "\$b")"
	else
		echo "FAIL: block \${b##*/}, exit \$?:"
		cat "\$b"
		echo "--- its output, last lines:"
		tail -n 20 "\${b%.sh}.log"
	fi
done
RUN
if unshare -rn sh -c 'ip link set lo up' 2>/dev/null; then
	echo "ring ports on a network namespace of their own"
	unshare -rn sh -c "ip link set lo up && sh '$S/run.sh'" >"$S/results"
else
	echo "no network namespace (unshare -rn): ring ports on this machine's loopback"
	sh "$S/run.sh" >"$S/results"
fi
cat "$S/results"
pass=$((pass + $(grep -c '^ok: ' "$S/results")))
fail=$((fail + $(grep -c '^FAIL: ' "$S/results")))

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
