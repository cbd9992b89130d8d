#!/bin/sh
# The Debian 12 packages libalign needs to build, to run the demo and to run
# every test, installed with apt-get: directly as root, through sudo
# otherwise.  .ci/run installs these and what CI adds (clang for fuzzing).
set -eu
packages="build-essential pkg-config libuv1-dev libopenexr-dev openexr zlib1g-dev
  libcmocka-dev libsodium-dev libpng-dev libjansson-dev libnifti2-dev libbz2-dev
  mandoc groff-base systemd acl iproute2 lintian time locales
  python3-vtk9 xvfb xauth libgl1-mesa-dri nifti-bin teem-apps libopenmpi-dev openmpi-bin"
if [ "$(id -u)" -eq 0 ]; then
	as_root=
else
	as_root=sudo
fi
$as_root env DEBIAN_FRONTEND=noninteractive apt-get update
# shellcheck disable=SC2086
$as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $packages
