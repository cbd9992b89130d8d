# README.md as the tests read it (sourced; top is the top of the tree).

# readme_example FILE: the C program between <!-- example.c --> markers.
readme_example() {
	sed -n '/^<!-- example.c -->$/,/^<!-- \/example.c -->$/p' "$top/README.md" |
		sed '1,2d;$d' | sed '$d' >"$1"
	grep -q 'int main' "$1"
}
