/*
 * Frames mean what they mean in VTK and ParaView (section 3 of the design
 * conventions, DESIGN.md, shared with the project): the camera sits along
 * e and looks at the centre with right r and up u, and a transfer
 * function's opacity a is that of one opacity unit of material.  The expected pictures are drawn by hand below, not computed
 * by anything the library shares.
 */
#include <math.h>
#include <stdlib.h>
#include "testutil.h"

/* The chiral phantom at n = 32, in cells of 4 voxels: 255 (the F) green,
 * 128 (the block) red, both opaque at once; nearest sampling, so every
 * pixel inside a cell is that cell's colour exactly. */
#define N 32
#define CELL 4
static const char chiral_tf[] = "0 0 0 0 0\n100 0 0 0 0\n100 1 0 0 1\n200 1 0 0 1\n"
                                "200 0 1 0 1\n255 0 1 0 1\n";

/*
 * What each view shows, cell by cell, row 0 at the top: G the F, R the
 * block, . nothing.  Derived from the design conventions' camera with W = H = 32, where
 * pixel (i, j) looks at c + (i - 15.5) r + (15.5 - j) u, c = (15.5, 15.5,
 * 15.5), so a pixel's cell is one world cell:
 *   yaw 0:   r = +x, u = +y, camera on +z: the F in front of the block.
 *   yaw 180: r = -x, u = +y, camera on -z: the block in front, the F seen
 *            from behind (mirrored: its bars point left).
 *   yaw 90:  r = -z, u = +y, camera on +x: both edge on, the F (z cell 6)
 *            on the left.  yaw 270: r = +z, the F on the right.
 *   pitch 90:  r = +x, u = -z, camera on +y: the F's top bar at the bottom.
 *   pitch -90: r = +x, u = +z, camera on -y: the top bar at the top.
 */
static const struct {
	double yaw, pitch;
	const char *rows[8];
} views[] = {
	{0, 0, {"........", "....RRR.", "..GGGGR.", "..G.RRR.", "..GGGRR.", "..G.RRR.",
	        "....RRR.", "........"}},
	{180, 0, {"........", ".RRR....", ".RRRGG..", ".RRR.G..", ".RRRGG..", ".RRR.G..",
	          ".RRR....", "........"}},
	{90, 0, {"........", "......R.", ".G....R.", ".G....R.", ".G....R.", ".G....R.",
	         "......R.", "........"}},
	{270, 0, {"........", ".R......", ".R....G.", ".R....G.", ".R....G.", ".R....G.",
	          ".R......", "........"}},
	{0, 90, {"........", "....RRR.", "........", "........", "........", "........",
	         "..GGGG..", "........"}},
	{0, -90, {"........", "..GGGG..", "........", "........", "........", "........",
	          "....RRR.", "........"}},
	/* The same views by other angles: yaw -180 and 540 are 180. */
	{-180, 0, {"........", ".RRR....", ".RRRGG..", ".RRR.G..", ".RRRGG..", ".RRR.G..",
	           ".RRR....", "........"}},
	{-90, 0, {"........", ".R......", ".R....G.", ".R....G.", ".R....G.", ".R....G.",
	          ".R......", "........"}},
};

static align_frame *render(const align_volume *v, const align_tf *tf, const align_render_opts *o,
                           unsigned nodes, int part, double yaw, double pitch, size_t w, size_t h)
{
	align_renderer *r;
	AOK(align_renderer_create(&r, v, nodes, part, tf, o));
	align_frame *f;
	AOK(align_frame_create(&f, w, h));
	AOK(align_renderer_frame(r, &(align_view_angles){yaw, pitch, 0}, 1, f, NULL));
	align_renderer_destroy(r);
	return f;
}

static void expect_cell(const align_frame *f, size_t I, size_t J, char what, size_t view)
{
	float want[4] = {0, 0, 0, 0};
	if (what == 'G')
		want[1] = want[3] = 1;
	else if (what == 'R')
		want[0] = want[3] = 1;
	/* All sixteen pixels of the cell. */
	for (size_t j = J * CELL; j < (J + 1) * CELL; j++)
		for (size_t i = I * CELL; i < (I + 1) * CELL; i++) {
			const float *p = f->rgba + 4 * (j * f->w + i);
			for (int k = 0; k < 4; k++)
				if (!(fabsf(p[k] - want[k]) <= 1e-6f))
					fail_msg("view %zu (yaw %g pitch %g): pixel (%zu, %zu) is (%g %g %g %g), "
					         "cell (%zu, %zu) should be %c",
					         view, views[view].yaw, views[view].pitch, i, j, (double)p[0],
					         (double)p[1], (double)p[2], (double)p[3], I, J, what);
		}
}

static void test_chiral_views(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	AOK(align_phantom(&v, "chiral", N, NULL));
	AOK(align_tf_parse(chiral_tf, strlen(chiral_tf), &tf, NULL));
	align_render_opts o;
	align_render_opts_default(&o);
	for (size_t k = 0; k < sizeof views / sizeof views[0]; k++) {
		align_frame *ref = render(v, tf, &o, 1, ALIGN_PART_SLAB, views[k].yaw, views[k].pitch,
		                          N, N);
		for (size_t J = 0; J < 8; J++)
			for (size_t I = 0; I < 8; I++)
				expect_cell(ref, I, J, views[k].rows[J][I], k);
		/* The frame does not depend on how the volume is split. */
		for (unsigned p = 2; p <= 5; p++)
			for (int part = 0; part < 2; part++) {
				align_frame *f = render(v, tf, &o, p, part, views[k].yaw, views[k].pitch, N, N);
				if (!align_frame_equal(f, ref))
					fail_msg("view %zu: %u nodes (partition %d) differ from 1", k, p, part);
				align_frame_destroy(f);
			}
		align_frame_destroy(ref);
	}
	/* MIP ignores the order: the front and back views are mirror images. */
	o.mode = ALIGN_MODE_MIP;
	align_frame *a = render(v, tf, &o, 3, ALIGN_PART_SLAB, 0, 0, N, N);
	align_frame *b = render(v, tf, &o, 3, ALIGN_PART_SLAB, 180, 0, N, N);
	for (size_t j = 0; j < N; j++)
		for (size_t i = 0; i < N; i++)
			for (int c = 0; c < 4; c++)
				assert_true(a->rgba[4 * (j * N + i) + c] == b->rgba[4 * (j * N + N - 1 - i) + c]);
	align_frame_destroy(a);
	align_frame_destroy(b);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/*
 * Opacity as VTK means it: a cube of uniform material, a ray through its
 * centre in any direction.  The samples lie on the n slices of the
 * marching axis (the one the ray runs along fastest), 1 / max|d_a| world
 * units apart, so they stand for T = n / max|d_a| of material, which lets
 * (1 - a)^(T / L) through for opacity a per unit L.
 */
static void test_uniform_opacity(void **state)
{
	(void)state;
	static const double angles[][2] = {{0, 0},    {30, 20},  {45, 0},  {100, -35}, {200, 60},
	                                   {315, 89}, {10, 90},  {-60, -90}, {135, 45}};
	static const double alphas[] = {0.01, 0.3, 0.9, 1};
	static const double units[] = {1, 2.5, 0.1};
	const size_t n = 33;
	align_volume *v;
	AOK(align_volume_create(&v, n, n, n, ALIGN_U8));
	memset(v->data, 200, n * n * n);
	for (size_t ai = 0; ai < sizeof alphas / sizeof alphas[0]; ai++)
		for (size_t ui = 0; ui < 3; ui++)
			for (int sm = 0; sm < 3; sm++) {
				char t[96];
				snprintf(t, sizeof t, "0 0.5 0.25 1 %.17g\n255 0.5 0.25 1 %.17g\n", alphas[ai],
				         alphas[ai]);
				align_tf *tf;
				AOK(align_tf_parse(t, strlen(t), &tf, NULL));
				align_render_opts o;
				align_render_opts_default(&o);
				o.ert = 0;
				o.sampling = sm;
				o.opacity_unit = units[ui];
				for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++) {
					double th = angles[k][0] * M_PI / 180, ph = angles[k][1] * M_PI / 180;
					double d[3] = {fabs(sin(th) * cos(ph)), fabs(sin(ph)), fabs(cos(th) * cos(ph))};
					double dm = fmax(d[0], fmax(d[1], d[2]));
					double T = (double)n / dm;
					double a = (double)(float)alphas[ai];
					double want = a < 1 ? -expm1(log1p(-a) * T / units[ui]) : 1;
					align_frame *f = render(v, tf, &o, 2, ALIGN_PART_SLAB, angles[k][0],
					                        angles[k][1], 1, 1);
					if (!(fabs(f->rgba[3] - want) <= 1e-6) ||
					    !(fabs(f->rgba[1] - 0.25 * want) <= 1e-6))
						fail_msg("a %g unit %g sampling %d yaw %g pitch %g: alpha %.9g, want %.9g "
						         "(T = %g)", alphas[ai], units[ui], sm, angles[k][0],
						         angles[k][1], (double)f->rgba[3], want, T);
					align_frame_destroy(f);
				}
				align_tf_destroy(tf);
			}
	align_volume_destroy(v);
}

/*
 * Values the transfer function makes transparent stay transparent, and an
 * opacity of 1 is 1, wherever the function's points fall among the
 * renderer's table bins (whole numbers over a u8 range, and over a 12-bit
 * CT's): a volume of 10s under "10 -> 0, 11 -> 1" shows nothing, nor one
 * of 2000s under "2000 -> 0, 2001 -> 0.5" up to 4095, one of 200s under a step
 * from 0 at 199 to 1 at 200 is opaque at its first sample.  Exactly so
 * for every sampling: an interpolated sample of equal voxels is their
 * value exactly (the filter lerps, a + f (b - a), where weights adding up
 * to 1 only nearly put it just below a step there).
 */
static void test_tf_points_exact(void **state)
{
	(void)state;
	static const char clear[] = "0 0 0 0 0\n10 1 1 1 0\n11 1 1 1 1\n255 1 1 1 1\n";
	static const char step[] = "0 0 0 0 0\n199 1 1 1 0\n200 1 0.5 1 1\n255 1 1 1 1\n";
	/* A 12-bit CT's function, whole numbers over more than 1024. */
	static const char ct[] = "0 0 0 0 0\n2000 0 0 0 0\n2001 1 1 1 0.5\n4095 1 1 1 0.5\n";
	const size_t n = 16;
	for (int t = 0; t < 3; t++) {
		align_volume *v;
		AOK(align_volume_create(&v, n, n, n, t == 2 ? ALIGN_U16 : ALIGN_U8));
		if (t == 2)
			for (size_t i = 0; i < n * n * n; i++)
				((uint16_t *)v->data)[i] = 2000;
		else
			memset(v->data, t ? 200 : 10, n * n * n);
		align_tf *tf;
		const char *text = t == 2 ? ct : t ? step : clear;
		AOK(align_tf_parse(text, strlen(text), &tf, NULL));
		for (int sm = 0; sm < 3; sm++)
			for (int pre = 0; pre < 2; pre++) {
				align_render_opts o;
				align_render_opts_default(&o);
				o.sampling = sm;
				o.classify = pre;
				o.ert = 0;
				align_frame *f = render(v, tf, &o, 2, ALIGN_PART_SLAB, 30, 20, 1, 1);
				/* Interpolation of equal voxels is exact (lerps). */
				double tol = 0;
				if (t != 1 && !(f->rgba[0] <= tol && f->rgba[3] <= tol))
					fail_msg("sampling %d pre %d: a transparent value shows (alpha %g)", sm,
					         pre, (double)f->rgba[3]);
				if (t == 1 && !(f->rgba[3] >= 1 - tol && fabsf(f->rgba[1] - 0.5f) <= tol))
					fail_msg("sampling %d pre %d: opacity 1 gives alpha %.9g, green %.9g", sm,
					         pre, (double)f->rgba[3], (double)f->rgba[1]);
				align_frame_destroy(f);
			}
		align_tf_destroy(tf);
		align_volume_destroy(v);
	}
}

static int cmp_float(const void *a, const void *b)
{
	float x = *(const float *)a, y = *(const float *)b;
	return (x > y) - (x < y);
}

/*
 * Lighting without sparkle: a volume that is flat but for noise far below
 * anything its transfer function shows, seen where every ray crosses it.
 * The noise's gradients point anywhere; shaded whole they would light and
 * darken single pixels.  No pixel may differ from the median of its 3x3
 * neighbourhood by more than 0.1 in any channel.  (At the same settings the
 * lit tests against the direct renderer check that real surfaces are still
 * shaded whole.)
 */
static void test_flat_regions_unlit(void **state)
{
	(void)state;
	const size_t n = 40, w = 20;
	align_volume *v;
	AOK(align_volume_create(&v, n, n, n, ALIGN_F32));
	float *d = v->data;
	uint64_t seed = 11;
	for (size_t i = 0; i < n * n * n; i++)
		d[i] = (float)(0.7 + 1e-3 * (tu_unit(&seed) - 0.5));
	static const char tft[] = "0 0 0 0 0\n0.2 0 0 0 0\n0.5 1 0.8 0.6 0.6\n1 1 0.8 0.6 0.6\n";
	align_tf *tf;
	AOK(align_tf_parse(tft, strlen(tft), &tf, NULL));
	static const double angles[][2] = {{0, 0}, {30, 20}, {120, -40}, {250, 70}};
	for (int sm = 0; sm < 3; sm++)
		for (size_t k = 0; k < 4; k++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.samples = 2;
			o.nlights = 1;
			o.light[0][0] = 0.3, o.light[0][1] = 0.3, o.light[0][2] = 1;
			align_frame *f = render(v, tf, &o, 2, ALIGN_PART_SLAB, angles[k][0], angles[k][1], w, w);
			double worst = 0;
			for (size_t j = 1; j + 1 < w; j++)
				for (size_t i = 1; i + 1 < w; i++)
					for (int ch = 0; ch < 4; ch++) {
						float nb[9];
						for (int q = 0; q < 9; q++)
							nb[q] = f->rgba[4 * ((j + q / 3 - 1) * w + i + q % 3 - 1) + ch];
						qsort(nb, 9, sizeof nb[0], cmp_float);
						double dev = fabs(f->rgba[4 * (j * w + i) + ch] - nb[4]);
						worst = dev > worst ? dev : worst;
					}
			if (!(worst <= 0.1))
				fail_msg("sampling %d yaw %g pitch %g: a pixel %.3f from its 3x3 median", sm,
				         angles[k][0], angles[k][1], worst);
			align_frame_destroy(f);
		}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_chiral_views),
		cmocka_unit_test(test_uniform_opacity),
		cmocka_unit_test(test_flat_regions_unlit),
		cmocka_unit_test(test_tf_points_exact),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
