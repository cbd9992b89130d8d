#!/bin/sh
# make install into a scratch DESTDIR with Debian's multiarch LIBDIR: exactly
# the files expected, a build of the README's example program against them
# with pkg-config, as a user would; then make uninstall leaves nothing.  An
# install that cannot write a file fails.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$top"
pass=0
ok() { pass=$((pass + 1)); }
die() { echo "FAIL: $*"; exit 1; }
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
prefix=/usr
libdir=$prefix/lib/$multiarch
# A fresh make: the sanitizer pass must not leak its settings into install.
mk() { env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u SAN make -s "$@" PREFIX=$prefix LIBDIR=$libdir; }
root=$tmp/root
mk install DESTDIR="$root" >/dev/null

# What must be there, and nothing else.
{
	for f in libalign.a libalign.so libalign.so.0 libalign.so.0.1.0 pkgconfig/libalign.pc; do
		echo "$libdir/$f"
	done
	echo "$prefix/include/align.h"
	for h in include/align/*.h; do echo "$prefix/include/align/${h##*/}"; done
	echo "$prefix/bin/alignctl"
	echo "$prefix/sbin/alignd"
	for m in man/*.[1-8]; do
		# libalign_mpi(3) goes with its library.
		[ "$m" = man/libalign_mpi.3 ] && [ ! -e lib/libalign_mpi.so ] && continue
		echo "$prefix/share/man/man${m##*.}/${m##*/}"
	done
	# A page of every exported function's name.
	nm -D --defined-only "$root$libdir/libalign.so.0.1.0" |
		awk -v d="$prefix/share/man/man3" '$2 == "T" { print d "/" $3 ".3" }'
	for f in alignd.conf ring.conf example.scene example.angles conf/*.tf; do
		echo "$prefix/share/doc/libalign/examples/${f##*/}"
	done
	echo "$prefix/lib/systemd/system/alignd@.service"
	# libalign_mpi where mpicc built it: its library, header, pkg-config
	# file, page, and a page of each function's name.
	if [ -e lib/libalign_mpi.so ]; then
		for f in libalign_mpi.so libalign_mpi.so.0 libalign_mpi.so.0.1.0 pkgconfig/libalign_mpi.pc; do
			echo "$libdir/$f"
		done
		echo "$prefix/include/align_mpi.h"
		nm -D --defined-only "$root$libdir/libalign_mpi.so.0.1.0" |
			awk -v d="$prefix/share/man/man3" '$2 == "T" { print d "/" $3 ".3" }'
	fi
} | sort >"$tmp/want"
(cd "$root" && find . ! -type d | sed 's|^\.||' | sort) >"$tmp/got"
diff "$tmp/want" "$tmp/got" >"$tmp/diff" && ok ||
	die "installed files differ (< missing, > unexpected):
$(cat "$tmp/diff")"
echo "ok: $(wc -l <"$tmp/got") files installed, as expected"

# Links resolve, the unit runs the installed daemon, alignd-protocol(7) is a page.
for l in "$root$prefix"/share/man/man3/align_*.3 "$root$libdir"/libalign.so "$root$libdir"/libalign.so.0; do
	[ -e "$l" ] || die "dangling link $l"
done
ok
grep -q "^ExecStart=$prefix/sbin/alignd " "$root$prefix/lib/systemd/system/alignd@.service" && ok ||
	die "the unit does not run $prefix/sbin/alignd"
cmp -s man/alignd-protocol.7 "$root$prefix/share/man/man7/alignd-protocol.7" && ok || die "alignd-protocol(7)"
grep -qx "libdir=$libdir" "$root$libdir/pkgconfig/libalign.pc" && ok || die "libalign.pc: libdir"

# The example is taken from README.md itself, so the README cannot drift.
. "$top/tests/readmelib.sh"
readme_example "$tmp/example.c" || die "no example in README.md"
export PKG_CONFIG_PATH="$root$libdir/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$root"
flags=$(pkg-config --cflags --libs libalign)
(cd "$tmp" && cc -std=c11 -Wall -Wextra -Wpedantic -Werror example.c $flags -o example)
out=$(LD_LIBRARY_PATH="$root$libdir" "$tmp/example")
echo "$out"
echo "$out" | grep -q 'restored' && ok || die "example did not restore the volume"
# The shared library carries its soname.
objdump -p "$root$libdir/libalign.so.0.1.0" | grep -q 'SONAME *libalign.so.0' && ok || die "bad soname"
if [ -e lib/libalign_mpi.so ]; then
	objdump -p "$root$libdir/libalign_mpi.so.0.1.0" | grep -q 'SONAME *libalign_mpi.so.0' && ok ||
		die "libalign_mpi: bad soname"
	# One libalign in a program that links both: libalign_mpi uses libalign.so's.
	objdump -p "$root$libdir/libalign_mpi.so.0.1.0" | grep -q 'NEEDED *libalign.so.0' && ok ||
		die "libalign_mpi.so does not link libalign.so.0"
	grep -qx "libdir=$libdir" "$root$libdir/pkgconfig/libalign_mpi.pc" &&
		grep -q '^Requires: libalign = ' "$root$libdir/pkgconfig/libalign_mpi.pc" && ok ||
		die "libalign_mpi.pc: $(cat "$root$libdir/pkgconfig/libalign_mpi.pc")"
fi

mk uninstall DESTDIR="$root" >/dev/null
left=$(cd "$root" && find . ! -type d)
[ -z "$left" ] && ok || die "uninstall left: $left"
for d in include/align share/doc/libalign; do
	[ ! -e "$root$prefix/$d" ] || die "uninstall left $prefix/$d"
done
ok

# The failure of the first report: a man7 that is not a directory.
mkdir -p "$tmp/bad$prefix/share/man"
: >"$tmp/bad$prefix/share/man/man7"
if mk install DESTDIR="$tmp/bad" >/dev/null 2>&1; then die "install succeeded without man7"; fi
ok
echo "$pass passed, 0 failed"
