#!/bin/sh
# Debian packages from a staged install (make deb): libalign0 (the shared
# library), libalign-dev (headers, static library, pkg-config, libalign(3)),
# alignd (the daemon, its unit, its pages, the user it runs as) and alignctl
# (the client), built with dpkg-deb; dependencies from dpkg-shlibdeps.
# Where libalign_mpi was built (mpicc), also libalign-mpi0 (its shared
# library) and libalign-mpi-dev (align_mpi.h, the .so link, pkg-config,
# libalign_mpi(3)): the MPI part has packages of its own, so that
# libalign-dev and libalign0 need no MPI.
# usage: build.sh OUTDIR VERSION   (from the top of the tree, after make)
set -eu
out=$1 version=$2
revision=1
top=$(pwd)
here=$top/pkg/deb
arch=$(dpkg --print-architecture)
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH)
maintainer=${DEB_MAINTAINER:-libalign maintainers <maintainers@libalign.example>}
# Reproducible: every date is the last commit's.
epoch=${SOURCE_DATE_EPOCH:-$(git -C "$top" log -1 --format=%ct 2>/dev/null || date +%s)}
export SOURCE_DATE_EPOCH=$epoch
umask 022

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
stage=$work/stage
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u SAN make -s -C "$top" install DESTDIR="$stage" PREFIX=/usr \
	LIBDIR=/usr/lib/$multiarch UNITDIR=/lib/systemd/system >/dev/null
lib=usr/lib/$multiarch

# move PKG PATH...: files of the stage into package PKG.
move() {
	p=$1
	shift
	for f in "$@"; do
		mkdir -p "$work/$p/$(dirname "$f")"
		mv "$stage/$f" "$work/$p/$f"
	done
}
move libalign0 $lib/libalign.so.0 $lib/libalign.so.0.1.0
packages="libalign0 libalign-dev alignd alignctl"
if [ -e "$stage/$lib/libalign_mpi.so.0" ]; then
	move libalign-mpi0 $lib/libalign_mpi.so.0 $lib/libalign_mpi.so.0.1.0
	move libalign-mpi-dev $lib/libalign_mpi.so $lib/pkgconfig/libalign_mpi.pc usr/include/align_mpi.h \
		usr/share/man/man3/libalign_mpi.3 $(cd "$stage" && ls usr/share/man/man3/align_mpi_*.3)
	packages="$packages libalign-mpi0 libalign-mpi-dev"
fi
move libalign-dev $lib/libalign.so $lib/libalign.a $lib/pkgconfig usr/include \
	usr/share/man/man3
move alignd usr/sbin/alignd lib/systemd/system usr/share/man/man5 usr/share/man/man7 \
	usr/share/man/man8
move alignctl usr/bin/alignctl usr/share/man/man1
ex=usr/share/doc/libalign/examples
mkdir -p "$work/alignd/usr/share/doc/alignd/examples" "$work/alignctl/usr/share/doc/alignctl/examples"
mv "$stage/$ex/alignd.conf" "$work/alignd/usr/share/doc/alignd/examples/"
mv "$stage/$ex"/* "$work/alignctl/usr/share/doc/alignctl/examples/"
rmdir "$stage/$ex" "$stage/usr/share/doc/libalign"
left=$(cd "$stage" && find . ! -type d)
[ -z "$left" ] || { echo "make deb: staged but in no package: $left" >&2; exit 1; }

for p in $packages; do
	r=$work/$p
	# Policy: stripped objects, compressed pages (links follow), a copyright
	# and a changelog per package.
	find "$r" -type f \( -name '*.so.*' -o -path '*/bin/*' -o -path '*/sbin/*' \) \
		-exec strip --strip-unneeded --remove-section=.comment --remove-section=.note {} +
	find "$r" -type f -name '*.a' -exec strip --strip-debug --enable-deterministic-archives {} +
	find "$r" -type f -name '*.so.*' -exec chmod 644 {} +
	if [ -d "$r/usr/share/man" ]; then
		find "$r/usr/share/man" -type f -exec gzip -9n {} +
		find "$r/usr/share/man" -type l | while read -r l; do
			ln -s "$(readlink "$l").gz" "$l.gz"
			rm "$l"
		done
	fi
	d=$r/usr/share/doc/$p
	mkdir -p "$d"
	sed "s/@YEAR@/$(date -u -d "@$epoch" +%Y)/" "$here/copyright" >"$d/copyright"
	printf '%s (%s-%s) unstable; urgency=medium\n\n  * Built from the repository with make deb.\n\n -- %s  %s\n' \
		"$p" "$version" "$revision" "$maintainer" "$(date -u -R -d "@$epoch")" | gzip -9n >"$d/changelog.Debian.gz"
	mkdir -p "$r/DEBIAN"
done

# Shared-library metadata: who provides libalign.so.0, and ldconfig.
echo "libalign 0 libalign0 (>= $version)" >"$work/libalign0/DEBIAN/shlibs"
echo "activate-noawait ldconfig" >"$work/libalign0/DEBIAN/triggers"
if [ -d "$work/libalign-mpi0" ]; then
	echo "libalign_mpi 0 libalign-mpi0 (>= $version)" >"$work/libalign-mpi0/DEBIAN/shlibs"
	echo "activate-noawait ldconfig" >"$work/libalign-mpi0/DEBIAN/triggers"
fi
for s in postinst prerm postrm; do install -m 755 "$here/$s" "$work/alignd/DEBIAN/$s"; done

# control PKG SECTION DEPENDS SHORT LONG [FIELD...]
control() {
	p=$1 section=$2 depends=$3 short=$4 long=$5
	shift 5
	{
		echo "Package: $p"
		echo "Version: $version-$revision"
		echo "Architecture: $arch"
		echo "Maintainer: $maintainer"
		echo "Installed-Size: $(du -sk --exclude=DEBIAN "$work/$p" | cut -f1)"
		[ -n "$depends" ] && echo "Depends: $depends"
		for f in "$@"; do echo "$f"; done
		echo "Section: $section"
		echo "Priority: optional"
		echo "Description: $short"
		echo "$long" | fold -s -w 72 | sed 's/ *$//; s/^/ /'
	} >"$work/$p/DEBIAN/control"
}
# Dependencies of the ELF files of PKG on other packages.
shlibdeps() {
	(cd "$work" && mkdir -p debian && touch debian/control &&
		dpkg-shlibdeps -O -S"$work/libalign0" -L"$work/libalign0/DEBIAN/shlibs" \
			$([ -d "$work/libalign-mpi0" ] && echo -S"$work/libalign-mpi0") \
			$(find "$1" -type f \( -name '*.so.*' -o -path '*/bin/*' -o -path '*/sbin/*' \)) 2>/dev/null |
		sed -n 's/^shlibs:Depends=//p')
}
what="libalign spreads a volume over a ring of machines as slabs of x-slices and aligns it for each view by shifting every plane around the ring by the difference of two discrete line patterns (Cohen-Or and Fleishman's incremental alignment), so each machine renders its rays with no further communication."
control libalign0 libs "$(shlibdeps libalign0)" \
	"parallel volume rendering by incremental alignment" "$what This package holds the shared library." \
	"Multi-Arch: same"
control libalign-dev libdevel \
	"libalign0 (= $version-$revision), libopenexr-dev, zlib1g-dev" \
	"parallel volume rendering by incremental alignment - development files" \
	"$what This package holds the headers, the static library, the pkg-config file and libalign(3)." \
	"Multi-Arch: same"
control alignd net "$(shlibdeps alignd), adduser" \
	"node daemon of a volume alignment ring" \
	"$what alignd holds one slab per machine, on two TCP links to its ring neighbours; alignd@.service runs one node per instance under systemd, with the cluster key as a credential."
control alignctl graphics "$(shlibdeps alignctl)" \
	"client and in-process pipeline for volume alignment rendering" \
	"$what alignctl submits volumes and viewing-angle streams to a ring of alignd nodes and writes the frames (OpenEXR, PPM); it also runs the whole pipeline in one process, the communication model and benchmarks."
if [ -d "$work/libalign-mpi0" ]; then
	control libalign-mpi0 libs "$(shlibdeps libalign-mpi0)" \
		"parallel volume rendering by incremental alignment - MPI ring" \
		"$what This package holds libalign_mpi, the ring of nodes on the ranks of an MPI communicator, for MPI programs that render the volumes their ranks hold." \
		"Multi-Arch: same"
	control libalign-mpi-dev libdevel \
		"libalign-mpi0 (= $version-$revision), libalign-dev (= $version-$revision), libopenmpi-dev" \
		"parallel volume rendering by incremental alignment - MPI development files" \
		"$what This package holds align_mpi.h, the pkg-config file of libalign_mpi and libalign_mpi(3)." \
		"Multi-Arch: same"
fi

mkdir -p "$out"
for p in $packages; do
	find "$work/$p" -exec touch -h -d "@$epoch" {} +
	dpkg-deb --root-owner-group -Zxz --build "$work/$p" "$out/${p}_$version-${revision}_$arch.deb" >/dev/null
	echo "$out/${p}_$version-${revision}_$arch.deb"
done
