/*
 * alignctl model scale: measuring this machine's costs (scale.h), and the
 * calibration file that keeps them, so that the model itself runs fast and
 * gives the same numbers every time.  Every figure is the best of a few
 * runs: other work on the machine only ever makes things slower.
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "bench_speed.h"
#include "scale.h"
#include "wire.h"

#define K(name, unit, what) {#name, unit, what, offsetof(scale_calib, name)}
const scale_key scale_keys[] = {
	K(ns_sample, "ns", "ray casting per sample taken, one core (alignd renders on one)"),
	K(samples_per_voxel, "", "samples a frame takes per voxel of N^3 (the scene's opacity)"),
	K(ns_local, "ns", "alignment inside a node, per cell of a plane that moves"),
	K(ns_warp, "ns", "the entry's warp, per frame pixel"),
	K(ns_composite, "ns", "one 'over' of two RGBA float pixels (sort-last compositing)"),
	K(ns_resample, "ns", "one voxel of one 1-D linear resampling pass (three-pass shear)"),
	K(ns_client, "ns", "the client, per frame pixel: decode the floats, write PPM"),
	K(round_us, "us", "one ring round between alignd on loopback: the message latency"),
	K(tcp_mbps, "MB/s", "raw TCP on loopback: the software's byte rate"),
	K(cores, "", "processors online"),
	K(load, "", "load average when measured (information)"),
};
#undef K
const size_t scale_nkeys = sizeof scale_keys / sizeof scale_keys[0];

static double *field(scale_calib *c, size_t i)
{
	return (double *)((char *)c + scale_keys[i].off);
}

void scale_calib_print(FILE *f, const scale_calib *c)
{
	for (size_t i = 0; i < scale_nkeys; i++)
		fprintf(f, "  %-18s %12.6g %-5s %s\n", scale_keys[i].name,
		        *field((scale_calib *)c, i), scale_keys[i].unit, scale_keys[i].what);
}

int scale_calib_write(const char *path, const scale_calib *c)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return cli_error("%s: cannot write", path);
	fprintf(f, "# alignctl model scale calibration: 'key value' lines, '#' comments\n");
	for (size_t i = 0; i < scale_nkeys; i++)
		fprintf(f, "# %s (%s)\n%s %.9g\n", scale_keys[i].what,
		        scale_keys[i].unit[0] ? scale_keys[i].unit : "count", scale_keys[i].name,
		        *field((scale_calib *)c, i));
	return fclose(f) ? cli_error("%s: write error", path) : CLI_OK;
}

int scale_calib_read(const char *path, scale_calib *c)
{
	const char *kind = cli_not_regular(path);
	if (kind)
		return cli_error("%s is %s, not a regular file", path, kind);
	FILE *f = fopen(path, "r");
	if (!f)
		return cli_error("%s: %s", path, strerror(errno));
	char line[512];
	unsigned no = 0, seen = 0;
	int rc = CLI_OK;
	memset(c, 0, sizeof *c);
	while (rc == CLI_OK && fgets(line, sizeof line, f)) {
		no++;
		char key[64], extra[2];
		double v;
		char *h = strchr(line, '#');
		if (h)
			*h = 0;
		int k = sscanf(line, "%63s %lf %1s", key, &v, extra);
		if (k <= 0)
			continue;
		size_t i = 0;
		while (i < scale_nkeys && strcmp(key, scale_keys[i].name))
			i++;
		if (i == scale_nkeys)
			rc = cli_error("%s:%u: unknown key '%s'", path, no, key);
		else if (k != 2 || !isfinite(v) || v < 0 || (v == 0 && strcmp(key, "load")))
			rc = cli_error("%s:%u: %s needs one positive number", path, no, key);
		else {
			*field(c, i) = v;
			seen |= 1u << i;
		}
	}
	fclose(f);
	for (size_t i = 0; rc == CLI_OK && i < scale_nkeys; i++)
		if (!(seen & (1u << i)))
			rc = cli_error("%s: no '%s' line", path, scale_keys[i].name);
	return rc;
}

double scale_clock(int cpu)
{
	struct timespec ts;
	clock_gettime(cpu ? CLOCK_THREAD_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* The render costs: 1 node, 1 thread (this one), the frames of the turn at
 * 1-degree steps from a warm start at 0; best of `runs` for each ratio.
 * The stages' wall times are scaled by the share of a processor this
 * thread had during the frame, so the costs are processor time: what
 * other work on the machine takes is not charged to the renderer. */
static int calib_render(scale_calib *c, size_t n, unsigned runs)
{
	align_volume *v = NULL;
	align_tf *tf = NULL;
	align_error err = {0, ""};
	align_renderer *r = NULL;
	align_frame *f = NULL;
	align_render_opts o;
	align_render_opts_default(&o);
	size_t w = 0, h = 0;
	int rc = align_phantom(&v, "sphere", n, &err);
	if (rc == 0)
		rc = align_tf_parse(SCALE_TF, strlen(SCALE_TF), &tf, &err);
	if (rc == 0)
		rc = align_renderer_create(&r, v, 1, ALIGN_PART_SLAB, tf, &o);
	if (rc == 0 && (rc = align_renderer_threads(r, 1)) == 0 &&
	    (rc = align_frame_default_size(v, &w, &h)) == 0)
		rc = align_frame_create(&f, w, h);
	c->ns_sample = c->ns_local = c->ns_warp = INFINITY;
	for (unsigned run = 0; rc == 0 && run < runs; run++) {
		double rs = 0, as = 0, ws = 0, samples = 0, local = 0;
		for (int yaw = 0; rc == 0 && yaw <= 45; yaw++) {
			align_view_angles va = {run % 2 ? 45 - yaw : yaw, 0, 0};
			align_frame_stats st;
			double w0 = scale_clock(0), c0 = scale_clock(1);
			rc = align_renderer_frame(r, &va, 1, f, &st);
			double share = fmin(1, (scale_clock(1) - c0) / (scale_clock(0) - w0));
			if (yaw == 0)
				continue; /* the way back to the start */
			rs += st.render_s * share, as += st.align_s * share, ws += st.warp_s * share;
			samples += (double)st.render.samples;
			local += (double)st.shift.long_shifts * (double)n * (double)n;
		}
		c->samples_per_voxel = samples / 45 / ((double)n * n * n);
		c->ns_sample = fmin(c->ns_sample, rs / samples * 1e9);
		c->ns_local = fmin(c->ns_local, local > 0 ? as / local * 1e9 : 0);
		c->ns_warp = fmin(c->ns_warp, ws / 45 / ((double)w * h) * 1e9);
	}
	align_frame_destroy(f);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_volume_destroy(v);
	if (rc)
		return cli_error("model scale: calibration render: %s",
		                 err.msg[0] ? err.msg : align_strerror(rc));
	return CLI_OK;
}

/* Sort-last's inner loop: front over back, premultiplied RGBA. */
static double calib_composite(unsigned runs)
{
	size_t np = (size_t)1 << 20;
	float *a = malloc(np * 4 * sizeof *a), *b = malloc(np * 4 * sizeof *b);
	double best = NAN;
	if (a && b) {
		for (size_t i = 0; i < 4 * np; i++)
			a[i] = (float)(i % 7) / 8, b[i] = (float)(i % 5) / 6;
		best = INFINITY;
		for (unsigned run = 0; run < runs; run++) {
			double t0 = scale_clock(1);
			for (size_t i = 0; i < np; i++) {
				float t = 1 - a[4 * i + 3];
				for (int k = 0; k < 4; k++)
					b[4 * i + k] = a[4 * i + k] + t * b[4 * i + k];
			}
			best = fmin(best, (scale_clock(1) - t0) / (double)np * 1e9);
		}
		volatile float sink = b[np / 2];
		(void)sink;
	}
	free(a);
	free(b);
	return best;
}

/* The shear's passes: align_model_rotate3() is three of them over n^3. */
static double calib_resample(unsigned runs)
{
	size_t n = 64, nv = n * n * n;
	float *src = malloc(nv * sizeof *src), *dst = malloc(nv * sizeof *dst);
	double best = NAN;
	if (src && dst && align_model_test_volume(src, n) == 0) {
		best = INFINITY;
		for (unsigned run = 0; run < runs; run++) {
			double t0 = scale_clock(1);
			if (align_model_rotate3(src, dst, n, n, 30.0 + run))
				best = NAN;
			best = fmin(best, (scale_clock(1) - t0) / (3.0 * (double)nv) * 1e9);
		}
	}
	free(src);
	free(dst);
	return best;
}

/* What render --ring --out - does with a frame: floats off the wire, PPM
 * out (to /dev/null). */
static double calib_client(size_t w, size_t h, unsigned runs)
{
	align_frame *f;
	if (align_frame_create(&f, w, h))
		return NAN;
	size_t nf = w * h * 4;
	unsigned char *wire = malloc(nf * 4);
	FILE *null = fopen("/dev/null", "w");
	double best = NAN;
	if (wire && null) {
		for (size_t i = 0; i < nf; i++)
			f->rgba[i] = (float)(i % 11) / 12;
		align_wire_floats_put(wire, f->rgba, nf);
		best = INFINITY;
		for (unsigned run = 0; run < runs; run++) {
			double t0 = scale_clock(1);
			align_wire_floats_get(wire, f->rgba, nf);
			if (align_frame_write_ppm(f, null, NULL, NULL))
				best = NAN;
			best = fmin(best, (scale_clock(1) - t0) / (double)(w * h) * 1e9);
		}
	}
	if (null)
		fclose(null);
	free(wire);
	align_frame_destroy(f);
	return best;
}

int scale_scratch(bench *b, const char *alignd)
{
	static char self[1024];
	ssize_t k = readlink("/proc/self/exe", self, sizeof self - 1);
	self[k > 0 ? k : 0] = '\0';
	memset(b, 0, sizeof *b);
	b->alignctl = self;
	b->alignd = alignd;
	const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
	snprintf(b->tmp, sizeof b->tmp, "%s/alignctl-scale.XXXXXX", tmp);
	if (!mkdtemp(b->tmp))
		return cli_error("model scale: cannot make a scratch directory");
	atexit(proc_kill_all);
	return CLI_OK;
}

int scale_scratch_done(bench *b, int rc)
{
	char *rm[] = {"/bin/rm", "-rf", b->tmp, NULL};
	if (rc == CLI_OK)
		proc_run(rm, NULL, NULL, 10);
	else
		fprintf(stderr, "model scale: logs kept in %s\n", b->tmp);
	return rc;
}

/* One ring round on 2 alignd: ALIGN requests on a tiny cyclic volume, of
 * 1-degree steps (0 or 1 round each) and 0 <-> 45 (8 rounds each), one at
 * a time; the fastest of each round count, less its bytes at tcp_mbps:
 * the difference per round is a round's latency.  The fastest, since a
 * loaded machine only ever adds to it. */
static int calib_round(scale_calib *c, const char *alignd, unsigned runs)
{
	bench b;
	localring r;
	if (scale_scratch(&b, alignd))
		return CLI_FAIL;
	if (bench_ring_start(&b, &r, 2))
		return scale_scratch_done(&b, CLI_FAIL);
	int rc = bench_submit(&b, &r, 16, "cyclic", 0);
	double best[2] = {INFINITY, INFINITY}, rounds[2] = {1, 0};
	for (unsigned run = 0; rc == 0 && run < runs; run++)
		for (int i = 0; rc == 0 && i < 30; i++) {
			double yaw = i < 20 ? i + 1 : i % 2 ? 45 : 0;
			shift_tally t;
			if ((rc = bench_shifts(&r, &yaw, 1, &t)) != 0)
				break;
			double s = t.secs - (double)t.bytes / (c->tcp_mbps * 1e6);
			int big = i >= 20 && i % 2;
			if ((big || t.rounds == 1) && s < best[big])
				best[big] = s, rounds[big] = (double)t.rounds;
		}
	localring_stop(&r);
	if (rc)
		return scale_scratch_done(&b, cli_error("model scale: the ring measurement failed"));
	double us = (best[1] - best[0]) / (rounds[1] - rounds[0]) * 1e6;
	if (!(rounds[1] > rounds[0]) || !(us > 0))
		return scale_scratch_done(&b, cli_error("model scale: a ring round did not measure "
		                                        "(%.3g us)", us));
	c->round_us = us;
	return scale_scratch_done(&b, CLI_OK);
}

int scale_calibrate(scale_calib *c, const char *alignd, FILE *log)
{
	memset(c, 0, sizeof *c);
	c->cores = (double)sysconf(_SC_NPROCESSORS_ONLN);
	FILE *la = fopen("/proc/loadavg", "r");
	if (!la || fscanf(la, "%lf", &c->load) != 1)
		c->load = 0;
	if (la)
		fclose(la);
	fprintf(log, "model scale: calibrating on this machine (%g processors, load average "
	        "%.2f)...\n", c->cores, c->load);
	fflush(log);
	if (calib_render(c, 128, 3) != CLI_OK)
		return CLI_FAIL;
	c->ns_composite = calib_composite(5);
	c->ns_resample = calib_resample(3);
	c->ns_client = calib_client(222, 222, 5);
	c->tcp_mbps = 0;
	for (int run = 0; run < 3; run++)
		c->tcp_mbps = fmax(c->tcp_mbps, bench_raw_tcp((size_t)256 << 20, (size_t)1 << 20));
	if (!(c->ns_composite > 0) || !(c->ns_resample > 0) || !(c->ns_client > 0) ||
	    !(c->tcp_mbps > 0))
		return cli_error("model scale: calibration failed (out of memory?)");
	if (!alignd)
		return cli_error("model scale: alignd not found (needed to measure a ring round): "
		                 "give --alignd PATH, or --calibration FILE");
	return calib_round(c, alignd, 5);
}
