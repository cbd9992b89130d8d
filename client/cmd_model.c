/* alignctl model: the communication model's tables and figures. */
#include <string.h>
#include "cli.h"

/* The paper's Table 1, for comparison beside our figures. */
static const struct { double step; size_t n; double unit, lng; unsigned max; } paper[] = {
	{1, 128, 89, 75, 3},     {1, 256, 356, 203, 5},
	{2, 128, 172, 99, 5},    {2, 256, 684, 222, 8},
	{5, 128, 409, 106, 11},  {5, 256, 1648, 222, 21},
	{10, 128, 678, 98, 16},  {10, 256, 2739, 201, 33},
};

static void model_usage(FILE *f)
{
	fprintf(f,
	        "usage: alignctl model table1 [--csv]\n"
	        "\n"
	        "table1  the paper's Table 1: rotating an N^3 volume from 0 to 45 degrees\n"
	        "        in steps of 1, 2, 5, 10 degrees, N = 128 and 256, from our plans;\n"
	        "        averages per angle visited, 0 included.  Columns: unit shifts\n"
	        "        (planes moved one slot), long shifts (planes moved at all), the\n"
	        "        longest shift, and ring rounds (synchronous exchanges, one message\n"
	        "        per link each, carrying every plane still moving that way).\n"
	        "  --csv  step_deg,n,unit_shifts,long_shifts,max_shift,ring_rounds\n");
}

static int table1(int argc, char **argv)
{
	int csv = 0;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--csv") == 0)
			csv = 1;
		else if (strcmp(argv[i], "--help") == 0) {
			model_usage(stdout);
			return CLI_OK;
		} else
			return cli_usage("model", "model table1: unknown option '%s'", argv[i]);
	}
	if (csv)
		printf("step_deg,n,unit_shifts,long_shifts,max_shift,ring_rounds\n");
	else
		printf("Table 1: rotating N^3 from 0 to 45 degrees; averages per angle visited\n\n"
		       "         unit shifts     long shifts     max shift    ring rounds\n"
		       "step    N   ours  paper     ours  paper   ours paper   ours\n");
	for (size_t i = 0; i < sizeof paper / sizeof paper[0]; i++) {
		align_rotation_cost c;
		int rc = align_model_rotation(paper[i].n, 0, 45, paper[i].step, &c);
		if (rc)
			return cli_align_error(rc, "model table1");
		if (csv)
			printf("%g,%zu,%.2f,%.2f,%u,%.2f\n", paper[i].step, paper[i].n,
			       c.unit_shifts, c.long_shifts, c.total.max_shift, c.ring_rounds);
		else
			printf("%4g %4zu %6.1f %6g   %6.1f %6g   %4u %4u   %6.2f\n", paper[i].step,
			       paper[i].n, c.unit_shifts, paper[i].unit, c.long_shifts, paper[i].lng,
			       c.total.max_shift, paper[i].max, c.ring_rounds);
	}
	return CLI_OK;
}

int cmd_model(int argc, char **argv)
{
	if (argc < 2) {
		model_usage(stderr);
		return CLI_USAGE;
	}
	if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
		model_usage(stdout);
		return CLI_OK;
	}
	if (strcmp(argv[1], "table1") == 0)
		return table1(argc - 1, argv + 1);
	return cli_usage("model", "model: unknown table '%s'", argv[1]);
}
