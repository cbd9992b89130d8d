# README.md and the documents under man/ as the tests read them (sourced;
# top is the top of the tree).

# readme_example FILE [NAME [DOC]]: the C program between <!-- NAME -->
# markers of DOC (default example.c of README.md; man/mpi.md holds
# mpi_example.c).
readme_example() {
	n=${2:-example.c}
	sed -n "/^<!-- $n -->\$/,/^<!-- \\/$n -->\$/p" "$top/${3:-README.md}" |
		sed '1,2d;$d' | sed '$d' >"$1"
	grep -q 'int main' "$1"
}

# readme_blocks DIR [DOC]: every ```sh (or shell, bash) block of DOC
# (default README.md) into DIR/NN.sh, in order, and DIR/NN.skip holding the
# reason of a "<!-- not run by tests/it_readme.sh: REASON -->" line just
# before it.
readme_blocks() {
	awk -v d="$1" '
		/^<!-- not run by tests\/it_readme\.sh: .* -->$/ {
			mark = $0; sub(/^<!-- not run by tests\/it_readme\.sh: /, "", mark); sub(/ -->$/, "", mark)
			next }
		/^```(sh|shell|bash)( |$)/ && !inb { inb = 1; n++; f = sprintf("%s/%02d.sh", d, n)
			printf "" > f
			if (mark != "") { print mark > sprintf("%s/%02d.skip", d, n) }
			mark = ""; next }
		/^```/ && inb { inb = 0; close(f); next }
		inb { print > f; next }
		/[^ ]/ { mark = "" }' "$top/${2:-README.md}"
}
