#!/bin/sh
# Our frames against VTK itself (issue 11): the same asymmetric volume and
# transfer function rendered by `alignctl render --local` and by VTK's
# vtkFixedPointVolumeRayCastMapper with the camera of the design
# conventions (DESIGN.md, shared with the project), compared view by
# view in tests/vtk_render.py (which says how VTK maps the same inputs).
# Needs python3 with VTK (Debian: python3-vtk9) and xvfb-run (xvfb, xauth):
# VTK's render window wants an X display even off screen.  Skips where
# they are missing.
set -u
A=${ALIGNCTL:?}
top=$(cd "$(dirname "$0")/.." && pwd)
pass=0 fail=0
ok() { pass=$((pass + 1)); }
no() { fail=$((fail + 1)); echo "FAIL: $*"; }

# The python3 first on PATH may be another build than Debian's, whose
# dist-packages hold VTK.
py=
for p in python3 /usr/bin/python3; do
	if command -v "$p" >/dev/null 2>&1 &&
		"$p" -c 'import vtkmodules.vtkRenderingVolume, vtkmodules.vtkRenderingOpenGL2' \
			>/dev/null 2>&1; then
		py=$p
		break
	fi
done
if [ -z "$py" ]; then
	echo "SKIP: no python3 with VTK (install python3-vtk9)"
	exit 0
fi
if ! command -v xvfb-run >/dev/null 2>&1 || ! command -v xauth >/dev/null 2>&1; then
	echo "SKIP: no xvfb-run or xauth for VTK's display (install xvfb xauth)"
	exit 0
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# -a: a free display number, other engineers' servers may be running; our
# own X server whatever DISPLAY says, so runs are alike everywhere.  No
# stdin: CI has none.
timeout 120 xvfb-run -a -s "-screen 0 320x240x24" \
	"$py" "$top/tests/vtk_render.py" --alignctl "$A" --dir "$tmp" </dev/null >"$tmp/out" 2>&1
rc=$?
cat "$tmp/out"
[ "$rc" -eq 0 ] && ok || no "vtk_render.py exited $rc"
grep -q '^FAIL' "$tmp/out" && no "a view disagrees with VTK" || ok

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
