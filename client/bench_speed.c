/*
 * alignctl bench speed: how close the pipeline runs to this machine's
 * limits, each figure a ratio against a reference measured in the same
 * run -- the local shear against memcpy, ring shifts against raw TCP,
 * rendering against VolPack -- plus end-to-end frames per second, the
 * ring's memory and the 1 -> 2 node speed-up.  Parts live in bench_*.c.
 */
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <sys/wait.h>
#include <unistd.h>
#include "cli.h"
#include "bench_speed.h"

int bench_ring_start(bench *b, localring *r, unsigned nodes)
{
	char dir[300];
	snprintf(dir, sizeof dir, "%s/ring%u", b->tmp, nodes);
	mkdir(dir, 0755);
	return localring_start(r, b->alignd, dir, nodes,
	                       "timeout 30\ncompress-threshold 0\nmax-volume 1G\nlog-level warn\n");
}

void bench_add(bench *b, const char *metric, const char *unit, double ours, double ref,
               double ratio, int goal_kind, double goal, const char *note)
{
	if (b->n == b->cap) {
		size_t cap = b->cap ? 2 * b->cap : 32;
		bench_row *r = realloc(b->rows, cap * sizeof *r);
		if (!r)
			return;
		b->rows = r;
		b->cap = cap;
	}
	bench_row *r = &b->rows[b->n++];
	memset(r, 0, sizeof *r);
	snprintf(r->metric, sizeof r->metric, "%s", metric);
	snprintf(r->unit, sizeof r->unit, "%s", unit);
	r->ours = ours;
	r->ref = ref;
	r->ratio = isnan(ratio) && !isnan(ref) && ref != 0 ? ours / ref : ratio;
	r->goal_kind = goal_kind;
	r->goal = goal;
	snprintf(r->note, sizeof r->note, "%s", note ? note : "");
	/* Rows as they come, so a long run shows progress. */
	printf("  %-46s %10.4g %-6s ref %10.4g ratio %.3g\n", r->metric, r->ours, r->unit,
	       r->ref, r->ratio);
	fflush(stdout);
}

/* Seconds for memcpy of `bytes` in copies of buf bytes between two
 * buffers of that size, best of 3; NaN without memory. */
static double memcpy_secs(double bytes, size_t buf)
{
	unsigned char *src = malloc(buf), *dst = malloc(buf);
	double best = NAN;
	if (src && dst) {
		memset(src, 1, buf);
		memset(dst, 2, buf); /* fault the pages in before timing */
		volatile unsigned sink = 0;
		best = INFINITY;
		for (int run = 0; run < 3; run++) {
			double left = bytes, t0 = proc_now();
			for (size_t k = 0; left > 0 && k < 1000000; k++) {
				size_t c = left < (double)buf ? (size_t)left : buf;
				memcpy(dst, src, c);
				sink += dst[c / 2]; /* the copy is used: not optimised away */
				left -= (double)c;
			}
			double t = proc_now() - t0;
			best = t < best ? t : best;
		}
		(void)sink;
	}
	free(src);
	free(dst);
	return best;
}

/* Part 1: the local shear.  Every byte a plan moves inside a PU and
 * between PUs (align_stats: voxels_local * voxel bytes + bytes_moved)
 * against memcpy of as many bytes between two buffers larger than cache. */
static int shear_one(bench *b, size_t n, unsigned p, unsigned char *vol)
{
	align_layout_desc desc = {n, n, n, 1, p, ALIGN_PART_SLAB, 1};
	align_layout *l = NULL;
	align_dvol *d = NULL;
	align_plan *pl[180] = {NULL};
	int rc = align_layout_create(&l, &desc);
	if (rc == 0)
		rc = align_dvol_create(&d, l);
	if (rc == 0)
		rc = align_dvol_load(d, vol, n * n * n);
	/* 1-degree plans 0 -> 90 and back: the switch at 45 both ways. */
	for (int i = 0; rc == 0 && i < 180; i++) {
		double from = i < 90 ? i : 180 - i, to = i < 90 ? i + 1 : 179 - i;
		rc = align_plan_create_for(&pl[i], l, from, to, 0);
	}
	align_stats tot;
	memset(&tot, 0, sizeof tot);
	double t = 0;
	for (int i = 0; rc == 0 && i < 180; i++) {
		align_stats st;
		double t0 = proc_now();
		rc = align_dvol_execute(d, pl[i], &st);
		t += proc_now() - t0;
		align_stats_add(&tot, &st);
	}
	for (int i = 0; i < 180; i++)
		align_plan_destroy(pl[i]);
	align_dvol_destroy(d);
	align_layout_destroy(l);
	if (rc)
		return cli_align_error(rc, "bench shear");
	double bytes = (double)tot.voxels_local * 1 + (double)tot.bytes_moved;
	/* memcpy of as many bytes between two 64 MiB buffers (the reference)
	 * and between two of the volume's size (the shear's footprint). */
	double big = memcpy_secs(bytes, (size_t)64 << 20), small = memcpy_secs(bytes, n * n * n);
	if (isnan(big + small))
		return cli_error("bench shear: out of memory");
	char m[72], note[96];
	snprintf(m, sizeof m, "shear %zu^3 u8, p=%u, 1-deg 0..90..0", n, p);
	snprintf(note, sizeof note, "%.0f MB moved in %.3f s; memcpy %.1f GB/s at volume-sized buffers",
	         bytes / 1e6, t, bytes / small / 1e9);
	bench_add(b, m, "GB/s", bytes / t / 1e9, bytes / big / 1e9, NAN, GOAL_GE, 0.7, note);
	return CLI_OK;
}

int bench_shear(bench *b)
{
	size_t n = b->quick ? 96 : 256;
	unsigned char *vol = malloc(n * n * n);
	if (!vol)
		return cli_error("bench shear: out of memory");
	for (size_t i = 0; i < n * n * n; i++)
		vol[i] = (unsigned char)(i * 2654435761u >> 24);
	printf("1. local shear of 1-degree plans against memcpy\n");
	int rc = shear_one(b, n, 1, vol);
	if (rc == CLI_OK)
		rc = shear_one(b, n, 2, vol);
	free(vol);
	return rc;
}

static void print_table(const bench *b, FILE *f, int csv)
{
	static const char *const goal_op[] = {"", ">=", "<="};
	if (csv)
		fprintf(f, "metric,unit,ours,reference,ratio,goal,met,note\n");
	else
		fprintf(f, "\n%-46s %10s %-6s %10s %7s %6s %-4s\n", "metric", "ours", "unit",
		        "reference", "ratio", "goal", "met?");
	for (size_t i = 0; i < b->n; i++) {
		const bench_row *r = &b->rows[i];
		char goal[16] = "", met[8] = "";
		if (r->goal_kind) {
			snprintf(goal, sizeof goal, "%s%g", goal_op[r->goal_kind], r->goal);
			int ok = r->goal_kind == GOAL_GE ? r->ratio >= r->goal : r->ratio <= r->goal;
			snprintf(met, sizeof met, "%s", isnan(r->ratio) ? "n/a" : ok ? "yes" : "NO");
		}
		if (csv)
			fprintf(f, "\"%s\",%s,%.6g,%.6g,%.4g,%s,%s,\"%s\"\n", r->metric, r->unit, r->ours,
			        r->ref, r->ratio, goal, met, r->note);
		else
			fprintf(f, "%-46s %10.4g %-6s %10.4g %7.3g %6s %-4s\n", r->metric, r->ours, r->unit,
			        r->ref, r->ratio, goal, met);
	}
	if (!csv) {
		fprintf(f, "\nnotes:\n");
		for (size_t i = 0; i < b->n; i++)
			if (b->rows[i].note[0])
				fprintf(f, "  %s: %s\n", b->rows[i].metric, b->rows[i].note);
	}
}

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl bench speed [--csv FILE] [--only PARTS] [--quick]\n"
	           "                            [--alignd PATH]\n"
	           "PARTS: comma-separated shear,net,volpack,e2e (default all).  ALIGND in the\n"
	           "environment, or --alignd, names the daemon (default: ../daemon/alignd\n"
	           "beside this alignctl).\n");
}

static char scratch[256]; /* for the signal handler */

/* Kill the children, remove the scratch directory (fork and execv are
 * async-signal-safe), then die of the signal. */
static void on_signal(int sig)
{
	proc_kill_all();
	pid_t p = fork();
	if (p == 0) {
		char *rm[] = {"/bin/rm", "-rf", scratch, NULL};
		execv(rm[0], rm);
		_exit(127);
	}
	if (p > 0)
		waitpid(p, NULL, 0);
	signal(sig, SIG_DFL);
	raise(sig);
}

/* This client, and the daemon beside it unless named. */
static void find_binaries(bench *b, char *self, size_t selflen, char *d, size_t dlen)
{
	ssize_t k = readlink("/proc/self/exe", self, selflen - 1);
	self[k > 0 ? k : 0] = '\0';
	b->alignctl = self;
	if (!b->alignd)
		b->alignd = getenv("ALIGND");
	if (!b->alignd && localring_find_alignd(d, dlen) == 0)
		b->alignd = d;
}

int bench_speed(int argc, char **argv)
{
	bench b;
	memset(&b, 0, sizeof b);
	const char *csv = NULL, *only = "shear,net,volpack,e2e";
	static const struct option lo[] = {
		{"help", no_argument, NULL, 'h'}, {"quick", no_argument, NULL, 'q'},
		{"csv", required_argument, NULL, 'c'}, {"only", required_argument, NULL, 'o'},
		{"alignd", required_argument, NULL, 'd'}, {NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "bench", "bench speed", usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		switch (c) {
		case CLI_OPT_BAD: case CLI_OPT_HELP: return cli_opt_exit(c);
		case 'q': b.quick = 1; break;
		case 'c': csv = g.arg; break;
		case 'o': only = g.arg; break;
		default: b.alignd = g.arg; break;
		}
	}
	char self[1024], dpath[1100];
	find_binaries(&b, self, sizeof self, dpath, sizeof dpath);
	snprintf(b.tmp, sizeof b.tmp, "%s/alignctl-speed.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
	if (!mkdtemp(b.tmp))
		return cli_error("bench speed: cannot make a scratch directory");
	memcpy(scratch, b.tmp, sizeof scratch);
	atexit(proc_kill_all);
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	signal(SIGHUP, on_signal);
	signal(SIGPIPE, SIG_IGN);
	long cpus = sysconf(_SC_NPROCESSORS_ONLN);
	double load = NAN;
	FILE *la = fopen("/proc/loadavg", "r");
	if (la) {
		if (fscanf(la, "%lf", &load) != 1)
			load = NAN;
		fclose(la);
	}
	/* Other work on the machine shows in every ratio: say how much. */
	printf("bench speed: %ld processors online, load average %.2f at the start; the ray "
	       "caster's %s build\n\n", cpus, load, align_render_isa());
	static const struct { const char *name; int (*run)(bench *); } parts[] = {
		{"shear", bench_shear}, {"net", bench_net}, {"volpack", bench_volpack}, {"e2e", bench_e2e},
	};
	int rc = CLI_OK;
	double t0 = proc_now();
	for (size_t i = 0; i < sizeof parts / sizeof parts[0]; i++) {
		const char *p = strstr(only, parts[i].name);
		size_t len = strlen(parts[i].name);
		if (!p || (p > only && p[-1] != ',') || (p[len] && p[len] != ','))
			continue;
		if (parts[i].run(&b) != CLI_OK)
			rc = CLI_FAIL; /* the other parts still run */
	}
	proc_kill_all();
	print_table(&b, stdout, 0);
	printf("\nwhole benchmark: %.0f s\n", proc_now() - t0);
	if (csv) {
		FILE *f = fopen(csv, "w");
		if (!f)
			rc = cli_error("%s: cannot write", csv);
		else {
			print_table(&b, f, 1);
			if (fclose(f))
				rc = cli_error("%s: write error", csv);
		}
	}
	char *rm[] = {"/bin/rm", "-rf", b.tmp, NULL};
	if (rc == CLI_OK)
		proc_run(rm, NULL, NULL, 10);
	else
		fprintf(stderr, "bench speed: logs kept in %s\n", b.tmp);
	free(b.rows);
	return rc;
}
