/*
 * alignctl bench: measurements that take longer than a test should, run by
 * `make bench`.  `accuracy` shows what each step up in accuracy costs in
 * time: image error against the analytic Marschner-Lobb signal versus
 * render time, for every sampling mode, samples per slice, classification
 * and shading.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "views.h"

#define PI 3.14159265358979323846

/* The benchmark's transfer function: a band around the 0.5 iso-value. */
static const char tf_text[] = "0 0 0 0 0\n0.45 0 0 0 0\n0.55 1 0.8 0.5 0.78\n1 1 1 1 0.78\n";

typedef struct ref_view {
	double yaw, pitch;
	size_t n;               /* volume side */
	const align_tf *tf;
	int lit;
	const align_render_opts *o;
} ref_view;

/* The analytic signal at voxel-space point p of an n^3 phantom. */
static double ml_at(const double p[3], size_t n)
{
	double k = 2.0 / ((double)n - 1);
	return align_marschner_lobb(-1 + k * p[0], -1 + k * p[1], -1 + k * p[2]);
}

/*
 * The reference image: every pixel's ray through the continuous signal in
 * steps of 1/8 voxel, shaded with its exact-to-1e-4 gradient, composited
 * as the renderer composites (1 - (1 - a)^h for a step of length h, front
 * to back).
 */
static void reference(const ref_view *rv, align_frame *f)
{
	double st = sin(rv->yaw * PI / 180), ct = cos(rv->yaw * PI / 180);
	double sp = sin(rv->pitch * PI / 180), cp = cos(rv->pitch * PI / 180);
	/* Rays from the camera, which sits along e = -d (the design conventions,
	 * DESIGN.md, shared with the project). */
	double d[3] = {-st * cp, -sp, -ct * cp}, r[3] = {ct, 0, -st}, u[3] = {-st * sp, cp, -ct * sp};
	double c = ((double)rv->n - 1) / 2, hi = (double)rv->n - 1, h = 0.125;
	double hw = ((double)f->w - 1) / 2, hh = ((double)f->h - 1) / 2, R = sqrt(3.0) * c + 1;
	const align_render_opts *o = rv->o;
	for (size_t j = 0; j < f->h; j++)
		for (size_t i = 0; i < f->w; i++) {
			double p0[3], C[3] = {0, 0, 0}, T = 1;
			for (int a = 0; a < 3; a++)
				p0[a] = c + ((double)i - hw) * r[a] + (hh - (double)j) * u[a];
			for (double t = -R; t <= R && 1 - T < o->ert; t += h) {
				double p[3];
				int in = 1;
				for (int a = 0; a < 3; a++) {
					p[a] = p0[a] + t * d[a];
					in = in && p[a] >= 0 && p[a] <= hi;
				}
				if (!in)
					continue;
				float rgba[4];
				align_tf_eval(rv->tf, ml_at(p, rv->n), rgba);
				if (!(rgba[3] > 0))
					continue;
				double col[3] = {rgba[0], rgba[1], rgba[2]};
				if (rv->lit) {
					double g[3], e = 1e-4, n2 = 0;
					for (int a = 0; a < 3; a++) {
						double q[3] = {p[0], p[1], p[2]}, v1, v0;
						q[a] += e;
						v1 = ml_at(q, rv->n);
						q[a] -= 2 * e;
						v0 = ml_at(q, rv->n);
						g[a] = (v1 - v0) / (2 * e);
						n2 += g[a] * g[a];
					}
					if (n2 > 0) {
						double diff = 0, spec = 0, inv = 1 / sqrt(n2);
						for (unsigned l = 0; l < o->nlights; l++) {
							double L[3], H[3], ln = 0, hn = 0, nl = 0, nh = 0;
							for (int a = 0; a < 3; a++)
								ln += o->light[l][a] * o->light[l][a];
							for (int a = 0; a < 3; a++) {
								L[a] = o->light[l][a] / sqrt(ln);
								H[a] = L[a] - d[a];
								hn += H[a] * H[a];
							}
							for (int a = 0; a < 3; a++) {
								nl += -g[a] * inv * L[a];
								nh += -g[a] * inv * H[a] / sqrt(hn);
							}
							diff += fabs(nl);
							spec += pow(fabs(nh), o->shininess);
						}
						/* Faded in up to a 64th of the tf's span (0..1) per voxel, as the
						 * renderer does. */
						double w = fmin(1, sqrt(n2) * 64);
						for (int a = 0; a < 3; a++)
							col[a] += w * (col[a] * (o->ambient + o->diffuse * diff - 1) +
							               o->specular * spec);
					}
				}
				double al = rgba[3] < 1 ? -expm1(log1p(-(double)rgba[3]) * h) : 1;
				for (int a = 0; a < 3; a++)
					C[a] += T * al * col[a];
				T *= 1 - al;
			}
			float *px = f->rgba + 4 * (j * f->w + i);
			for (int a = 0; a < 3; a++)
				px[a] = (float)C[a];
			px[3] = (float)(1 - T);
		}
}

static double rmse(const align_frame *a, const align_frame *b)
{
	double s = 0;
	size_t n = a->w * a->h * 4;
	for (size_t i = 0; i < n; i++) {
		double d = (double)a->rgba[i] - b->rgba[i];
		s += d * d;
	}
	return sqrt(s / (double)n);
}

/* A renderer for o on one node, and its best time for a frame that renders
 * (rays and warp; the volume stays aligned) over `runs` frames of one
 * view; ms, or -1 after an error.  st receives the last frame's stats. */
static double best_render(const align_volume *v, const align_tf *tf, const align_render_opts *o,
                          align_view_angles va, size_t runs, align_frame *f,
                          align_frame_stats *st)
{
	align_renderer *r;
	int e = align_renderer_create(&r, v, 1, ALIGN_PART_SLAB, tf, o);
	if (e) {
		cli_align_error(e, "renderer");
		return -1;
	}
	double best = INFINITY;
	for (size_t k = 0; k < runs; k++) {
		align_renderer_set(r, NULL, o); /* render again */
		align_renderer_frame(r, &va, 1, f, st);
		double t = st->render_s + st->warp_s;
		best = t < best ? t : best;
	}
	align_renderer_destroy(r);
	return best * 1e3;
}

static void bench_usage(FILE *f);

static int accuracy(int argc, char **argv)
{
	size_t sizes[4] = {128, 256}, nsizes = 2, runs = 0;
	const char *csv = NULL;
	static const struct option lo[] = {
		{"sizes", required_argument, NULL, 's'}, {"csv", required_argument, NULL, 'c'},
		{"runs", required_argument, NULL, 'r'}, {"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "bench", "bench accuracy", bench_usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		if (c < 0)
			return cli_opt_exit(c);
		if (c == 's') {
			double d[4];
			int k = cli_parse_reals(g.arg, d, 4);
			for (int j = 0; j < k; j++)
				if (d[j] < 8 || d[j] > 1024 || d[j] != floor(d[j]))
					k = -1;
			if (k < 1)
				return cli_usage("bench", "--sizes '%s': want up to 4 whole numbers from 8 "
				                 "to 1024, with commas between", g.arg);
			for (nsizes = 0; nsizes < (size_t)k; nsizes++)
				sizes[nsizes] = (size_t)d[nsizes];
		} else if (c == 'c') {
			csv = g.arg;
		} else if (cli_parse_size(g.arg, &runs) || runs == 0 || runs > 100) {
			return cli_usage("bench", "--runs '%s': want 1..100", g.arg);
		}
	}
	FILE *out = csv ? fopen(csv, "w") : NULL;
	if (csv && !out)
		return cli_error("%s: cannot write", csv);
	if (out)
		fprintf(out, "n,sampling,samples,classify,shading,ms,rmse\n");
	align_tf *tf;
	align_error err;
	if (align_tf_parse(tf_text, strlen(tf_text), &tf, &err))
		return cli_error("bench tf: %s", err.msg);
	static const char *const sm_name[] = {"nearest", "bilinear", "trilinear"};
	const double yaw = 30, pitch = 20;
	printf("Accuracy against the analytic Marschner-Lobb image, yaw %g pitch %g, 1 node\n\n", yaw, pitch);
	printf("%5s %-9s %2s %-4s %-5s %10s %9s\n", "N", "sampling", "K", "cls", "shade", "ms/frame", "RMSE");
	int rc = CLI_OK;
	for (size_t si = 0; si < nsizes && rc == CLI_OK; si++) {
		size_t n = sizes[si];
		align_volume *v;
		if (align_phantom(&v, "marschner-lobb", n, &err)) {
			rc = cli_error("phantom: %s", err.msg);
			break;
		}
		size_t w, h;
		align_frame_default_size(v, &w, &h);
		align_frame *f, *ref[2];
		align_frame_create(&f, w, h);
		align_render_opts o;
		align_render_opts_default(&o);
		o.light[0][0] = 1, o.light[0][1] = 1, o.light[0][2] = -1;
		for (int lit = 0; lit < 2; lit++) {
			align_frame_create(&ref[lit], w, h);
			o.nlights = (unsigned)lit;
			ref_view rv = {yaw, pitch, n, tf, lit, &o};
			reference(&rv, ref[lit]);
		}
		size_t nruns = runs ? runs : n <= 128 ? 3 : 2;
		for (int sm = 0; sm < 3; sm++)
			for (unsigned K = 1; K <= 4; K *= 2)
				for (int cls = 0; cls < 2; cls++)
					for (int lit = 0; lit < 2; lit++) {
						o.sampling = sm;
						o.samples = K;
						o.classify = cls;
						o.nlights = (unsigned)lit;
						align_frame_stats st;
						double ms = best_render(v, tf, &o, (align_view_angles){yaw, pitch, 0},
						                        nruns, f, &st);
						if (ms < 0) {
							rc = CLI_FAIL;
							break;
						}
						double err2 = rmse(f, ref[lit]);
						printf("%5zu %-9s %2u %-4s %-5s %10.1f %9.5f\n", n, sm_name[sm], K,
						       cls ? "pre" : "post", lit ? "on" : "off", ms, err2);
						fflush(stdout);
						if (out)
							fprintf(out, "%zu,%s,%u,%s,%s,%.3f,%.6f\n", n, sm_name[sm], K,
							        cls ? "pre" : "post", lit ? "on" : "off", ms, err2);
					}
		align_frame_destroy(f);
		align_frame_destroy(ref[0]);
		align_frame_destroy(ref[1]);
		align_volume_destroy(v);
	}
	if (out)
		fclose(out);
	align_tf_destroy(tf);
	return rc;
}

/* Cuts for bench effects, in an n^3 volume's voxel coordinates: the box of
 * the centre half of each axis; the plane x <= centre. */
static void cut_box(align_render_opts *o, size_t n)
{
	o->crop = 1;
	for (int a = 0; a < 3; a++)
		o->crop_box[2 * a] = 0.25 * ((double)n - 1), o->crop_box[2 * a + 1] = 0.75 * ((double)n - 1);
}

static void cut_plane(align_render_opts *o, size_t n)
{
	o->nclips = 1;
	o->clip[0][0] = 1, o->clip[0][3] = ((double)n - 1) / 2;
}

/*
 * What each effect of a scene costs: one frame of a 128^3 phantom with the
 * effect and without, and what a frame costs when only one kind of view
 * parameter changes (the stages that then run).
 */
static int effects(int argc, char **argv)
{
	size_t n = 128, runs = 3;
	static const struct option lo[] = {
		{"size", required_argument, NULL, 's'}, {"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "bench", "bench effects", bench_usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		if (c < 0)
			return cli_opt_exit(c);
		if (cli_parse_size(g.arg, &n) || n < 8 || n > 1024)
			return cli_usage("bench", "--size '%s': want 8..1024", g.arg);
	}
	align_volume *v;
	align_tf *tf;
	align_error err;
	if (align_phantom(&v, "marschner-lobb", n, &err))
		return cli_error("phantom: %s", err.msg);
	if (align_tf_parse(tf_text, strlen(tf_text), &tf, &err))
		return cli_error("bench tf: %s", err.msg);
	size_t w, h;
	align_frame_default_size(v, &w, &h);
	align_frame *f;
	align_frame_create(&f, w, h);
	align_render_opts base;
	align_render_opts_default(&base);
	base.sampling = ALIGN_SAMPLE_TRILINEAR;
	base.light[0][0] = 1, base.light[0][1] = 1, base.light[0][2] = -1;
	static const char *const names[] = {
		"trilinear, K 1, unlit, skip + ert (base)", "+ 1 light (gradients, +1 pad)",
		"+ 2 samples per slice", "- empty-space skipping", "- early ray termination",
		"pitch 0 (rows on voxels)", "nearest (no pads)", "MIP",
		"+ crop to the centre half of each axis", "+ clip plane through the centre",
		"+ view plane at depth 0", "+ crop, 2 clip planes and the view plane",
		"--interactive full level (+ 1 light)", "--interactive preview of it (stride 2)",
	};
	printf("What each effect costs: %zu^3 Marschner-Lobb, %zux%zu, yaw 30 pitch 20, 1 node, "
	       "best of %zu\n\n%-42s %10s %12s %12s\n", n, w, h, runs, "scene", "ms/frame",
	       "samples", "skipped");
	int rc = CLI_OK;
	for (size_t c = 0; c < sizeof names / sizeof names[0] && rc == CLI_OK; c++) {
		align_render_opts o = base;
		double pitch = 20;
		switch (c) {
		case 1: o.nlights = 1; break;
		case 2: o.samples = 2; break;
		case 3: o.skip_empty = 0; break;
		case 4: o.ert = 0; break;
		case 5: pitch = 0; break;
		case 6: o.sampling = ALIGN_SAMPLE_NEAREST; break;
		case 7: o.mode = ALIGN_MODE_MIP; break;
		case 8: cut_box(&o, n); break;
		case 9: cut_plane(&o, n); break;
		case 10: o.clip_view = 1; break;
		case 11:
			cut_box(&o, n), cut_plane(&o, n), o.clip_view = 1;
			o.clip[1][1] = 1, o.clip[1][3] = 0.6 * (double)n, o.nclips = 2;
			break;
		case 12: o.nlights = 1; break;
		case 13: { /* nearest, unlit, every other ray column (views.h) */
			align_render_opts lit = base;
			lit.nlights = 1;
			level_opts(LEVEL_PREVIEW, &lit, &o);
			break;
		}
		}
		align_frame_stats st;
		double ms = best_render(v, tf, &o, (align_view_angles){30, pitch, 0}, runs, f, &st);
		if (ms < 0) {
			rc = CLI_FAIL;
			break;
		}
		printf("%-42s %10.1f %12llu %12llu\n", names[c], ms,
		       (unsigned long long)st.render.samples, (unsigned long long)st.render.skipped);
	}
	/* Frames that change one thing: the stages the renderer runs. */
	align_renderer *r;
	if (rc == CLI_OK && align_renderer_create(&r, v, 4, ALIGN_PART_SLAB, tf, &base) == 0) {
		static const struct { const char *what; double yaw, pitch, roll, zoom; } steps[] = {
			{"first frame (align, render, warp)", 30, 20, 0, 1},
			{"nothing changed (copy)", 30, 20, 0, 1},
			{"roll 10 (warp only)", 30, 20, 10, 1},
			{"zoom 1.5 (warp only)", 30, 20, 10, 1.5},
			{"pitch 25 (render + warp, no shift)", 30, 25, 10, 1.5},
			{"yaw 31 (incremental align + render + warp)", 31, 25, 10, 1.5},
			{"crop (render + warp, no shift)", 31, 25, 10, 1.5},
			{"clip plane (render + warp, no shift)", 31, 25, 10, 1.5},
		};
		printf("\nOne change at a time, 4 simulated nodes:\n%-42s %8s %8s %8s %12s\n", "frame",
		       "align", "render", "warp", "bytes moved");
		for (size_t k = 0; k < sizeof steps / sizeof steps[0]; k++) {
			align_frame_stats st;
			align_render_opts o = base;
			if (k >= 6) { /* a cut is an option change: the renderer renders again */
				if (k == 6)
					cut_box(&o, n);
				else
					cut_plane(&o, n);
				align_renderer_set(r, NULL, &o);
			}
			align_renderer_frame(r, &(align_view_angles){steps[k].yaw, steps[k].pitch, steps[k].roll},
			                     steps[k].zoom, f, &st);
			printf("%-42s %8.2f %8.2f %8.2f %12llu\n", steps[k].what, st.align_s * 1e3,
			       st.render_s * 1e3, st.warp_s * 1e3, (unsigned long long)st.shift.bytes_moved);
		}
		align_renderer_destroy(r);
	}
	align_frame_destroy(f);
	align_tf_destroy(tf);
	align_volume_destroy(v);
	return rc;
}

static void bench_usage(FILE *f)
{
	fprintf(f, "usage: alignctl bench accuracy [--sizes 128,256] [--runs K] [--csv FILE]\n"
	           "       alignctl bench effects [--size N]\n"
	           "       alignctl bench speed [--csv FILE] [--only PARTS] [--quick] [--alignd PATH]\n"
	           "\n"
	           "accuracy  image error (RMSE of premultiplied RGBA) against the analytic\n"
	           "          Marschner-Lobb image versus render time per frame, for each\n"
	           "          sampling mode x samples per slice (1, 2, 4) x pre/post\n"
	           "          classification x shading off/on; best of K runs (default 3 at\n"
	           "          N <= 128, else 1), one node, yaw 30 pitch 20.\n"
	           "effects   what each effect of a scene costs (lights, samples, skipping,\n"
	           "          early termination, pitch 0, nearest, MIP, crop and clip planes),\n"
	           "          and which stages a frame runs when only roll, zoom, pitch, yaw or\n"
	           "          the cut change.\n"
	           "speed     ratios against this machine's limits, in one run: the local shear\n"
	           "          against memcpy, ring shifts on 2 alignd against raw TCP, render time\n"
	           "          against VolPack, end-to-end frames per second on rings of 1, 2, 4,\n"
	           "          the ring's memory, the 1 -> 2 node speed-up ('bench speed --help').\n");
}

int cmd_bench(int argc, char **argv)
{
	static const cli_cmd benches[] = {
		{"accuracy", accuracy, NULL}, {"effects", effects, NULL}, {"speed", bench_speed, NULL},
		{NULL, NULL, NULL},
	};
	return cli_dispatch("bench", "benchmark", benches, bench_usage, argc, argv);
}
