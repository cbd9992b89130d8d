#!/bin/sh
# The public headers compile as C99 and as C++, warning-free: align.h, and
# each header of include/align/ after it; they name nothing internal.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
cat >"$tmp/use.c" <<'C'
#include <align.h>
int main(void) { return align_strerror(ALIGN_EINVAL) == 0; }
C
cc -std=c99 -Wall -Wextra -Wpedantic -Werror -I"$top/include" -c "$tmp/use.c" -o "$tmp/c.o"
cp "$tmp/use.c" "$tmp/use.cc"
c++ -std=c++11 -Wall -Wextra -Wpedantic -Werror -I"$top/include" -c "$tmp/use.cc" -o "$tmp/cc.o"
pass=$((pass + 2))
# C++ sees C linkage: the symbol is not mangled.
nm "$tmp/cc.o" | grep -q ' U align_strerror$' || { echo "align.h lacks extern \"C\""; exit 1; }
pass=$((pass + 1))
for h in "$top"/include/align/*.h; do
	printf '#include <align.h>\n#include <align/%s>\nint main(void) { return 0; }\n' "${h##*/}" >"$tmp/h.c"
	cp "$tmp/h.c" "$tmp/h.cc"
	cc -std=c99 -Wall -Wextra -Wpedantic -Werror -I"$top/include" -c "$tmp/h.c" -o "$tmp/h.o" ||
		{ echo "FAIL: align/${h##*/} does not compile as C99"; exit 1; }
	c++ -std=c++11 -Wall -Wextra -Wpedantic -Werror -I"$top/include" -c "$tmp/h.cc" -o "$tmp/h.o" ||
		{ echo "FAIL: align/${h##*/} does not compile as C++"; exit 1; }
	pass=$((pass + 1))
done
# Installed headers include only each other and the C library's headers.
bad=$(grep -n '^#include "' "$top"/include/align.h "$top"/include/align/*.h | grep -v '"align/[a-z]*\.h"' || true)
[ -z "$bad" ] || { echo "FAIL: a public header includes a private one: $bad"; exit 1; }
pass=$((pass + 1))
echo "$pass passed, 0 failed"
