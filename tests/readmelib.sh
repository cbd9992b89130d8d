# README.md as the tests read it (sourced; top is the top of the tree).

# readme_example FILE [NAME]: the C program between <!-- NAME --> markers
# (default example.c; mpi_example.c is the MPI one).
readme_example() {
	n=${2:-example.c}
	sed -n "/^<!-- $n -->\$/,/^<!-- \\/$n -->\$/p" "$top/README.md" |
		sed '1,2d;$d' | sed '$d' >"$1"
	grep -q 'int main' "$1"
}

# readme_blocks DIR: every ```sh (or shell, bash) block into DIR/NN.sh, in
# order, and DIR/NN.skip holding the reason of a
# "<!-- not run by tests/it_readme.sh: REASON -->" line just before it;
# DIR/NN.mpi for a "<!-- run by tests/it_readme.sh where Open MPI is
# installed -->" line (the block needs mpicc, mpirun and libalign_mpi).
readme_blocks() {
	awk -v d="$1" '
		/^<!-- not run by tests\/it_readme\.sh: .* -->$/ {
			mark = $0; sub(/^<!-- not run by tests\/it_readme\.sh: /, "", mark); sub(/ -->$/, "", mark)
			next }
		/^<!-- run by tests\/it_readme\.sh where Open MPI is installed -->$/ { mpi = 1; next }
		/^```(sh|shell|bash)( |$)/ && !inb { inb = 1; n++; f = sprintf("%s/%02d.sh", d, n)
			printf "" > f
			if (mark != "") { print mark > sprintf("%s/%02d.skip", d, n) }
			if (mpi) { printf "" > sprintf("%s/%02d.mpi", d, n) }
			mark = ""; mpi = 0; next }
		/^```/ && inb { inb = 0; close(f); next }
		inb { print > f; next }
		/[^ ]/ { mark = ""; mpi = 0 }' "$top/README.md"
}
