#!/bin/sh
# Install into a scratch DESTDIR and build the README's example program
# against the installed library with pkg-config, as a user would.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$top"
# A fresh make: the sanitizer pass must not leak its settings into install.
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make -s install DESTDIR="$tmp" PREFIX=/usr/local >/dev/null
for f in lib/libalign.a lib/libalign.so lib/libalign.so.0 lib/pkgconfig/libalign.pc \
         include/align.h bin/alignctl share/man/man1/alignctl.1 share/man/man3/libalign.3; do
	[ -e "$tmp/usr/local/$f" ] || { echo "not installed: $f"; exit 1; }
done
# The example is taken from README.md itself, so the README cannot drift.
sed -n '/^<!-- example.c -->$/,/^<!-- \/example.c -->$/p' README.md | sed '1,2d;$d' | sed '$d' >"$tmp/example.c"
grep -q 'int main' "$tmp/example.c" || { echo "no example in README.md"; exit 1; }
export PKG_CONFIG_PATH="$tmp/usr/local/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$tmp"
flags=$(pkg-config --cflags --libs libalign)
(cd "$tmp" && cc -std=c11 -Wall -Wextra -Wpedantic -Werror example.c $flags -o example)
out=$(LD_LIBRARY_PATH="$tmp/usr/local/lib" "$tmp/example")
echo "$out"
echo "$out" | grep -q 'restored' || { echo "example did not restore the volume"; exit 1; }
# The shared library carries its soname.
objdump -p "$tmp/usr/local/lib/libalign.so.0.1.0" | grep -q 'SONAME *libalign.so.0' || { echo "bad soname"; exit 1; }
echo "1 passed, 0 failed"
