#!/bin/sh
# libalign's public boundary, as installed: the functions libalign.so
# exports (nm -D --defined-only) are exactly the functions the installed
# headers declare, both ways; the library needs no library it does not use
# (no libsodium: the wire protocol and authentication are alignd's and
# alignctl's, in the internal lib/proto/) and calls no abort() or exit().
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$top"
pass=0
ok() { pass=$((pass + 1)); }
die() { echo "FAIL: $*"; exit 1; }
root=$tmp/root
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u SAN make -s install DESTDIR="$root" PREFIX=/usr \
	LIBDIR=/usr/lib >/dev/null
inc=$root/usr/include
so=$root/usr/lib/libalign.so.0

# Every function declaration the installed headers make, as the compiler
# sees them: gcc's -aux-info writes one line per declaration, naming its
# header, after the preprocessor (no pattern over the text to fool).
if ! cc -aux-info /dev/null -fsyntax-only -x c /dev/null 2>/dev/null; then
	echo "skipped: cc is not gcc (-aux-info), cannot list the headers' declarations"
	exit 0
fi
{
	echo '#include <align.h>'
	for h in "$inc"/align/*.h; do echo "#include <align/${h##*/}>"; done
} >"$tmp/all.c"
cc -std=c11 -I"$inc" -aux-info "$tmp/aux" -fsyntax-only "$tmp/all.c"
grep -F "/* $inc/" "$tmp/aux" | sed 's/^\/\*[^*]*\*\/ //' |
	sed -n 's/^extern [^(]*[ *]\([A-Za-z_][A-Za-z0-9_]*\) (.*/\1/p' | sort -u >"$tmp/declared"
[ "$(wc -l <"$tmp/declared")" -gt 100 ] && ok ||
	die "found only $(wc -l <"$tmp/declared") declarations in the installed headers"
# Nothing of the wire protocol is public any more.
grep -E '^align_(msg|wire|auth)_' "$tmp/declared" && die "the installed headers declare wire functions"
ok

# What the shared object defines for others: every kind of symbol (data
# too), not only functions.
nm -D --defined-only "$so" | awk '{ print $3 }' | sort -u >"$tmp/exported"
missing=$(comm -23 "$tmp/declared" "$tmp/exported" | tr '\n' ' ')
[ -z "$missing" ] && ok || die "declared in the headers, not exported by libalign.so: $missing"
extra=$(comm -13 "$tmp/declared" "$tmp/exported" | tr '\n' ' ')
[ -z "$extra" ] && ok || die "exported by libalign.so, declared in no installed header: $extra"
echo "ok: $(wc -l <"$tmp/exported") functions exported, each declared, each declaration exported"

# Dependencies: what it needs, and nothing of the protocol's.
needed=$(readelf -d "$so" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
case $needed in *sodium*|*uv*) die "libalign.so needs $needed" ;; esac
ok
nm -D --undefined-only "$so" | awk '{ print $2 }' | sed 's/@.*//' >"$tmp/undef"
grep -qE '^(sodium_|crypto_|randombytes_)' "$tmp/undef" && die "libalign.so calls libsodium"
ok
# The library never exits or aborts (align.h's promise), so it calls neither.
bad=$(grep -xE 'abort|exit|_exit|_Exit|quick_exit' "$tmp/undef" | tr '\n' ' ' || true)
[ -z "$bad" ] && ok || die "libalign.so calls $bad"
pc=$root/usr/lib/pkgconfig/libalign.pc
grep -q sodium "$pc" && die "libalign.pc names libsodium: $(grep sodium "$pc")"
ok
echo "ok: libalign.so needs $needed"
echo "$pass passed, 0 failed"
