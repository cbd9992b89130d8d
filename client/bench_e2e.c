/*
 * alignctl bench speed, parts 4 and 5: end-to-end frames per second of
 * alignctl on rings of 1, 2 and 4 nodes, the ring's memory against the
 * volume (resident, and private anonymous: RSS also counts the shared
 * library pages of every process), and the speed-up from 1 to 2 nodes.
 *
 * `alignctl render --ring` is measured when this alignctl has it;
 * otherwise `render --local --nodes P` (the pipeline in one process) and
 * `align --ring` (the ring's part of a frame) are measured separately, and
 * the rows say so.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cli.h"
#include "bench_speed.h"

/* Does this alignctl's render take --ring?  Asks its --help. */
static int has_ring_render(bench *b)
{
	char out[400];
	snprintf(out, sizeof out, "%s/render-help", b->tmp);
	char *argv[] = {(char *)b->alignctl, "render", "--help", NULL};
	if (proc_run(argv, out, NULL, 10) != 0)
		return 0;
	FILE *f = fopen(out, "r");
	char line[512];
	int yes = 0;
	while (f && fgets(line, sizeof line, f))
		yes |= strstr(line, "--ring") != NULL;
	if (f)
		fclose(f);
	return yes;
}

/* Sum of the per-frame "total X ms" of render --stats; frames counted. */
static double stats_total(const char *path, unsigned *frames)
{
	FILE *f = fopen(path, "r");
	char line[1024];
	double s = 0;
	*frames = 0;
	while (f && fgets(line, sizeof line, f)) {
		const char *p = strstr(line, " total ");
		double ms;
		if (strncmp(line, "frame ", 6) == 0 && p && sscanf(p, " total %lf ms", &ms) == 1) {
			s += ms / 1e3;
			++*frames;
		}
	}
	if (f)
		fclose(f);
	return s;
}

/* Frames per second of one alignctl command over the angle file: from its
 * --stats when it prints them (steady state), else wall clock / frames. */
double bench_run_fps(bench *b, char **argv, unsigned frames, double *wall, const char *tag)
{
	char err[400];
	snprintf(err, sizeof err, "%s/%s.err", b->tmp, tag);
	double t0 = proc_now();
	int rc = proc_run(argv, NULL, err, 120);
	*wall = proc_now() - t0;
	if (rc != 0) {
		cli_error("bench: %s %s failed (see %s)", argv[1], argv[2], err);
		return NAN;
	}
	unsigned got;
	double s = stats_total(err, &got);
	return got == frames && s > 0 ? frames / s : frames / *wall;
}

static int write_angles(const char *path, unsigned frames)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return cli_error("%s: cannot write", path);
	for (unsigned i = 0; i < frames; i++)
		fprintf(f, "%u\n", i);
	return fclose(f) ? cli_error("%s: write error", path) : 0;
}

/* Part 5 in one process: P PUs on P render threads (one core each), the
 * same frames as part 4; the ratio is fps(2) / fps(1). */
static double cpu_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* cores: CPU time over wall time, what the machine actually gave us. */
static double inproc_fps(const align_volume *v, const align_tf *tf, unsigned p, unsigned frames,
                         double *cores)
{
	align_render_opts o;
	align_render_opts_default(&o);
	align_renderer *r;
	align_frame *f;
	size_t w, h;
	if (align_renderer_create(&r, v, p, ALIGN_PART_SLAB, tf, &o))
		return NAN;
	align_renderer_threads(r, p);
	align_frame_default_size(v, &w, &h);
	if (align_frame_create(&f, w, h)) {
		align_renderer_destroy(r);
		return NAN;
	}
	double t0 = proc_now(), c0 = cpu_now();
	int rc = 0;
	for (unsigned i = 0; i < frames && rc == 0; i++) {
		align_view_angles va = {i, 0, 0};
		rc = align_renderer_frame(r, &va, 1, f, NULL);
	}
	double t = proc_now() - t0;
	*cores = (cpu_now() - c0) / t;
	align_frame_destroy(f);
	align_renderer_destroy(r);
	return rc ? NAN : frames / t;
}

/* Private anonymous bytes of the ring's daemons (Anonymous: in
 * /proc/PID/smaps_rollup): what they allocated, without the shared library
 * pages that RSS also counts in every process.  NaN if unreadable. */
static double ring_anon(const localring *r)
{
	double sum = 0;
	for (unsigned i = 0; i < r->n; i++) {
		char path[64], line[256];
		snprintf(path, sizeof path, "/proc/%ld/smaps_rollup", (long)r->pid[i]);
		FILE *f = fopen(path, "r");
		size_t kb = 0;
		int found = 0;
		while (f && !found && fgets(line, sizeof line, f))
			found = sscanf(line, "Anonymous: %zu kB", &kb) == 1;
		if (f)
			fclose(f);
		if (!found)
			return NAN;
		sum += (double)kb * 1024;
	}
	return sum;
}

static int speedup(bench *b, size_t n, unsigned frames)
{
	align_volume *v;
	align_tf *tf;
	align_error err;
	if (align_phantom(&v, "sphere", n, &err))
		return cli_error("phantom: %s", err.msg);
	if (align_tf_ramp(&tf, 0, 255)) {
		align_volume_destroy(v);
		return cli_error("bench: transfer function");
	}
	double c1, c2, f1 = inproc_fps(v, tf, 1, frames, &c1), f2 = inproc_fps(v, tf, 2, frames, &c2);
	char m[72], note[96];
	snprintf(m, sizeof m, "1->2 nodes speed-up %zu^3 (in-process)", n);
	snprintf(note, sizeof note, "1 render thread per node; CPU/wall %.2f (1 node), %.2f (2 nodes)",
	         c1, c2);
	bench_add(b, m, "fps", f2, f1, NAN, GOAL_GE, 1.8, note);
	align_tf_destroy(tf);
	align_volume_destroy(v);
	return isnan(f1 + f2) ? CLI_FAIL : CLI_OK;
}

/* Frames written as fast as they render: render --local of the same
 * frames with --out DIR/%04d.EXT against --out - into /dev/null, wall
 * clock for both (start-up included, the same in both), the ratio
 * fps(written) / fps(none). */
static int frame_output(bench *b, size_t n, unsigned frames, const char *angles)
{
	static const char *const fmt[] = {"exr", "png"};
	char vol[64];
	snprintf(vol, sizeof vol, "phantom:sphere:%zu", n);
	char *argv[] = {(char *)b->alignctl, "render", "--local", "--volume", vol, "--sampling",
	                "trilinear", "--angles", (char *)angles, "--out", "-", NULL};
	double t0 = proc_now();
	int rc = proc_run(argv, NULL, NULL, 300);
	double none = frames / (proc_now() - t0);
	if (rc != 0)
		return cli_error("bench: render --local --out - failed");
	for (int k = 0; k < 2; k++) {
		char out[400], m[72], note[96];
		snprintf(out, sizeof out, "%s/frames-%s/%%04d.%s", b->tmp, fmt[k], fmt[k]);
		argv[10] = out;
		t0 = proc_now();
		rc = proc_run(argv, NULL, NULL, 300);
		double fps = frames / (proc_now() - t0);
		if (rc != 0)
			return cli_error("bench: render --out %s failed", out);
		snprintf(m, sizeof m, "frame output .%s, %zu^3 trilinear", fmt[k], n);
		snprintf(note, sizeof note, "%u frames, wall clock; ref = --out - to /dev/null%s",
		         frames, k == 0 ? "; RLE, the default" : "");
		bench_add(b, m, "fps", fps, none, NAN, GOAL_GE, 0.9, note);
	}
	return CLI_OK;
}

int bench_e2e(bench *b)
{
	static const unsigned nodes[3] = {1, 2, 4};
	size_t sizes[2] = {128, 256};
	unsigned frames[2] = {120, 40}; /* a few seconds each: runs vary less */
	if (b->quick)
		sizes[0] = 32, sizes[1] = 64, frames[0] = frames[1] = 5;
	int ring_render = has_ring_render(b), rc = CLI_OK;
	printf("4. end-to-end frames per second, 1-degree steps%s\n",
	       ring_render ? "" : " (no 'render --ring' in this alignctl: render --local"
	                          " and align --ring measured instead)");
	/* The sphere phantom's values 0..255; render --ring needs the transfer
	 * function named, since the client does not hold the volume. */
	char tf[300];
	snprintf(tf, sizeof tf, "%s/sphere.tf", b->tmp);
	FILE *tff = fopen(tf, "w");
	if (!tff || fputs("0 0 0 0 0\n255 1 1 1 0.1\n", tff) < 0 || fclose(tff))
		return cli_error("bench: cannot write %s", tf);
	char angles[2][300];
	for (int s = 0; s < 2; s++) {
		snprintf(angles[s], sizeof angles[s], "%s/angles%d", b->tmp, s);
		if (write_angles(angles[s], frames[s]))
			return CLI_FAIL;
	}
	double local1[2] = {NAN, NAN}, ring1[2] = {NAN, NAN};
	for (int s = 0; s < 2 && !ring_render; s++)
		for (int i = 0; i < 3; i++) {
			char vol[64], np[8], m[72], note[96];
			snprintf(vol, sizeof vol, "phantom:sphere:%zu", sizes[s]);
			snprintf(np, sizeof np, "%u", nodes[i]);
			char *argv[] = {(char *)b->alignctl, "render", "--local", "--nodes", np, "--volume", vol,
			                "--angles", angles[s], "--out", "-", "--stats", NULL};
			double wall, fps = bench_run_fps(b, argv, frames[s], &wall, "render-local");
			if (i == 0)
				local1[s] = fps;
			snprintf(m, sizeof m, "render --local --nodes %u, %zu^3", nodes[i], sizes[s]);
			snprintf(note, sizeof note, "%u frames, %.2f s wall with start-up; ref = 1 node",
			         frames[s], wall);
			bench_add(b, m, "fps", fps, i ? local1[s] : NAN, NAN, GOAL_NONE, 0, note);
			rc = isnan(fps) ? CLI_FAIL : rc;
		}
	for (int i = 0; i < 3; i++) {
		localring r;
		if (bench_ring_start(b, &r, nodes[i])) {
			rc = CLI_FAIL;
			continue;
		}
		size_t idle = localring_rss(&r);
		for (int s = 0; s < 2; s++) {
			char size[24], m[72], note[96];
			snprintf(size, sizeof size, "%zu", sizes[s]);
			char *sub[] = {(char *)b->alignctl, "submit", "--ring", r.file, "--phantom", "sphere",
			               "--size", size, NULL};
			if (proc_run(sub, NULL, NULL, 120) != 0) {
				rc = cli_error("bench: submit %zu^3 to %u nodes failed", sizes[s], nodes[i]);
				break;
			}
			double vb = (double)sizes[s] * sizes[s] * sizes[s], rss = (double)localring_rss(&r);
			snprintf(m, sizeof m, "alignd RSS after submit, %u nodes, %zu^3", nodes[i], sizes[s]);
			snprintf(note, sizeof note, "idle %.1f MB; above idle %.2fx the volume; pad 1",
			         idle / 1e6, (rss - (double)idle) / vb);
			bench_add(b, m, "MB", rss / 1e6, vb / 1e6, NAN, GOAL_LE, 1.1, note);
			double anon = ring_anon(&r);
			snprintf(m, sizeof m, "alignd private after submit, %u nodes, %zu^3", nodes[i],
			         sizes[s]);
			snprintf(note, sizeof note, "Anonymous of smaps_rollup; RSS adds %.1f MB of mapped "
			         "files (libraries)", (rss - anon) / 1e6);
			bench_add(b, m, "MB", anon / 1e6, vb / 1e6, NAN, GOAL_LE, 1.1, note);
			char *al[] = {(char *)b->alignctl, "align", "--ring", r.file, "--angles", angles[s], NULL};
			char *rr[] = {(char *)b->alignctl, "render", "--ring", r.file, "--tf", tf, "--angles",
			              angles[s], "--out", "-", "--stats", NULL};
			double wall, fps = bench_run_fps(b, ring_render ? rr : al, frames[s], &wall, "ring");
			if (i == 0)
				ring1[s] = fps;
			snprintf(m, sizeof m, "%s --ring, %u nodes, %zu^3", ring_render ? "render" : "align",
			         nodes[i], sizes[s]);
			snprintf(note, sizeof note, "%u frames, %.2f s wall%s; ref = 1 node", frames[s], wall,
			         ring_render ? "" : ", alignment only (no frames)");
			bench_add(b, m, "fps", fps, i ? ring1[s] : NAN, NAN, GOAL_NONE, 0, note);
			rc = isnan(fps) ? CLI_FAIL : rc;
			if (ring_render && i == 1)
				bench_add(b, "1->2 nodes speed-up, ring", "fps", fps, ring1[s], NAN, GOAL_GE, 1.8,
				          "render --ring on loopback, 2 cores");
		}
		localring_stop(&r);
	}
	printf("5. 1 -> 2 nodes speed-up\n");
	for (int s = 0; s < 2; s++)
		if (speedup(b, sizes[s], frames[s]) != CLI_OK)
			rc = CLI_FAIL;
	printf("6. frames written as fast as they render\n");
	if (frame_output(b, sizes[1], frames[1], angles[1]) != CLI_OK)
		rc = CLI_FAIL;
	return rc;
}
