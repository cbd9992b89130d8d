#!/bin/sh
# make deb: four packages that lintian finds no error in, installed into a
# scratch root with dpkg (as root; otherwise unpacked there with dpkg-deb),
# maintainer scripts included -- the service user and the directories --
# then alignctl --version and the README's example program from that root,
# and a purge that leaves nothing behind.
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
for t in dpkg-deb dpkg-shlibdeps dpkg-architecture; do
	command -v $t >/dev/null 2>&1 || { echo "skipped: no $t (apt-get install dpkg-dev)"; exit 0; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok: $*"; }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH)

env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u SAN make -s -C "$top" deb DEBDIR="$tmp/deb" >"$tmp/built" 2>&1 ||
	{ cat "$tmp/built"; no "make deb failed"; exit 1; }
packages="libalign0 libalign-dev alignd alignctl"
# libalign_mpi's two, where mpicc built it.
[ -e "$top/lib/libalign_mpi.so" ] && packages="$packages libalign-mpi0 libalign-mpi-dev"
for p in $packages; do
	ls "$tmp/deb/${p}_"*.deb >/dev/null 2>&1 && ok "built $p" || no "no package $p"
done
debs=$(ls "$tmp/deb"/*.deb)

if command -v lintian >/dev/null 2>&1; then
	# shellcheck disable=SC2086
	lintian --fail-on error $debs >"$tmp/lintian" 2>&1 && ok "lintian: no errors ($(grep -c '^W:' "$tmp/lintian") warnings)" ||
		no "lintian: $(grep '^E:' "$tmp/lintian")"
else
	echo "skipped: lintian (apt-get install lintian)"
fi

root=$tmp/root
mkdir -p "$root"
if [ "$(id -u)" -eq 0 ]; then
	# A dpkg database of its own; the scripts run outside a chroot (there is
	# no shell in the root) with DPKG_ROOT set, and the host's user database
	# is left alone: adduser and getent are stubs that log their calls.
	mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates" "$root/var/lib/dpkg/triggers" "$tmp/stubs"
	: >"$root/var/lib/dpkg/status"
	: >"$root/var/lib/dpkg/available"
	printf '#!/bin/sh\necho "$(basename "$0") $*" >>"%s"\n[ "$(basename "$0")" = adduser ]\n' \
		"$tmp/calls" >"$tmp/stubs/adduser"
	cp "$tmp/stubs/adduser" "$tmp/stubs/getent"
	chmod 755 "$tmp/stubs/adduser" "$tmp/stubs/getent"
	dp() { PATH="$tmp/stubs:$PATH" dpkg --root="$root" --force-script-chrootless --force-depends \
		--log=/dev/null "$@" >"$tmp/dpkg" 2>&1; }
	# shellcheck disable=SC2086
	dp -i $debs && ok "dpkg -i into a scratch root" || no "dpkg -i: $(cat "$tmp/dpkg")"
	n=$(PATH="$tmp/stubs:$PATH" dpkg-query --admindir="$root/var/lib/dpkg" -W -f '${Status}\n' |
		grep -c 'install ok installed')
	want=$(echo $packages | wc -w)
	[ "$n" -eq "$want" ] && ok "$want packages installed" || no "$n packages installed, not $want"
	grep -q '^adduser --system .* alignd$' "$tmp/calls" && ok "postinst adds the system user alignd" ||
		no "no adduser: $(cat "$tmp/calls" 2>/dev/null)"
	[ -d "$root/etc/alignd" ] && [ "$(stat -c %a "$root/etc/credstore")" = 700 ] &&
		ok "postinst made /etc/alignd and /etc/credstore (0700)" || no "postinst directories"
else
	for d in $debs; do dpkg-deb -x "$d" "$root"; done
	ok "unpacked with dpkg-deb (not root: no dpkg --root install)"
fi

out=$("$root/usr/bin/alignctl" --version) && ok "alignctl --version from the root: $out" ||
	no "alignctl --version: $out"
out=$("$root/usr/sbin/alignd" --version) && ok "alignd --version from the root: $out" ||
	no "alignd --version: $out"
[ -f "$root/lib/systemd/system/alignd@.service" ] &&
	grep -q '^ExecStart=/usr/sbin/alignd ' "$root/lib/systemd/system/alignd@.service" &&
	ok "alignd@.service runs /usr/sbin/alignd" || no "the unit"
[ -e "$root/usr/share/man/man3/align_dvol_align.3.gz" ] && zcat "$root/usr/share/man/man3/align_dvol_align.3.gz" |
	grep -q '^\.Dt LIBALIGN 3' && ok "man 3 align_dvol_align is libalign(3)" || no "function pages"
# The development package builds the README's example against the shared library.
. "$top/tests/readmelib.sh"
readme_example "$tmp/example.c" || no "no example in README.md"
libdir=$root/usr/lib/$multiarch
flags=$(PKG_CONFIG_PATH=$libdir/pkgconfig PKG_CONFIG_SYSROOT_DIR=$root pkg-config --cflags --libs libalign)
if cc -o "$tmp/example" "$tmp/example.c" $flags 2>"$tmp/cc" &&
	LD_LIBRARY_PATH=$libdir "$tmp/example" | grep -q restored &&
	LD_LIBRARY_PATH=$libdir ldd "$tmp/example" | grep -q "libalign.so.0 => $libdir/"; then
	ok "the example program, linked to libalign0's libalign.so.0"
else
	no "example against the packages: $flags $(cat "$tmp/cc")"
fi

# The MPI development package: man/mpi.md's program builds against it.
if [ -e "$top/lib/libalign_mpi.so" ]; then
	readme_example "$tmp/mpi_example.c" mpi_example.c man/mpi.md || no "no mpi_example.c in man/mpi.md"
	flags=$(PKG_CONFIG_PATH=$libdir/pkgconfig PKG_CONFIG_SYSROOT_DIR=$root pkg-config --cflags --libs libalign_mpi 2>&1)
	[ -e "$root/usr/include/align_mpi.h" ] && grep -q 'Requires: libalign = ' "$libdir/pkgconfig/libalign_mpi.pc" &&
		ok "libalign-mpi-dev: align_mpi.h and libalign_mpi.pc" || no "libalign-mpi-dev: $flags"
	objdump -p "$libdir/libalign_mpi.so.0" | grep -q 'NEEDED *libalign.so.0' &&
		dpkg-deb -f "$tmp/deb"/libalign-mpi0_*.deb Depends | grep -q 'libalign0' &&
		ok "libalign-mpi0 links and depends on libalign0" || no "libalign-mpi0's dependencies"
fi

if [ "$(id -u)" -eq 0 ]; then
	# shellcheck disable=SC2086
	dp --purge $(echo $packages | tr ' ' '\n' | tac) && ok "dpkg --purge" || no "purge: $(cat "$tmp/dpkg")"
	left=$(cd "$root" && find . ! -path './var/lib/dpkg*' ! -type d)
	dirs=$(cd "$root" && find . -mindepth 1 -type d ! -path './var/lib/dpkg*' ! -path ./var/lib ! -path ./var \
		! -path ./etc)
	[ -z "$left$dirs" ] && ok "purge left nothing" || no "purge left: $left $dirs"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
