/* alignctl model: the communication model's tables and figures. */
#include <math.h>
#include <stdlib.h>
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
	        "       alignctl model figures [--n N] [--nodes P] [--step DEG] [--csv]\n"
	        "       alignctl model rmse [--n N] [--nodes P] [--step DEG] [--steps K] [--csv]\n"
	        "       alignctl model scale [--calibration FILE] [--check] [--csv] [...]\n"
	        "\n"
	        "table1   the paper's Table 1: rotating an N^3 volume from 0 to 45 degrees\n"
	        "         in steps of 1, 2, 5, 10 degrees, N = 128 and 256, from our plans;\n"
	        "         averages per angle visited, 0 included.  Columns: unit shifts\n"
	        "         (planes moved one slot), long shifts (planes moved at all), the\n"
	        "         longest shift, and ring rounds (synchronous exchanges, one message\n"
	        "         per link each, carrying every plane still moving that way).\n"
	        "  --csv  step_deg,n,unit_shifts,long_shifts,max_shift,ring_rounds\n"
	        "\n"
	        "figures  the paper's Figures 8-10: an N^3 volume (default 128) on P PUs\n"
	        "         (default N) in slabs, at angles 0, DEG, 2 DEG, ... up to 45\n"
	        "         (default DEG 1).  align is the incremental step from angle-DEG to\n"
	        "         angle; shear3 (three-pass shear) and line (line drawing) are one\n"
	        "         frame at angle, from the initial state.  Per algorithm: voxels\n"
	        "         communicated (Fig. 8; voxel-hops between PUs; a line-drawing ray\n"
	        "         accumulator counts as one voxel), ring rounds (Fig. 9; global shift\n"
	        "         operations), unit shifts (planes moved one slot, as in table1).\n"
	        "         Figure 10 is the align voxels column at DEG 1; with another DEG\n"
	        "         it is printed as a table of its own (not with --csv).\n"
	        "  --csv  angle_deg, then for each of align, shear3, line: ALGO_voxels,\n"
	        "         ALGO_rounds, ALGO_unit_shifts, ALGO_messages, ALGO_bytes\n"
	        "         (bytes: 1 per voxel, 16 per ray accumulator)\n"
	        "\n"
	        "rmse     non-destructiveness: the smooth test volume (N default 32) rotated\n"
	        "         K times (default a full turn, 360/DEG) by DEG degrees (default 1),\n"
	        "         by the resampling three-pass shear and by alignment on P PUs\n"
	        "         (default N).  After each step, the RMS difference from the\n"
	        "         original transformed once by the total angle (the shear: rotated\n"
	        "         directly; alignment: a fresh volume aligned directly, cell by cell).\n"
	        "  --csv  step,angle_deg,shear_rmse,align_rmse\n"
	        "\n"
	        "scale    predicted frames per second on rings of 1..64 machines, N = 256..2048,\n"
	        "         1/10/100 Gbit/s links, beside the three-pass shear and sort-last\n"
	        "         binary-swap and radix-k; 'alignctl model scale --help' says more.\n");
}

static int table1(int argc, char **argv)
{
	static const struct option lo[] = {
		{"csv", no_argument, NULL, 'c'}, {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "model", "model table1", model_usage);
	int csv = 0;
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		if (c < 0)
			return cli_opt_exit(c);
		csv = 1;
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

/* Options shared by figures and rmse; 0 or a CLI_ exit code. */
typedef struct model_opts {
	size_t n, steps;
	unsigned nodes;
	double step;
	int csv;
} model_opts;

static int parse_opts(int argc, char **argv, const char *what, int allow_steps,
                      model_opts *o)
{
	static const struct option lo[] = {
		{"csv", no_argument, NULL, 'c'}, {"help", no_argument, NULL, 'h'},
		{"n", required_argument, NULL, 'n'}, {"nodes", required_argument, NULL, 'p'},
		{"step", required_argument, NULL, 's'}, {"steps", required_argument, NULL, 'k'},
		{NULL, 0, NULL, 0},
	};
	char name[32];
	snprintf(name, sizeof name, "model %s", what);
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "model", name, model_usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		const char *v = g.arg;
		size_t z;
		if (c < 0)
			return c == CLI_OPT_HELP ? -1 : CLI_USAGE;
		if (c == 'c') {
			o->csv = 1;
		} else if (c == 'k' && !allow_steps) {
			return cli_usage("model", "model %s: unknown option '--steps'", what);
		} else if (c == 's') {
			if (cli_parse_double(v, &o->step) || !(o->step > 0) || o->step > 45)
				return cli_usage("model", "model %s: --step '%s' is not in (0, 45]",
				                 what, v);
		} else if (cli_parse_size(v, &z) || z == 0 || z > 100000) {
			return cli_usage("model", "model %s: --%s '%s' is not a whole number in 1..100000",
			                 what, c == 'n' ? "n" : c == 'p' ? "nodes" : "steps", v);
		} else if (c == 'n') {
			o->n = z;
		} else if (c == 'p') {
			o->nodes = (unsigned)z;
		} else {
			o->steps = z;
		}
	}
	if (o->nodes == 0)
		o->nodes = (unsigned)(o->n < 100000 ? o->n : 100000);
	if (o->nodes > o->n)
		return cli_usage("model", "model %s: --nodes %u is more than N = %zu", what,
		                 o->nodes, o->n);
	return 0;
}

/* Angles 0, step, ... up to 45 (by index, so steps like 0.1 do not drift). */
static size_t angle_count(double step)
{
	return (size_t)floor(45.0 / step + 1e-9) + 1;
}

static int figure10(const model_opts *o)
{
	printf("\nFigure 10: alignment by 1-degree steps, N = %zu on %u PUs\n\n"
	       "angle      voxels  unit shifts  long shifts  rounds  max shift\n", o->n,
	       o->nodes);
	for (int a = 0; a <= 45; a++) {
		align_stats st;
		int rc = align_model_step(ALIGN_ALGO_ALIGN, o->n, o->nodes, a ? a - 1 : 0, a, &st);
		if (rc)
			return cli_align_error(rc, "model figures");
		printf("%5d %11llu %12llu %12llu %7llu %10u\n", a,
		       (unsigned long long)st.voxels_moved, (unsigned long long)st.unit_shifts,
		       (unsigned long long)st.long_shifts, (unsigned long long)st.ring_rounds,
		       st.max_shift);
	}
	return CLI_OK;
}

static int figures(int argc, char **argv)
{
	model_opts o = {128, 0, 0, 1.0, 0};
	int rc = parse_opts(argc, argv, "figures", 0, &o);
	if (rc)
		return rc < 0 ? CLI_OK : rc;
	size_t count = angle_count(o.step);
	double sum[ALIGN_ALGO_COUNT][3] = {{0}};
	align_stats probe;
	if (o.n > 4096 || align_model_step(ALIGN_ALGO_SHEAR3, o.n, o.nodes, 0, 0, &probe))
		return cli_usage("model", "model figures: --n %zu is more than 4096", o.n);
	if (o.csv) {
		printf("angle_deg");
		for (int g = 0; g < ALIGN_ALGO_COUNT; g++) {
			const char *nm = align_model_algo_name(g);
			printf(",%s_voxels,%s_rounds,%s_unit_shifts,%s_messages,%s_bytes", nm, nm,
			       nm, nm, nm);
		}
		printf("\n");
	} else {
		printf("Figures 8 and 9: N = %zu on %u PUs (slabs), 0 to 45 degrees by %g\n"
		       "align: incremental step from angle-%g; shear3, line: one frame from"
		       " the initial state\n\n"
		       "       voxels communicated (Fig. 8)        ring rounds (Fig. 9)"
		       "      unit shifts\n"
		       "angle       align      shear3        line   align shear3   line"
		       "   align shear3   line\n",
		       o.n, o.nodes, o.step, o.step);
	}
	for (size_t i = 0; i < count; i++) {
		double to = (double)i * o.step, from = i ? (double)(i - 1) * o.step : 0;
		align_stats st[ALIGN_ALGO_COUNT];
		for (int g = 0; g < ALIGN_ALGO_COUNT; g++) {
			rc = align_model_step(g, o.n, o.nodes, from, to, &st[g]);
			if (rc)
				return cli_align_error(rc, "model figures");
			sum[g][0] += (double)st[g].voxels_moved;
			sum[g][1] += (double)st[g].ring_rounds;
			sum[g][2] += (double)st[g].unit_shifts;
		}
		if (o.csv) {
			printf("%g", to);
			for (int g = 0; g < ALIGN_ALGO_COUNT; g++)
				printf(",%llu,%llu,%llu,%llu,%llu", (unsigned long long)st[g].voxels_moved,
				       (unsigned long long)st[g].ring_rounds,
				       (unsigned long long)st[g].unit_shifts,
				       (unsigned long long)st[g].messages,
				       (unsigned long long)st[g].bytes_moved);
			printf("\n");
			continue;
		}
		printf("%5g %11llu %11llu %11llu %7llu %6llu %6llu %7llu %6llu %6llu\n", to,
		       (unsigned long long)st[0].voxels_moved, (unsigned long long)st[1].voxels_moved,
		       (unsigned long long)st[2].voxels_moved, (unsigned long long)st[0].ring_rounds,
		       (unsigned long long)st[1].ring_rounds, (unsigned long long)st[2].ring_rounds,
		       (unsigned long long)st[0].unit_shifts, (unsigned long long)st[1].unit_shifts,
		       (unsigned long long)st[2].unit_shifts);
	}
	if (o.csv)
		return CLI_OK;
	double c = (double)count;
	printf(" mean %11.0f %11.0f %11.0f %7.1f %6.1f %6.1f %7.1f %6.1f %6.1f\n"
	       "(means per angle visited, 0 included, as Table 1 averages)\n",
	       sum[0][0] / c, sum[1][0] / c, sum[2][0] / c, sum[0][1] / c, sum[1][1] / c,
	       sum[2][1] / c, sum[0][2] / c, sum[1][2] / c, sum[2][2] / c);
	if (o.step == 1.0) {
		printf("\nFigure 10 is the align voxels column above (1-degree steps).\n");
		return CLI_OK;
	}
	return figure10(&o);
}

static int rmse(int argc, char **argv)
{
	model_opts o = {32, 0, 0, 1.0, 0};
	int rc = parse_opts(argc, argv, "rmse", 1, &o);
	if (rc)
		return rc < 0 ? CLI_OK : rc;
	if (o.steps == 0)
		o.steps = (size_t)floor(360.0 / o.step + 1e-9);
	double *sh = calloc(o.steps, sizeof *sh), *al = calloc(o.steps, sizeof *al);
	float *vol = malloc(o.n * o.n * o.n * sizeof *vol);
	if (!sh || !al || !vol) {
		free(sh);
		free(al);
		free(vol);
		return cli_error("model rmse: out of memory");
	}
	rc = align_model_nondestructive(o.n, o.nodes, o.step, o.steps, sh, al);
	double rms = 0;
	if (rc == 0 && (rc = align_model_test_volume(vol, o.n)) == 0) {
		for (size_t i = 0; i < o.n * o.n * o.n; i++)
			rms += (double)vol[i] * vol[i];
		rms = sqrt(rms / (double)(o.n * o.n * o.n));
	}
	if (rc) {
		free(sh);
		free(al);
		free(vol);
		return cli_align_error(rc, "model rmse");
	}
	size_t every = o.csv ? 1 : (o.steps + 35) / 36;
	if (o.csv)
		printf("step,angle_deg,shear_rmse,align_rmse\n");
	else
		printf("Non-destructiveness: test volume N = %zu (RMS %.5f), %zu steps of %g"
		       " degrees, alignment on %u PUs\n"
		       "RMS difference from the original transformed once by the total angle\n\n"
		       " step    angle   shear3 rmse  (of RMS)   align rmse\n",
		       o.n, rms, o.steps, o.step, o.nodes);
	for (size_t i = 0; i < o.steps; i++) {
		if ((i + 1) % every && i + 1 != o.steps)
			continue;
		double ang = (double)(i + 1) * o.step;
		if (o.csv)
			printf("%zu,%g,%.9g,%.9g\n", i + 1, ang, sh[i], al[i]);
		else
			printf("%5zu %8g %13.6f %8.1f%% %12g\n", i + 1, ang, sh[i],
			       100.0 * sh[i] / rms, al[i]);
	}
	free(sh);
	free(al);
	free(vol);
	return CLI_OK;
}

int cmd_model(int argc, char **argv)
{
	static const cli_cmd tables[] = {
		{"table1", table1, NULL}, {"figures", figures, NULL}, {"rmse", rmse, NULL},
		{"scale", cmd_model_scale, NULL}, {NULL, NULL, NULL},
	};
	return cli_dispatch("model", "table", tables, model_usage, argc, argv);
}
