#!/bin/sh
# The public header compiles as C99 and as C++, warning-free.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat >"$tmp/use.c" <<'C'
#include <align.h>
int main(void) { return align_strerror(ALIGN_EINVAL) == 0; }
C
cc -std=c99 -Wall -Wextra -Wpedantic -Werror -I"$top/include" -c "$tmp/use.c" -o "$tmp/c.o"
cp "$tmp/use.c" "$tmp/use.cc"
c++ -std=c++11 -Wall -Wextra -Wpedantic -Werror -I"$top/include" -c "$tmp/use.cc" -o "$tmp/cc.o"
# C++ sees C linkage: the symbol is not mangled.
nm "$tmp/cc.o" | grep -q ' U align_strerror$' || { echo "align.h lacks extern \"C\""; exit 1; }
echo "2 passed, 0 failed"
