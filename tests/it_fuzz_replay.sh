#!/bin/sh
# Replay every fuzz corpus and regression input (tests/fuzz/) through the
# fuzz targets built as plain programs (make builds them into FUZZ_REPLAY):
# an input that once crashed must never crash again, and the seeds must
# stay accepted by the checks the targets make.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
: "${FUZZ_REPLAY:?set by make: where the replay_* programs are}"
# Under ASan an allocation above 256 MiB is a failure, as it is under
# make fuzz (-malloc_limit_mb): a small input must not cost gigabytes, and
# no input here needs more than 70 MB.
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}max_allocation_size_mb=256"
export ASAN_OPTIONS
n=0
for t in wire nrrd angles tf conf; do
	dirs="$top/tests/fuzz/corpus/$t"
	[ -d "$top/tests/fuzz/regress/$t" ] && dirs="$dirs $top/tests/fuzz/regress/$t"
	# shellcheck disable=SC2086 # dirs is a list
	"$FUZZ_REPLAY/replay_$t" $dirs
	n=$((n + 1))
done
echo "$n passed, 0 failed"
