#!/bin/sh
# make bench: run every tests/bench/*.sh except this one, in name order,
# stopping at the first that fails.  ALIGNCTL may name the client to use.
set -eu
dir=$(cd "$(dirname "$0")" && pwd)
for s in "$dir"/*.sh; do
	[ -f "$s" ] || continue
	[ "$s" = "$dir/run.sh" ] && continue
	echo "== $s"
	sh "$s"
done
