/* alignctl: the command-line client (placeholder main until the core lands). */
#include <stdio.h>
#include <string.h>
#include "align.h"

int main(int argc, char **argv)
{
	if (argc > 1 && strcmp(argv[1], "--version") == 0) {
		printf("alignctl %s\n", align_version());
		return 0;
	}
	fprintf(stderr, "usage: alignctl --version\n");
	return 2;
}
