#!/bin/sh
# The man pages as Debian 12's groff and mandoc read them: every page renders
# to its last section with no warning, lints clean, keeps its brackets
# balanced, and libalign(3) names every public function.
set -u
top=$(cd "$(dirname "$0")/.." && pwd)
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if command -v groff >/dev/null 2>&1; then
	for m in "$top"/man/*.[1-8]; do
		p=${m##*/}
		groff -mandoc -Tutf8 -ww -z "$m" 2>"$tmp/warn"
		[ -s "$tmp/warn" ] && no "$p: groff warns: $(cat "$tmp/warn")" || ok
		# A title that starts with a callable macro (".%T An ...") swallows
		# the rest of the page: the last section must still be there.
		last=$(sed -n 's/^\.Sh //p' "$m" | tail -n 1 | tr -d '"')
		groff -mandoc -Tutf8 -P-c -P-b -P-u "$m" 2>/dev/null >"$tmp/page"
		grep -qx "$last" "$tmp/page" && ok || no "$p: stops before its last section, $last"
		# Parentheses and brackets balance within every paragraph.
		awk -v p="$p" 'BEGIN { RS = "" }
			{ o = gsub(/\(/, "("); c = gsub(/\)/, ")"); so = gsub(/\[/, "["); sc = gsub(/\]/, "]")
			  if (o != c || so != sc) { print p ": unbalanced brackets in:\n" $0; bad = 1 } }
			END { exit bad }' "$tmp/page" && ok || no "$p: brackets"
	done
else
	echo "skipped: groff is not installed (apt-get install groff-base)"
fi

if command -v mandoc >/dev/null 2>&1; then
	mandoc -Tlint -Wwarning "$top"/man/*.[1-8] && ok || no "man pages do not lint"
else
	echo "skipped: mandoc is not installed (apt-get install mandoc)"
fi

# Every function the headers export is in libalign(3): its NAME (so apropos
# finds it, and make install links a page of its name) and its SYNOPSIS.
sed -n 's/^ALIGN_EXTERN[^(]*[ *]\(align_[a-z0-9_]*\)(.*/\1/p' "$top"/include/align.h \
	"$top"/include/align/*.h | sort >"$tmp/api"
[ "$(wc -l <"$tmp/api")" -gt 100 ] && ok || no "found only $(wc -l <"$tmp/api") functions in the headers"
sed -n '/^\.Sh NAME/,/^\.Nd/s/^\.Nm \(align_[a-z0-9_]*\).*/\1/p' "$top/man/libalign.3" | sort >"$tmp/name"
sed -n 's/^\.Fn \(align_[a-z0-9_]*\) .*/\1/p' "$top/man/libalign.3" | sort -u >"$tmp/fn"
for f in name fn; do
	missing=$(comm -23 "$tmp/api" "$tmp/$f" | tr '\n' ' ')
	[ -z "$missing" ] && ok || no "libalign(3) $f lacks: $missing"
	# ... and names nothing else: no function the library does not have.
	extra=$(comm -13 "$tmp/api" "$tmp/$f" | tr '\n' ' ')
	[ -z "$extra" ] && ok || no "libalign(3) $f names functions no header declares: $extra"
done
# libalign_mpi(3) the same for align_mpi.h.
sed -n 's/^ALIGN_EXTERN[^(]*[ *]\(align_mpi_[a-z0-9_]*\)(.*/\1/p' "$top/include/align_mpi.h" | sort >"$tmp/mapi"
[ "$(wc -l <"$tmp/mapi")" -ge 8 ] && ok || no "found only $(wc -l <"$tmp/mapi") functions in align_mpi.h"
sed -n '/^\.Sh NAME/,/^\.Nd/s/^\.Nm \(align_[a-z0-9_]*\).*/\1/p' "$top/man/libalign_mpi.3" | sort >"$tmp/mname"
sed -n 's/^\.F[no] \(align_mpi_[a-z0-9_]*\).*/\1/p' "$top/man/libalign_mpi.3" | sort -u >"$tmp/mfn"
for f in mname mfn; do
	cmp -s "$tmp/mapi" "$tmp/$f" && ok || no "libalign_mpi(3) $f differs from align_mpi.h: $(diff "$tmp/mapi" "$tmp/$f" | grep '^[<>]' | tr '\n' ' ')"
done
# (tests/it_exports.sh checks what libalign.so exports against the headers.)

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
