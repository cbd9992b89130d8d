#!/bin/sh
# conf/alignd@.service as systemd reads it: valid (systemd-analyze verify,
# running the alignd of this build), and hardened to an exposure of at most
# 2.0 (systemd-analyze security --offline=true).  Skipped where systemd's
# tools are not installed (apt-get install systemd).
# env: ALIGND (absolute path to the binary)
set -u
: "${ALIGND:?set ALIGND}"
top=$(cd "$(dirname "$0")/.." && pwd)
unit=$top/conf/alignd@.service
MAX=2.0
if ! command -v systemd-analyze >/dev/null 2>&1; then
	echo "skipped: no systemd-analyze (apt-get install systemd)"
	exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok: $*"; }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }

# What install does to the unit, with this build's daemon.
sed "s|/usr/local/sbin/alignd|$ALIGND|" "$unit" >"$tmp/alignd@.service"
(cd "$tmp" && systemd-analyze verify --man=no "$tmp/alignd@test.service") >"$tmp/verify" 2>&1 &&
	[ ! -s "$tmp/verify" ] && ok "systemd-analyze verify: clean" ||
	no "systemd-analyze verify: $(cat "$tmp/verify")"

(cd "$top/conf" && systemd-analyze security --offline=true alignd@.service) >"$tmp/security" 2>&1
score=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p' "$tmp/security")
if [ -z "$score" ]; then
	no "no exposure level from systemd-analyze security: $(cat "$tmp/security")"
elif awk -v s="$score" -v m="$MAX" 'BEGIN { exit !(s <= m) }'; then
	ok "systemd-analyze security --offline=true conf/alignd@.service: $score (at most $MAX)"
else
	no "exposure $score above $MAX:
$(grep '✗' "$tmp/security")"
fi

# What the unit promises alignd, and what alignd relies on.
for want in 'ExecStart=/usr/local/sbin/alignd -d -f /etc/alignd/%i.conf' 'Type=notify' \
	'LoadCredential=alignd.key' 'StateDirectory=alignd/%i' 'DynamicUser=yes'; do
	grep -qx "$want" "$unit" && ok "$want" || no "the unit lacks $want"
done

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
