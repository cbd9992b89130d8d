/*
 * The warp against its definition: every pixel is the bilinear
 * interpolation of the base rays (transparent outside the base image) at
 * an affine function of the pixel.  The map is read from the warp itself,
 * through a base image whose rays hold their own coordinates, so this
 * checks the interpolation and the clipping of every row, not the
 * geometry (test_render.c checks that against a direct renderer).
 */
#include <math.h>
#include "testutil.h"

/* Bilinear at (a, b) in double, rays outside transparent. */
static void reference(const align_base *b, double a, double bb, double o[4])
{
	long nu = (long)b->g.nu, nv = (long)b->g.nv;
	double fa = floor(a), fb = floor(bb);
	for (int k = 0; k < 4; k++)
		o[k] = 0;
	if (!(a > -1 && bb > -1 && a < nu && bb < nv))
		return;
	for (int dx = 0; dx < 2; dx++)
		for (int dy = 0; dy < 2; dy++) {
			long ia = (long)fa + dx, ib = (long)fb + dy;
			double w = (dx ? a - fa : 1 - (a - fa)) * (dy ? bb - fb : 1 - (bb - fb));
			if (ia < 0 || ib < 0 || ia >= nu || ib >= nv)
				continue;
			for (int k = 0; k < 4; k++)
				o[k] += w * b->rgba[4 * (ia * nv + ib) + k];
		}
}

/* Least squares x = c0 + c1 i + c2 j over n samples (Cramer's rule); 0
 * when the samples do not span two dimensions. */
static int fit(double (*s)[3], size_t n, double c[3])
{
	double m[3][3] = {{0}}, r[3] = {0};
	for (size_t k = 0; k < n; k++) {
		double v[3] = {1, s[k][0], s[k][1]};
		for (int p = 0; p < 3; p++) {
			r[p] += v[p] * s[k][2];
			for (int q = 0; q < 3; q++)
				m[p][q] += v[p] * v[q];
		}
	}
#define DET(A) (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - \
                A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) + \
                A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))
	double d = DET(m);
	if (!(fabs(d) > 1e-9 * m[1][1] * m[2][2]))
		return 0;
	for (int p = 0; p < 3; p++) {
		double t[3][3];
		memcpy(t, m, sizeof t);
		for (int q = 0; q < 3; q++)
			t[q][p] = r[q];
		c[p] = DET(t) / d;
	}
#undef DET
	return 1;
}

/* Whether the case could be checked: some pixels must see four rays. */
static int check(const align_volume *v, const align_view_angles *view, double zoom,
                  size_t w, size_t h, uint64_t *seed)
{
	align_base_geom g;
	AOK(align_base_geometry(v, view, &g));
	align_base *b;
	AOK(align_base_create(&b, &g));
	align_frame *f;
	AOK(align_frame_create(&f, w, h));
	/* The probe: ray (a, b) holds (a + 1, b + 1, 1, 1). */
	for (size_t a = 0; a < g.nu; a++)
		for (size_t k = 0; k < g.nv; k++) {
			float *r = b->rgba + 4 * (a * g.nv + k);
			r[0] = (float)a + 1, r[1] = (float)k + 1, r[2] = r[3] = 1;
		}
	AOK(align_warp(b, view, zoom, f));
	/* Pixels with every weight on a ray: there the warp is the map. */
	double (*sa)[3] = malloc(w * h * sizeof *sa), (*sb)[3] = malloc(w * h * sizeof *sb);
	size_t n = 0;
	for (size_t j = 0; j < h; j++)
		for (size_t i = 0; i < w; i++) {
			const float *p = f->rgba + 4 * (j * w + i);
			if (fabsf(p[3] - 1) > 1e-5f)
				continue;
			sa[n][0] = sb[n][0] = (double)i, sa[n][1] = sb[n][1] = (double)j;
			sa[n][2] = p[0] - 1.0, sb[n][2] = p[1] - 1.0;
			n++;
		}
	double ca[3] = {0, 0, 0}, cb[3] = {0, 0, 0};
	int checked = fit(sa, n, ca) && fit(sb, n, cb);
	if (checked) {
		for (size_t k = 0; k < n; k++) /* affine indeed */
			assert_true(fabs(ca[0] + ca[1] * sa[k][0] + ca[2] * sa[k][1] - sa[k][2]) < 1e-3 &&
			            fabs(cb[0] + cb[1] * sb[k][0] + cb[2] * sb[k][1] - sb[k][2]) < 1e-3);
		/* Any base image: the definition at that map, everywhere. */
		for (size_t k = 0; k < g.nu * g.nv * 4; k++)
			b->rgba[k] = (float)tu_unit(seed);
		AOK(align_warp(b, view, zoom, f));
		double worst = 0;
		for (size_t j = 0; j < h; j++)
			for (size_t i = 0; i < w; i++) {
				double o[4];
				reference(b, ca[0] + ca[1] * i + ca[2] * j, cb[0] + cb[1] * i + cb[2] * j, o);
				for (int c = 0; c < 4; c++)
					worst = fmax(worst, fabs(o[c] - f->rgba[4 * (j * w + i) + c]));
			}
		if (worst > 1e-3)
			fail_msg("view (%g, %g, %g) zoom %g, %zu x %zu: off by %g", view->yaw,
			         view->pitch, view->roll, zoom, w, h, worst);
	}
	free(sa);
	free(sb);
	align_frame_destroy(f);
	align_base_destroy(b);
	return checked;
}

static void test_warp_definition(void **state)
{
	(void)state;
	static const align_view_angles views[] = {
		{0, 0, 0}, {17, 0, 0}, {45, 30, 0}, {100, -40, 30}, {260, 80, 200},
		{300, -90, 90}, {200, 10, -45}, {359.5, 60, 12},
	};
	static const double zooms[] = {0.37, 1, 2.9, 13};
	static const size_t sizes[][2] = {{64, 48}, {37, 37}, {5, 40}, {90, 3}};
	uint64_t seed = 11;
	size_t checked = 0, cases = 0;
	align_volume *v[2];
	AOK(align_volume_create(&v[0], 9, 7, 5, ALIGN_U8));
	AOK(align_volume_create(&v[1], 20, 12, 17, ALIGN_U8));
	v[1]->sx = 1, v[1]->sy = 1.5, v[1]->sz = 0.8;
	for (int k = 0; k < 2; k++)
		for (size_t i = 0; i < sizeof views / sizeof views[0]; i++)
			for (size_t z = 0; z < sizeof zooms / sizeof zooms[0]; z++) {
				size_t s = (i + z + (size_t)k) % 4;
				checked += (size_t)check(v[k], &views[i], zooms[z], sizes[s][0], sizes[s][1],
				                         &seed);
				cases++;
			}
	assert_true(checked > cases * 3 / 4);
	align_volume_destroy(v[0]);
	align_volume_destroy(v[1]);
}

/* Far too small or too large a zoom: rows clip to nothing or to all. */
static void test_warp_extremes(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_volume_create(&v, 9, 7, 5, ALIGN_U8));
	align_view_angles view = {30, 20, 10};
	align_base_geom g;
	AOK(align_base_geometry(v, &view, &g));
	align_base *b;
	AOK(align_base_create(&b, &g));
	for (size_t k = 0; k < g.nu * g.nv * 4; k++)
		b->rgba[k] = 0.5f;
	align_frame *f;
	AOK(align_frame_create(&f, 33, 17));
	static const double zooms[] = {1e-300, 1e-6, 1e6, 1e300};
	for (size_t z = 0; z < sizeof zooms / sizeof zooms[0]; z++) {
		AOK(align_warp(b, &view, zooms[z], f));
		for (size_t k = 0; k < 33 * 17 * 4; k++)
			assert_true(f->rgba[k] >= 0 && f->rgba[k] <= 0.5f + 1e-6f);
	}
	/* Zoomed in on the centre, every pixel sees the base. */
	assert_true(fabsf(f->rgba[0] - 0.5f) < 1e-6f);
	align_frame_destroy(f);
	align_base_destroy(b);
	align_volume_destroy(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_warp_definition),
		cmocka_unit_test(test_warp_extremes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
