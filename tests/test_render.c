/*
 * Rendering aligned slabs: against an independent direct renderer, exact
 * where it must be exact, independent of the number of PUs, and stable on
 * numerically hard input.
 */
#include "direct.h"
#include "../lib/render_int.h"

static align_volume *blobs(size_t nx, size_t ny, size_t nz, double sx, double sy, double sz)
{
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, ALIGN_F32));
	v->sx = sx, v->sy = sy, v->sz = sz;
	float *d = v->data;
	double c[2][3] = {{nx * 0.45, ny * 0.5, nz * 0.55}, {nx * 0.7, ny * 0.3, nz * 0.35}};
	double s2[2] = {2 * pow(nx / 5.0, 2), 2 * pow(nx / 8.0, 2)};
	for (size_t z = 0; z < nz; z++)
		for (size_t y = 0; y < ny; y++)
			for (size_t x = 0; x < nx; x++) {
				double f = 0;
				for (int b = 0; b < 2; b++) {
					double dx = x - c[b][0], dy = y - c[b][1], dz = z - c[b][2];
					f += exp(-(dx * dx + dy * dy + dz * dz) / s2[b]);
				}
				/* A window that vanishes on the faces keeps the volume's
				 * edge from being a step the warp would blur. */
				f *= sin(M_PI * x / (nx - 1)) * sin(M_PI * y / (ny - 1)) * sin(M_PI * z / (nz - 1));
				d[x + nx * (y + ny * z)] = (float)f;
			}
	return v;
}

static align_tf *ramp_tf(double v0, double v1, double amax)
{
	char text[200];
	snprintf(text, sizeof text, "%.17g 0 0 0 0\n%.17g 1 1 1 %.17g\n", v0, v1, amax);
	align_tf *tf;
	AOK(align_tf_parse(text, strlen(text), &tf, NULL));
	return tf;
}

static align_frame *render_local(const align_volume *v, const align_tf *tf,
                                 const align_render_opts *o, unsigned p, int part,
                                 const double view[3], size_t w, size_t h)
{
	align_renderer *r;
	AOK(align_renderer_create(&r, v, p, part, tf, o));
	align_frame *f;
	AOK(align_frame_create(&f, w, h));
	align_view_angles va = {view[0], view[1], view[2]};
	AOK(align_renderer_frame(r, &va, 1.0, f, NULL));
	align_renderer_destroy(r);
	return f;
}

static double max_diff(const align_frame *f, const double *ref)
{
	double m = 0;
	for (size_t i = 0; i < f->w * f->h * 4; i++) {
		double d = fabs(f->rgba[i] - ref[i]);
		if (d > m)
			m = d;
	}
	return m;
}

/*
 * The grid of views the direct renderer checks, on a smooth volume that
 * vanishes on its faces.  Bounds are the max |difference| in any channel
 * (values reach about 0.8), and they are what the warp costs: the frame
 * interpolates between rays one voxel apart on the base plane, while the
 * direct renderer casts a ray through every pixel.
 *   trilinear 0.02: both reconstruct the same smooth field; what is left is
 *     linear interpolation of a smooth image, h^2/8 |I''| (seen: 0.011).
 *   bilinear 0.08: neighbouring rays snap to different nearest slices along
 *     the marching axis, a jump of up to |dI/dm| * 1/2 voxel (seen: 0.06 at
 *     pitch 90, 0.03 elsewhere).
 *   nearest 0.15: neighbouring rays read voxels one apart on every axis,
 *     |grad I| * 1 voxel (seen: 0.11).
 * Views that put base rays on pixel centres (yaw 0, 90, 180, 270, pitch 0)
 * agree to float rounding in every mode.
 */
static void test_against_direct(void **state)
{
	(void)state;
	static const double views[][3] = {
		{0, 0, 0}, {45, 0, 0}, {-45, 0, 0}, {90, 0, 0}, {135, 0, 0}, {180, 0, 0},
		{225, 0, 0}, {270, 0, 0}, {315, 0, 0}, {359.5, 0, 0}, {30, 30, 0},
		{200, -30, 0}, {60, 60, 0}, {10, -60, 0}, {100, 90, 0}, {300, -90, 0},
		{20, 10, 30},
	};
	static const double bound[3] = {0.15, 0.08, 0.02};
	static const unsigned nodes[] = {1, 3, 4, 7};
	align_volume *v = blobs(22, 18, 26, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 1, 0.15);
	dr_tf dtf = {0, 1, 0.15};
	size_t W = 30, H = 30;
	double *ref = malloc(W * H * 4 * sizeof *ref);
	for (int sm = 0; sm < 3; sm++) {
		double worst = 0;
		for (size_t vi = 0; vi < sizeof views / sizeof views[0]; vi++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.ert = 0;
			o.samples = sm == 2 ? 2 : 1;
			o.classify = vi % 3 == 2 ? ALIGN_CLASSIFY_PRE : ALIGN_CLASSIFY_POST;
			dr_render(v, &dtf, sm, o.samples, 0, o.classify == ALIGN_CLASSIFY_PRE, views[vi][0], views[vi][1], views[vi][2],
			          W, H, 1, ref);
			unsigned p = nodes[vi % 4];
			align_frame *f = render_local(v, tf, &o, p, ALIGN_PART_SLAB, views[vi], W, H);
			double d = max_diff(f, ref);
			if (d > worst)
				worst = d;
			if (d > bound[sm])
				fail_msg("sampling %d view (%g, %g, %g) on %u PUs: off by %g (bound %g)", sm,
				         views[vi][0], views[vi][1], views[vi][2], p, d, bound[sm]);
			align_frame_destroy(f);
		}
		print_message("sampling %d: worst difference %.3g (bound %.3g)\n", sm, worst, bound[sm]);
	}
	/* Anisotropic spacing: alignment follows the rays in voxel units. */
	align_volume_destroy(v);
	v = blobs(20, 16, 24, 1, 1.3, 0.7);
	static const double aviews[][3] = {{0, 0, 0}, {30, 20, 0}, {60, -45, 10}, {120, 0, 0},
	                                   {210, 70, 0}, {300, 10, 0}};
	for (int sm = 0; sm < 3; sm++)
		for (size_t vi = 0; vi < sizeof aviews / sizeof aviews[0]; vi++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.ert = 0;
			dr_render(v, &dtf, sm, 1, 0, 0, aviews[vi][0], aviews[vi][1], aviews[vi][2], W, H, 1, ref);
			align_frame *f = render_local(v, tf, &o, 2, ALIGN_PART_SLAB, aviews[vi], W, H);
			double d = max_diff(f, ref);
			if (d > bound[sm])
				fail_msg("anisotropic: sampling %d view (%g, %g, %g): off by %g (bound %g)", sm,
				         aviews[vi][0], aviews[vi][1], aviews[vi][2], d, bound[sm]);
			align_frame_destroy(f);
		}
	free(ref);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/*
 * Shading against the direct renderer: a light, pre- and post-classification,
 * every sampling, views along either marching axis, 1 and 3 PUs, so the
 * column march and the per-ray march both answer.  Views with base rays on
 * pixel centres (the last four) agree to float rounding; the others within
 * what the warp's interpolation costs, larger than unlit for the sharp
 * specular highlights (seen: 0.083, 0.044, 0.052).
 */
static void test_lit_against_direct(void **state)
{
	(void)state;
	static const double views[][3] = {{30, 30, 0}, {200, -30, 0}, {60, 60, 0},  {20, 10, 30},
	                                  {135, 0, 0}, {300, -75, 0}, {95, 20, 0},  {0, 0, 0},
	                                  {0, 90, 0},  {90, 0, 0},    {0, -90, 0}, {270, 0, 0}};
	static const double bound[3] = {0.12, 0.07, 0.08};
	align_volume *v = blobs(22, 18, 26, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 1, 0.15);
	dr_tf dtf = {0, 1, 0.15};
	dr_light lt = {{0.3, -0.5, 1}, 0.3, 0.7, 0.3, 20};
	size_t W = 30, H = 30, nviews = sizeof views / sizeof views[0];
	double *ref = malloc(W * H * 4 * sizeof *ref);
	for (int sm = 0; sm < 3; sm++) {
		double worst = 0;
		for (size_t vi = 0; vi < nviews; vi++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.ert = 0;
			o.samples = 1 + (unsigned)vi % 2;
			o.nlights = 1;
			o.classify = vi % 3 == 1 ? ALIGN_CLASSIFY_PRE : ALIGN_CLASSIFY_POST;
			memcpy(o.light[0], lt.L, sizeof lt.L);
			dr_render_lit(v, &dtf, &lt, sm, o.samples, 0, o.classify == ALIGN_CLASSIFY_PRE,
			              views[vi][0], views[vi][1], views[vi][2], W, H, 1, ref);
			unsigned p = vi % 2 ? 3 : 1;
			align_frame *f = render_local(v, tf, &o, p, ALIGN_PART_SLAB, views[vi], W, H);
			double d = max_diff(f, ref), b = vi + 4 >= nviews ? 1e-4 : bound[sm];
			worst = d > worst ? d : worst;
			if (d > b)
				fail_msg("lit: sampling %d view (%g, %g, %g) on %u PUs: off by %g (bound %g)",
				         sm, views[vi][0], views[vi][1], views[vi][2], p, d, b);
			align_frame_destroy(f);
		}
		print_message("lit, sampling %d: worst difference %.3g (bound %.3g)\n", sm, worst,
		              bound[sm]);
	}
	free(ref);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

static align_volume *random_u8(size_t nx, size_t ny, size_t nz, uint64_t seed)
{
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, ALIGN_U8));
	unsigned char *d = v->data;
	for (size_t i = 0; i < nx * ny * nz; i++)
		d[i] = (unsigned char)(tu_rand(&seed) >> 56);
	return v;
}

/* MIP with nearest sampling at yaw 0 is the maximum over z, at 90 the
 * maximum over x -- exactly, once pixels sit on voxel columns. */
static void test_mip_exact(void **state)
{
	(void)state;
	size_t nx = 13, ny = 9, nz = 11;
	align_volume *v = random_u8(nx, ny, nz, 5);
	align_tf *tf = ramp_tf(0, 255, 1);
	align_render_opts o;
	align_render_opts_default(&o);
	o.mode = ALIGN_MODE_MIP;
	for (unsigned p = 1; p <= 4; p += 3) {
		align_frame *f = render_local(v, tf, &o, p, ALIGN_PART_SLAB, (double[3]){0, 0, 0}, nx, ny);
		for (size_t j = 0; j < ny; j++)
			for (size_t i = 0; i < nx; i++) {
				double m = 0;
				for (size_t z = 0; z < nz; z++)
					m = fmax(m, align_volume_get(v, i, ny - 1 - j, z));
				float want[4];
				align_tf_eval(tf, m, want);
				assert_true(f->rgba[4 * (j * nx + i)] == want[0]);
				assert_true(f->rgba[4 * (j * nx + i) + 3] == 1.0f);
			}
		align_frame_destroy(f);
		/* Yaw 90: rays along +x, image right is -z. */
		f = render_local(v, tf, &o, p, ALIGN_PART_SLAB, (double[3]){90, 0, 0}, nz, ny);
		for (size_t j = 0; j < ny; j++)
			for (size_t i = 0; i < nz; i++) {
				double m = 0;
				for (size_t x = 0; x < nx; x++)
					m = fmax(m, align_volume_get(v, x, ny - 1 - j, nz - 1 - i));
				float want[4];
				align_tf_eval(tf, m, want);
				assert_true(f->rgba[4 * (j * nz + i)] == want[0]);
			}
		align_frame_destroy(f);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* The same frame from 1, 2 and 5 PUs, slab or cyclic, is bit-identical. */
static void test_frames_independent_of_nodes(void **state)
{
	(void)state;
	align_volume *v = blobs(20, 12, 17, 1, 1.5, 0.8);
	align_tf *tf = ramp_tf(0.05, 1.2, 0.3);
	static const double views[][3] = {{33, 20, 10}, {170, -70, 0}, {45, 0, 0}, {260, 90, 5}};
	for (int sm = 0; sm < 3; sm++)
		for (size_t vi = 0; vi < 4; vi++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.samples = 1 + (unsigned)vi % 3;
			o.classify = (int)vi & 1;
			if (vi == 1) {
				o.nlights = 2;
				o.light[0][0] = 1, o.light[0][1] = 1, o.light[0][2] = -1;
				o.light[1][2] = 1;
			}
			align_frame *ref = render_local(v, tf, &o, 1, ALIGN_PART_SLAB, views[vi], 31, 27);
			static const unsigned ps[] = {2, 5};
			for (int pi = 0; pi < 2; pi++)
				for (int part = 0; part < 2; part++) {
					align_frame *f = render_local(v, tf, &o, ps[pi], part, views[vi], 31, 27);
					if (!align_frame_equal(f, ref))
						fail_msg("sampling %d view %zu: %u PUs (%s) differ from 1", sm, vi,
						         ps[pi], part ? "cyclic" : "slab");
					align_frame_destroy(f);
				}
			align_frame_destroy(ref);
		}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Threads share the rays, never the results. */
static void test_threads_invisible(void **state)
{
	(void)state;
	align_volume *v = blobs(21, 10, 19, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 1, 0.3);
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	align_frame *f[3];
	for (unsigned t = 0; t < 3; t++) {
		align_renderer *r;
		AOK(align_renderer_create(&r, v, 3, ALIGN_PART_SLAB, tf, &o));
		AOK(align_renderer_threads(r, t * 2 + 1)); /* 1, 3, 5 */
		AOK(align_frame_create(&f[t], 30, 30));
		AOK(align_renderer_frame(r, &(align_view_angles){140, -35, 0}, 1, f[t], NULL));
		align_renderer_destroy(r);
	}
	assert_true(align_frame_equal(f[0], f[1]));
	assert_true(align_frame_equal(f[0], f[2]));
	for (int t = 0; t < 3; t++)
		align_frame_destroy(f[t]);
	assert_int_equal(align_renderer_threads(NULL, 1), ALIGN_EINVAL);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* The seam phantom at yaw 30: energy only on rays that pass through the
 * bright slabs at x = 0 and x = n-1, however the slots wrap. */
static void test_seam(void **state)
{
	(void)state;
	size_t n = 24;
	align_volume *v;
	AOK(align_phantom(&v, "seam", n, NULL));
	align_tf *tf = ramp_tf(0, 255, 0.5);
	for (int sm = 0; sm < 3; sm++) {
		align_render_opts o;
		align_render_opts_default(&o);
		o.sampling = sm;
		size_t W = 40, H = 30;
		align_frame *f = render_local(v, tf, &o, 3, ALIGN_PART_SLAB, (double[3]){30, 0, 0}, W, H);
		/* Pixel i looks along d from x = c + (i - (W-1)/2) cos 30 ... the
		 * ray meets x = x0 at some z; it misses both slabs if for every z
		 * in the volume it stays more than 2 voxels from x = 0 and n-1. */
		double c = (n - 1) / 2.0, th = M_PI / 6;
		size_t dark = 0, lit = 0;
		for (size_t i = 0; i < W; i++) {
			double off = (double)i - (W - 1) / 2.0;
			double px = c + off * cos(th), pz = c - off * sin(th);
			double xmin = 1e9, xmax = -1e9;
			for (double z = 0; z <= n - 1; z += 0.25) {
				double x = px + (z - pz) * tan(th);
				xmin = fmin(xmin, x), xmax = fmax(xmax, x);
			}
			int near = xmin < 2.5 || xmax > n - 3.5;
			for (size_t j = 0; j < H; j++) {
				const float *px4 = f->rgba + 4 * (j * W + i);
				if (!near) {
					if (px4[3] != 0 || px4[0] != 0)
						fail_msg("sampling %d: energy %g at pixel (%zu, %zu), far from both slabs",
						         sm, px4[3], i, j);
					dark++;
				} else
					lit += px4[3] > 0;
			}
		}
		assert_true(dark > 100 && lit > 100);
		align_frame_destroy(f);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A constant column: every sample has the same colour and opacity, so a
 * double-precision reference is closed-form: T world units of material of
 * opacity a let (1 - a)^T through, and a = 1 is opaque at once. */
static void test_compositing_stable(void **state)
{
	(void)state;
	static const double alphas[] = {1e-7, 1 - 1e-7, 0.95, 1};
	static const double spacing[] = {1e-3, 1, 1e3};
	static const size_t lengths[] = {16, 256, 4096};
	for (size_t a = 0; a < 4; a++)
		for (size_t b = 0; b < 3; b++)
			for (size_t c = 0; c < 3; c++)
				for (int sm = 0; sm < 3; sm++) {
					size_t nz = lengths[c];
					align_volume *v;
					AOK(align_volume_create(&v, 3, 1, nz, ALIGN_F32));
					v->sz = spacing[b];
					for (size_t i = 0; i < 3 * nz; i++)
						((float *)v->data)[i] = 1;
					char t[128];
					snprintf(t, sizeof t, "0 0.25 0.5 1 %.17g\n2 0.25 0.5 1 %.17g\n", alphas[a], alphas[a]);
					align_tf *tf;
					AOK(align_tf_parse(t, strlen(t), &tf, NULL));
					align_render_opts o;
					align_render_opts_default(&o);
					o.sampling = sm;
					o.ert = 0;
					align_frame *f = render_local(v, tf, &o, 1, ALIGN_PART_SLAB, (double[3]){0, 0, 0}, 1, 1);
					/* Samples on planes 0..nz-1, each one slice long; the
					 * transfer function holds its opacity as a float. */
					double A = -expm1(log1p(-(double)(float)alphas[a]) * spacing[b] * (double)nz);
					if (alphas[a] == 1)
						assert_true(f->rgba[3] == 1 && f->rgba[0] == 0.25f);
					assert_true(fabs(f->rgba[3] - A) <= 1e-6);
					assert_true(fabs(f->rgba[0] - 0.25 * A) <= 1e-6);
					assert_true(fabs(f->rgba[2] - 1.0 * A) <= 1e-6);
					align_frame_destroy(f);
					align_tf_destroy(tf);
					align_volume_destroy(v);
				}
	/* 4096 samples on one ray: 64 planes, 64 samples per slice. */
	align_volume *v;
	AOK(align_volume_create(&v, 3, 1, 64, ALIGN_F32));
	for (size_t i = 0; i < 3 * 64; i++)
		((float *)v->data)[i] = 1;
	align_tf *tf = ramp_tf(0, 1, 0.01);
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	o.samples = 64;
	o.ert = 0;
	align_renderer *r;
	AOK(align_renderer_create(&r, v, 1, ALIGN_PART_SLAB, tf, &o));
	align_frame *f;
	AOK(align_frame_create(&f, 1, 1));
	align_frame_stats st;
	AOK(align_renderer_frame(r, &(align_view_angles){0, 0, 0}, 1, f, &st));
	/* Trilinear samples on [0, 63] at steps of 1/64: 63 * 64 + 1 of them. */
	double A = -expm1(log1p(-0.01) * (63 * 64 + 1) / 64.0);
	assert_true(fabs(f->rgba[3] - A) <= 1e-6);
	assert_true(st.render.samples >= 4033);
	align_frame_destroy(f);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Extreme values never put NaN or inf into a frame. */
static void test_extreme_values(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_volume_create(&v, 10, 9, 11, ALIGN_F32));
	float *d = v->data;
	static const float vals[] = {1e-30f, 1e30f, -1e30f, 1e-45f, 1.17e-38f, 0, 3.0e38f, 7};
	uint64_t seed = 3;
	for (size_t i = 0; i < 10 * 9 * 11; i++)
		d[i] = vals[tu_rand(&seed) % 8];
	double lo, hi;
	AOK(align_volume_range(v, &lo, &hi));
	align_tf *ramp, *step;
	AOK(align_tf_ramp(&ramp, lo, hi));
	const char *st = "0 0 0 0 0\n1e-30 0 0 0 0\n1e-30 1 0.5 0 1\n1e30 1 1 1 1\n";
	AOK(align_tf_parse(st, strlen(st), &step, NULL));
	const align_tf *tfs[2] = {ramp, step};
	for (int t = 0; t < 2; t++)
		for (int sm = 0; sm < 3; sm++)
			for (int lit = 0; lit < 2; lit++)
				for (int mode = 0; mode < 2; mode++) {
					align_render_opts o;
					align_render_opts_default(&o);
					o.sampling = sm;
					o.mode = mode;
					o.classify = lit;
					if (lit) {
						o.nlights = 1;
						o.light[0][0] = o.light[0][1] = 1;
					}
					align_frame *f = render_local(v, tfs[t], &o, 2, ALIGN_PART_SLAB,
					                              (double[3]){37, 25, 0}, 18, 18);
					for (size_t i = 0; i < 18 * 18 * 4; i++)
						if (!isfinite(f->rgba[i]) || f->rgba[i] < 0)
							fail_msg("tf %d sampling %d lit %d mode %d: value %g", t, sm, lit,
							         mode, f->rgba[i]);
					align_frame_destroy(f);
				}
	align_tf_destroy(ramp);
	align_tf_destroy(step);
	align_volume_destroy(v);
}

/* Lighting does not depend on the voxels' scale: a volume times 1e-24 or
 * 1e24 under its transfer function scaled alike is lit as the volume is,
 * at a pitch the column march takes and at a steep one (the column
 * march's float gradients once squared past the float range, unlit). */
static void test_lit_scale_invariant(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_phantom(&v, "marschner-lobb", 24, NULL));
	size_t n = 24 * 24 * 24;
	float *orig = malloc(n * sizeof *orig);
	assert_non_null(orig);
	memcpy(orig, v->data, n * sizeof *orig);
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	o.ert = 0;
	o.nlights = 1;
	o.light[0][0] = 0.3, o.light[0][1] = 0.5, o.light[0][2] = 1;
	for (int steep = 0; steep < 2; steep++) {
		double ang[3] = {30, steep ? 70 : 20, 0};
		align_tf *tf;
		AOK(align_tf_ramp(&tf, 0, 1));
		memcpy(v->data, orig, n * sizeof *orig);
		align_frame *ref = render_local(v, tf, &o, 1, ALIGN_PART_SLAB, ang, 48, 48);
		align_tf_destroy(tf);
		for (int e = -24; e <= 24; e += 48) {
			float k = (float)pow(10, e), *d = v->data;
			for (size_t i = 0; i < n; i++)
				d[i] = orig[i] * k;
			AOK(align_tf_ramp(&tf, 0, k));
			align_frame *f = render_local(v, tf, &o, 1, ALIGN_PART_SLAB, ang, 48, 48);
			for (size_t i = 0; i < 48 * 48 * 4; i++)
				if (!(fabsf(f->rgba[i] - ref->rgba[i]) <= 1e-5f))
					fail_msg("pitch %g, voxels times 1e%d: value %zu is %g, not %g", ang[1], e,
					         i, (double)f->rgba[i], (double)ref->rgba[i]);
			align_frame_destroy(f);
			align_tf_destroy(tf);
		}
		align_frame_destroy(ref);
	}
	free(orig);
	align_volume_destroy(v);
}

/* In MIP a +inf voxel is the transfer function's last point, as composite
 * mode takes it: the frame of the volume with the top value there
 * (nearest), and as bright wherever interpolation spreads it (trilinear). */
static void test_mip_infinity(void **state)
{
	(void)state;
	align_volume *v[2];
	for (int k = 0; k < 2; k++) {
		AOK(align_volume_create(&v[k], 16, 16, 16, ALIGN_F32));
		((float *)v[k]->data)[8 + 16 * (8 + 16 * 8)] = k ? INFINITY : 1;
	}
	align_tf *tf;
	AOK(align_tf_ramp(&tf, 0, 1));
	for (int sm = 0; sm <= 2; sm += 2) {
		align_render_opts o;
		align_render_opts_default(&o);
		o.mode = ALIGN_MODE_MIP;
		o.sampling = sm;
		align_frame *f[2];
		for (int k = 0; k < 2; k++)
			f[k] = render_local(v[k], tf, &o, 1, ALIGN_PART_SLAB, (double[3]){0, 0, 0},
			                    16, 16);
		if (sm == ALIGN_SAMPLE_NEAREST)
			assert_int_equal(align_frame_equal(f[0], f[1]), 1);
		float *px = f[1]->rgba + 4 * (8 + 16 * 7); /* pixel (8, 7): voxel y = 8 */
		for (int c = 0; c < 4; c++)
			if (px[c] != 1)
				fail_msg("sampling %d: the +inf voxel's pixel channel %d is %g, not 1", sm,
				         c, px[c]);
		for (int k = 0; k < 2; k++)
			align_frame_destroy(f[k]);
	}
	align_tf_destroy(tf);
	for (int k = 0; k < 2; k++)
		align_volume_destroy(v[k]);
}

/* A renderer keeps its transfer-function table across frames and only
 * retimes it for a new step length: a frame is the same bits whatever
 * frames came before it, after a change of function or options too. */
static void test_frames_independent_of_history(void **state)
{
	(void)state;
	align_volume *v = blobs(16, 12, 16, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 1, 0.2), *tf2 = ramp_tf(0, 2, 0.5);
	/* Steps of different lengths (yaw, pitch), and back to the first. */
	static const double views[][3] = {{10, 0, 0}, {40, 30, 0}, {75, -50, 10}, {10, 0, 0}};
	for (int c = 0; c < 2; c++) {
		align_render_opts o;
		align_render_opts_default(&o);
		o.classify = c ? ALIGN_CLASSIFY_PRE : ALIGN_CLASSIFY_POST;
		o.nlights = 1;
		memcpy(o.light[0], (double[3]){0.3, -0.5, 1}, sizeof o.light[0]);
		align_renderer *r;
		AOK(align_renderer_create(&r, v, 2, ALIGN_PART_SLAB, tf, &o));
		align_frame *f;
		AOK(align_frame_create(&f, 24, 24));
		for (size_t i = 0; i < 4; i++) {
			AOK(align_renderer_frame(r, &(align_view_angles){views[i][0], views[i][1], views[i][2]},
			                         1.0, f, NULL));
			align_frame *g = render_local(v, tf, &o, 2, ALIGN_PART_SLAB, views[i], 24, 24);
			assert_true(align_frame_equal(f, g));
			align_frame_destroy(g);
		}
		AOK(align_renderer_set(r, tf2, NULL));
		AOK(align_renderer_frame(r, &(align_view_angles){40, 30, 0}, 1.0, f, NULL));
		align_frame *g = render_local(v, tf2, &o, 2, ALIGN_PART_SLAB, views[1], 24, 24);
		assert_true(align_frame_equal(f, g));
		align_frame_destroy(g);
		/* Options alone: the table retimed (a step's length), or
		 * rebuilt (the specular power). */
		for (int k = 0; k < 2; k++) {
			if (k)
				o.shininess = 7;
			else
				o.opacity_unit = 3;
			AOK(align_renderer_set(r, NULL, &o));
			AOK(align_renderer_frame(r, &(align_view_angles){40, 30, 0}, 1.0, f, NULL));
			g = render_local(v, tf2, &o, 2, ALIGN_PART_SLAB, views[1], 24, 24);
			assert_true(align_frame_equal(f, g));
			align_frame_destroy(g);
		}
		align_frame_destroy(f);
		align_renderer_destroy(r);
	}
	align_tf_destroy(tf);
	align_tf_destroy(tf2);
	align_volume_destroy(v);
}

/* Each stage runs only when what it depends on changed. */
static void test_only_needed_stages(void **state)
{
	(void)state;
	align_volume *v = blobs(16, 12, 16, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 1, 0.2), *tf2 = ramp_tf(0, 2, 0.2);
	align_render_opts o;
	align_render_opts_default(&o);
	align_renderer *r;
	AOK(align_renderer_create(&r, v, 2, ALIGN_PART_SLAB, tf, &o));
	align_frame *f, *g;
	AOK(align_frame_create(&f, 24, 24));
	AOK(align_frame_create(&g, 24, 24));
	align_frame_stats st;
#define FRAME(y, p, ro, z) AOK(align_renderer_frame(r, &(align_view_angles){y, p, ro}, z, f, &st))
#define RAN(a, re, w) do { assert_int_equal(st.aligned, a); assert_int_equal(st.rendered, re); \
	assert_int_equal(st.warped, w); } while (0)
	FRAME(10, 0, 0, 1);
	RAN(1, 1, 1);
	assert_true(st.shift.bytes_moved > 0);
	memcpy(g->rgba, f->rgba, 24 * 24 * 16);
	FRAME(10, 0, 0, 1);
	RAN(0, 0, 0);
	assert_true(align_frame_equal(f, g));
	FRAME(10, 0, 20, 1);    /* roll: the image turns */
	RAN(0, 0, 1);
	FRAME(10, 0, 20, 1.5);  /* zoom */
	RAN(0, 0, 1);
	FRAME(10, 30, 20, 1.5); /* pitch: rays tilt inside the slices */
	RAN(0, 1, 1);
	assert_int_equal(st.shift.bytes_moved, 0);
	AOK(align_renderer_set(r, tf2, NULL)); /* transfer function */
	FRAME(10, 30, 20, 1.5);
	RAN(0, 1, 1);
	FRAME(11, 30, 20, 1.5); /* yaw: everything */
	RAN(1, 1, 1);
	/* Options needing more pads than the renderer holds are refused. */
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	assert_int_equal(align_renderer_set(r, NULL, &o), ALIGN_ESTATE);
#undef FRAME
#undef RAN
	align_frame_destroy(f);
	align_frame_destroy(g);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_tf_destroy(tf2);
	align_volume_destroy(v);
}

/* Pads follow from what the scene asks for. */
static void test_pads_from_options(void **state)
{
	(void)state;
	align_render_opts o;
	align_render_opts_default(&o);
	assert_int_equal(align_render_pad(&o), 0);
	o.nlights = 1;
	o.light[0][2] = 1;
	assert_int_equal(align_render_pad(&o), 1);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	assert_int_equal(align_render_pad(&o), 3);
	o.mode = ALIGN_MODE_MIP; /* MIP does not shade */
	assert_int_equal(align_render_pad(&o), 2);
	o.light[0][2] = 0;
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	o.light[0][2] = NAN;
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	/* Blinn-Phong's ka, kd, ks in [0, 1] (vtkVolumeProperty's range), the
	 * power in [0, ALIGN_MAX_SHININESS]; the bounds themselves are fine. */
	o.light[0][2] = 1;
	o.mode = ALIGN_MODE_COMPOSITE;
	double *k[4] = {&o.ambient, &o.diffuse, &o.specular, &o.shininess};
	const double top[4] = {1, 1, 1, ALIGN_MAX_SHININESS};
	for (int i = 0; i < 4; i++) {
		double was = *k[i];
		const double bad[] = {-1e-300, nextafter(top[i], INFINITY), 1e200, INFINITY, NAN};
		for (size_t j = 0; j < sizeof bad / sizeof *bad; j++) {
			*k[i] = bad[j];
			assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
		}
		*k[i] = 0;
		assert_int_equal(align_render_pad(&o), 3);
		*k[i] = top[i];
		assert_int_equal(align_render_pad(&o), 3);
		*k[i] = was;
	}
	align_render_opts_default(&o);
	o.ert = 1.5;
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	o.ert = 0.5;
	o.samples = 0;
	assert_int_equal(align_render_pad(&o), ALIGN_EINVAL);
}

/* Early ray termination stops rays, and only changes a frame by what was
 * still to come behind the threshold. */
static void test_early_termination(void **state)
{
	(void)state;
	align_volume *v = blobs(16, 12, 16, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 0.5, 0.85);
	align_render_opts o;
	align_render_opts_default(&o);
	o.ert = 0;
	align_frame *full = render_local(v, tf, &o, 1, ALIGN_PART_SLAB, (double[3]){20, 10, 0}, 24, 24);
	o.ert = 0.9;
	align_renderer *r;
	AOK(align_renderer_create(&r, v, 1, ALIGN_PART_SLAB, tf, &o));
	align_frame *f;
	AOK(align_frame_create(&f, 24, 24));
	align_frame_stats st;
	AOK(align_renderer_frame(r, &(align_view_angles){20, 10, 0}, 1, f, &st));
	assert_true(st.render.terminated > 0);
	for (size_t i = 0; i < 24 * 24 * 4; i++)
		assert_true(fabs(f->rgba[i] - full->rgba[i]) <= 0.1 + 1e-6);
	align_frame_destroy(f);
	align_frame_destroy(full);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Frames f[0] without skipping and f[1] with, w x h, of view va on p
 * nodes, and their stats. */
static void skip_pair(const align_volume *v, const align_tf *tf, align_render_opts o, unsigned p,
                      const align_view_angles *va, size_t w, size_t h, align_frame *f[2],
                      align_frame_stats st[2])
{
	for (int sk = 0; sk < 2; sk++) {
		o.skip_empty = sk;
		align_renderer *r;
		AOK(align_renderer_create(&r, v, p, ALIGN_PART_SLAB, tf, &o));
		AOK(align_frame_create(&f[sk], w, h));
		AOK(align_renderer_frame(r, va, 1, f[sk], &st[sk]));
		align_renderer_destroy(r);
	}
}

/* Skipping empty space changes nothing but the work done. */
static void test_skip_is_invisible(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_phantom(&v, "sphere", 20, NULL));
	align_tf *tf = ramp_tf(100, 255, 0.4);
	for (int sm = 0; sm < 3; sm++)
		for (int lit = 0; lit < 2; lit++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.samples = 2;
			o.classify = lit;
			o.nlights = (unsigned)lit;
			o.light[0][0] = o.light[0][2] = 1;
			align_frame *f[2];
			align_frame_stats st[2];
			skip_pair(v, tf, o, 3, &(align_view_angles){28, 35, 0}, 36, 36, f, st);
			assert_true(align_frame_equal(f[0], f[1]));
			assert_int_equal(st[0].render.skipped, 0);
			/* Every sample inside the volume is taken or skipped, and
			 * about half of each ray lies in front of the sphere (the
			 * tables, 8 rows a block on a 20^3 volume, see a quarter
			 * of it and more). */
			assert_int_equal(st[1].render.samples + st[1].render.skipped,
			                 st[0].render.samples);
			assert_true(st[1].render.skipped > st[0].render.samples / 4);
			align_frame_destroy(f[0]);
			align_frame_destroy(f[1]);
		}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Nearest sampling at the u = 0 face, where a ray's two planes' voxels
 * straddle it: the skip table keeps the cell inside (it once clamped that
 * quad away and skipped live samples).  Smooth hills and spikes in u8,
 * most of them under the ramp, so that the tables skip (the volume is
 * then empty in enough blocks for them to pay). */
static void test_nearest_skip_at_face(void **state)
{
	(void)state;
	static const align_view_angles views[] = {{100, -35, 5}, {120, 20, 0}, {280, -30, 0},
	                                          {-20, 30, 0}, {160, 35, 0}};
	const size_t nx = 13, ny = 37, nz = 11;
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, ALIGN_U8));
	uint64_t s = 7936;
	for (size_t i = 0; i < nx * ny * nz; i++) {
		size_t x = i % nx, y = i / nx % ny, z = i / (nx * ny);
		double f = 0.5 + 0.25 * sin(0.7 * x + 0.3 * z) * cos(0.45 * y);
		if (tu_unit(&s) < 0.06)
			f = tu_unit(&s);
		((uint8_t *)v->data)[i] = (uint8_t)(f * 255);
	}
	align_tf *tf;
	AOK(align_tf_ramp(&tf, 170, 255));
	size_t w, h;
	AOK(align_frame_default_size(v, &w, &h));
	for (unsigned vi = 0; vi < sizeof views / sizeof views[0]; vi++) {
		align_render_opts o;
		align_render_opts_default(&o);
		align_frame *f[2];
		align_frame_stats st[2];
		skip_pair(v, tf, o, 1, &views[vi], w, h, f, st);
		assert_true(st[1].render.skipped > 0);
		if (!align_frame_equal(f[0], f[1]))
			fail_msg("view %u: skipping changed the frame", vi);
		align_frame_destroy(f[0]);
		align_frame_destroy(f[1]);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A volume of type t with hills and random spikes; f32 also NaN, +-inf,
 * -0 and denormals, u16 and i16 their extremes. */
static align_volume *hills(int t, uint64_t seed)
{
	const size_t nx = 17, ny = 23, nz = 13;
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, t));
	for (size_t i = 0; i < nx * ny * nz; i++) {
		size_t x = i % nx, y = i / nx % ny, z = i / (nx * ny);
		double f = 0.5 + 0.4 * sin(0.5 * x + 0.3 * z) * cos(0.4 * y), u = tu_unit(&seed);
		if (u < 0.1)
			f = u * 10;
		switch (t) {
		case ALIGN_U8: ((uint8_t *)v->data)[i] = (uint8_t)(f * 255); break;
		case ALIGN_U16: ((uint16_t *)v->data)[i] = (uint16_t)(u < 0.02 ? 65535 : f * 4000); break;
		case ALIGN_I16: ((int16_t *)v->data)[i] = (int16_t)(u < 0.02 ? -32768 : f * 6000 - 2000); break;
		default: {
			static const float odd[] = {NAN, INFINITY, -INFINITY, -0.0f, 1e-40f};
			((float *)v->data)[i] = u < 0.025 ? odd[(size_t)(u * 200) % 5] : (float)f;
		}
		}
	}
	return v;
}

/* The column march is built for several instruction sets (render_march.c,
 * chosen by render_batch.c) and a processor runs the best it has: each
 * gives the same frames, bit for bit, and the same counts, as the baseline
 * -- or machines of one ring would render different frames. */
static void test_isa_same_bits(void **state)
{
	(void)state;
#if defined(__x86_64__) && defined(__GNUC__)
	if (__builtin_cpu_supports("avx2")) /* the build must have its march */
		assert_true(align__isa_has(ALIGN__ISA_AVX2));
#endif
	/* align_render_isa() names the build that runs: the best, or the one
	 * forced. */
	static const char *const names[ALIGN__ISA_N] = {"baseline", "avx2", "avx512"};
	int best = ALIGN__ISA_N - 1;
	while (best > 0 && !align__isa_has(best))
		best--;
	assert_string_equal(align_render_isa(), names[best]);
	for (int isa = 0; isa < ALIGN__ISA_N; isa++)
		if (align__isa_has(isa)) {
			align__isa_force(isa);
			assert_string_equal(align_render_isa(), names[isa]);
		}
	align__isa_force(-1);
	assert_string_equal(align_render_isa(), names[best]);
	if (!align__isa_has(ALIGN__ISA_AVX2))
		skip(); /* only the baseline here: nothing to compare */
	static const int types[] = {ALIGN_U8, ALIGN_U16, ALIGN_I16, ALIGN_F32};
	static const align_view_angles views[] = {{33, 20, 10}, {200, -35, 0}, {-70, 10, 3}};
	int compared = 0;
	for (size_t ti = 0; ti < 4; ti++) {
		align_volume *v = hills(types[ti], 11 + ti);
		double lo, hi;
		AOK(align_volume_range(v, &lo, &hi));
		align_tf *tf = ramp_tf(lo + 0.2 * (hi - lo), hi, 0.5);
		for (int c = 0; c < 12; c++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = c % 3;
			o.samples = 1 + (unsigned)(c / 3) % 2;
			o.classify = c / 6 % 2;
			o.nlights = (unsigned)c % 3;
			o.light[0][0] = o.light[0][2] = 1, o.light[1][1] = -1;
			if (c == 4)
				o.mode = ALIGN_MODE_MIP, o.nlights = 0;
			if (c == 7)
				o.crop = 1, memcpy(o.crop_box, (double[6]){2, 13, 1, 19, 3, 10}, 6 * sizeof(double));
			const align_view_angles *va = &views[(size_t)c % 3];
			align_frame *f[ALIGN__ISA_N];
			align_frame_stats st[ALIGN__ISA_N];
			for (int isa = 0; isa < ALIGN__ISA_N; isa++) {
				f[isa] = NULL;
				if (!align__isa_has(isa))
					continue;
				align__isa_force(isa);
				align_renderer *r;
				AOK(align_renderer_create(&r, v, 2, ALIGN_PART_SLAB, tf, &o));
				AOK(align_frame_create(&f[isa], 29, 31));
				AOK(align_renderer_frame(r, va, 1, f[isa], &st[isa]));
				align_renderer_destroy(r);
				if (isa == ALIGN__ISA_BASE)
					continue;
				if (!align_frame_equal(f[isa], f[0]))
					fail_msg("type %d case %d: instruction set %d differs from baseline",
					         types[ti], c, isa);
				assert_int_equal(st[isa].render.samples, st[0].render.samples);
				assert_int_equal(st[isa].render.skipped, st[0].render.skipped);
				assert_int_equal(st[isa].render.terminated, st[0].render.terminated);
				compared++;
			}
			align__isa_force(-1);
			assert_true(st[0].render.samples > 0);
			for (int isa = 0; isa < ALIGN__ISA_N; isa++)
				align_frame_destroy(f[isa]);
		}
		align_tf_destroy(tf);
		align_volume_destroy(v);
	}
	assert_true(compared >= 48);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_against_direct),
		cmocka_unit_test(test_lit_against_direct),
		cmocka_unit_test(test_mip_exact),
		cmocka_unit_test(test_frames_independent_of_nodes),
		cmocka_unit_test(test_threads_invisible),
		cmocka_unit_test(test_seam),
		cmocka_unit_test(test_compositing_stable),
		cmocka_unit_test(test_extreme_values),
		cmocka_unit_test(test_lit_scale_invariant),
		cmocka_unit_test(test_mip_infinity),
		cmocka_unit_test(test_only_needed_stages),
		cmocka_unit_test(test_frames_independent_of_history),
		cmocka_unit_test(test_pads_from_options),
		cmocka_unit_test(test_early_termination),
		cmocka_unit_test(test_skip_is_invisible),
		cmocka_unit_test(test_nearest_skip_at_face),
		cmocka_unit_test(test_isa_same_bits),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
