#!/bin/sh
# libalign_mpi: the node core on MPI ranks (Open MPI), P = 1..4, slab and
# cyclic, the volume given by the root or registered in place by every
# rank; each frame bit for bit the in-process renderer's.  Then
# `mpirun alignctl render --mpi`: its EXR files and PPM stream byte for
# byte those of render --local --nodes P, and its errors.  Skipped where
# Open MPI (libopenmpi-dev, openmpi-bin) is not installed.
# env: ALIGNCTL (absolute path)
set -eu
A=${ALIGNCTL:?}
top=$(cd "$(dirname "$0")/.." && pwd)
if ! command -v mpicc >/dev/null 2>&1 || ! command -v mpirun >/dev/null 2>&1 ||
	[ ! -e "$top/lib/libalign_mpi.so" ]; then
	echo "skipped: Open MPI is not installed (apt-get install libopenmpi-dev openmpi-bin)"
	exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mpicc -std=c11 -Wall -Wextra -Wpedantic -Werror -I"$top/include" "$top/tests/mpi/mpi_frames.c" \
	-L"$top/lib" -lalign_mpi -lalign -o "$tmp/mpi_frames"
# As root (CI) Open MPI wants to be told; two cores run four ranks.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
export LD_LIBRARY_PATH="$top/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
pass=0 fail=0
for p in 1 2 3 4; do
	for part in slab cyclic; do
		for how in distribute register; do
			if out=$(timeout 60 mpirun --oversubscribe -np "$p" "$tmp/mpi_frames" "$part" "$how" 12 2>&1) &&
				echo "$out" | grep -q '^ok:'; then
				echo "$out" | grep '^ok:'
				pass=$((pass + 1))
			else
				echo "FAIL: $p ranks, $part, $how: $out"
				fail=$((fail + 1))
			fi
		done
	done
done
set +e # from here each check counts its own failure
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }

# man/mpi.md's MPI program, built with pkg-config against this build
# installed into a scratch prefix, on P = 1..4 ranks: its frame is
# --local's.  Its field, a ball, is made again here as a raw file for
# alignctl.  Then the document's command, as written.
env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS -u SAN make -s -C "$top" install PREFIX="$tmp/usr" >"$tmp/inst" 2>&1 &&
	ok || no "make install: $(cat "$tmp/inst")"
. "$top/tests/readmelib.sh"
readme_example "$tmp/mpi_example.c" mpi_example.c man/mpi.md && ok || no "no mpi_example.c in man/mpi.md"
flags=$(PKG_CONFIG_PATH="$tmp/usr/lib/pkgconfig" pkg-config --cflags --libs libalign_mpi) &&
	cc -std=c11 -Wall -Wextra -Wpedantic -Werror -o "$tmp/mpi_example" "$tmp/mpi_example.c" $flags \
	2>"$tmp/err" && ok || no "man/mpi.md's example does not build: $flags $(cat "$tmp/err")"
cat >"$tmp/field.c" <<'EOF'
#include <stdio.h>
int main(void)
{
	for (long z = 0; z < 48; z++)
		for (long y = 0; y < 48; y++)
			for (long x = 0; x < 48; x++) {
				long X = x - 24, Y = y - 24, Z = z - 24;
				putchar(X * X + Y * Y + Z * Z < 400 ? (unsigned char)(100 + 3 * X) : 0);
			}
	return 0;
}
EOF
cc -o "$tmp/field" "$tmp/field.c" && "$tmp/field" >"$tmp/field.raw"
printf '0 0 0 0 0\n255 1 1 1 0.1\n' >"$tmp/ramp.tf" # align_tf_ramp(0, 255)
for p in 1 2 3 4; do
	rm -f "$tmp/mpi_frame.exr" "$tmp/l0.exr"
	if (cd "$tmp" && LD_LIBRARY_PATH="$tmp/usr/lib" timeout 60 mpirun --oversubscribe -np "$p" \
		./mpi_example >"$tmp/err" 2>&1) &&
		echo "30 20" | "$A" render --local --nodes "$p" --volume "$tmp/field.raw" --raw 48,48,48,u8 \
			--tf "$tmp/ramp.tf" --size 84x84 --exr-compression zip --out "$tmp/l%d.exr" &&
		cmp -s "$tmp/mpi_frame.exr" "$tmp/l0.exr"; then
		ok
	else
		no "man/mpi.md's example on $p ranks: its frame is not --local's: $(cat "$tmp/err")"
	fi
done
mkdir "$tmp/doc" "$tmp/blocks"
cp "$tmp/mpi_example.c" "$tmp/doc/"
readme_blocks "$tmp/blocks" man/mpi.md
if [ -f "$tmp/blocks/01.sh" ] && (cd "$tmp/doc" && PATH="$tmp/usr/bin:$PATH" \
	PKG_CONFIG_PATH="$tmp/usr/lib/pkgconfig" LD_LIBRARY_PATH="$tmp/usr/lib" \
	OMPI_MCA_rmaps_base_oversubscribe=1 timeout 120 sh -e "$tmp/blocks/01.sh" >"$tmp/err" 2>&1) &&
	[ -s "$tmp/doc/mpi_frame.exr" ]; then
	ok
else
	no "man/mpi.md's command as written: $(cat "$tmp/blocks/01.sh" 2>/dev/null) $(cat "$tmp/err")"
fi

# The sanitized build (make check) links no MPI: alignctl says so.
if "$A" render --mpi --volume phantom:chiral:8 --out "$tmp/x%d.ppm" </dev/null 2>"$tmp/err"; then
	no "render --mpi outside mpirun succeeded"
elif grep -q 'built without MPI' "$tmp/err"; then
	echo "note: $A was built without MPI: render --mpi not tested"
	echo "$pass passed, $fail failed"
	[ "$fail" -eq 0 ]
	exit
fi

# Outside mpirun: a usage error that says how to start it.
env -u OMPI_COMM_WORLD_SIZE -u PMIX_RANK -u PMI_RANK -u PMI_SIZE \
	"$A" render --mpi --volume phantom:chiral:8 --out "$tmp/x%d.ppm" </dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q 'not started by an MPI launcher.*mpirun -np P' "$tmp/err" && ok ||
	no "render --mpi outside mpirun: $(cat "$tmp/err")"

# The same frames as --local, the options every rank parses alike.
printf '0\n# a comment\n30 10\n100 -20 15\n225\n359 0 0\n' >"$tmp/angles"
"$A" phantom --kind chiral --size 14 --out "$tmp/v.nrrd"
opts="--volume $tmp/v.nrrd --angles $tmp/angles --sampling trilinear --samples 2 --light 1,1,1
	--mode composite --size 23x19 --zoom 1.25 --half"
for p in 1 2 3 4; do
	for part in slab cyclic; do
		rm -rf "$tmp/m" "$tmp/l"
		# shellcheck disable=SC2086
		if timeout 60 mpirun --oversubscribe -np "$p" "$A" render --mpi $opts --partition "$part" \
			--out "$tmp/m/%d.exr" 2>"$tmp/err" &&
			"$A" render --local --nodes "$p" $opts --partition "$part" --out "$tmp/l/%d.exr" &&
			[ "$(ls "$tmp/m" | wc -l)" -eq 5 ] && diff -r "$tmp/m" "$tmp/l" >/dev/null; then
			ok
		else
			no "render --mpi -np $p $part: EXR frames differ from --local: $(cat "$tmp/err")"
		fi
		# The PPM stream on rank 0's stdout, its angles from stdin.
		if timeout 60 mpirun --oversubscribe -np "$p" "$A" render --mpi $opts --partition "$part" \
			--angles - --out - <"$tmp/angles" >"$tmp/m.ppm" 2>"$tmp/err" &&
			"$A" render --local --nodes "$p" $opts --partition "$part" --out - >"$tmp/l.ppm" &&
			[ -s "$tmp/m.ppm" ] && cmp -s "$tmp/m.ppm" "$tmp/l.ppm"; then
			ok
		else
			no "render --mpi -np $p $part: PPM stream differs from --local: $(cat "$tmp/err")"
		fi
	done
done

# Cuts: a box in world coordinates and clip planes become voxel
# coordinates on the root, which alone has the volume.
for cut in "--crop-world 2,11,0,13,1,9" "--clip 1,1,0,9 --clip 0,0,1,6" "--clip-view 0.5"; do
	# shellcheck disable=SC2086
	if timeout 60 mpirun --oversubscribe -np 3 "$A" render --mpi $opts $cut --out - \
		<"$tmp/angles" >"$tmp/m.ppm" 2>"$tmp/err" &&
		"$A" render --local --nodes 3 $opts $cut --out - >"$tmp/l.ppm" &&
		"$A" render --local --nodes 3 $opts --out - >"$tmp/u.ppm" &&
		cmp -s "$tmp/m.ppm" "$tmp/l.ppm" && ! cmp -s "$tmp/l.ppm" "$tmp/u.ppm"; then
		ok
	else
		no "render --mpi $cut: differs from --local (or cuts nothing): $(cat "$tmp/err")"
	fi
done

# Errors, with the exit codes of the other render modes.
mpirun --oversubscribe -np 2 "$A" render --mpi --nodes 3 --volume "$tmp/v.nrrd" \
	--out "$tmp/x%d.ppm" </dev/null >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && grep -q -- '--nodes 3, but 2 ranks' "$tmp/err" && ok ||
	no "--nodes against the ranks: $(cat "$tmp/err")"
mpirun --oversubscribe -np 2 "$A" render --mpi --volume "$tmp/none.nrrd" \
	--out "$tmp/x%d.ppm" </dev/null >/dev/null 2>"$tmp/err"
[ $? -eq 1 ] && grep -q 'none.nrrd' "$tmp/err" && ok || no "a missing volume: $(cat "$tmp/err")"
rm -rf "$tmp/b"
printf '10\nbad\n20\n' | mpirun --oversubscribe -np 3 "$A" render --mpi --volume "$tmp/v.nrrd" \
	--out "$tmp/b/%d.ppm" >/dev/null 2>"$tmp/err"
[ $? -eq 1 ] && grep -q -- "-:2: .*'bad'" "$tmp/err" && [ "$(ls "$tmp/b" | wc -l)" -eq 2 ] && ok ||
	no "a bad angle line: $(cat "$tmp/err"; ls "$tmp/b")"
mpirun --oversubscribe -np 2 "$A" render --mpi --volume "$tmp/v.nrrd" --out "$tmp/no/%d.bmp" \
	</dev/null >/dev/null 2>"$tmp/err"
[ $? -eq 2 ] && ok || no "a bad --out: $(cat "$tmp/err")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
