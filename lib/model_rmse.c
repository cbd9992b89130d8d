/*
 * Non-destructiveness, shown (align/model.h): the classic resampling
 * three-pass shear rotation against the alignment, both applied
 * incrementally and compared with the original transformed once.
 *
 * The resampler is the textbook one, deliberately: each pass shifts every
 * row by a fractional offset with linear interpolation.  Its blur is what
 * makes incremental use impossible, which is the paper's point; a better
 * filter would blur less but never zero.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "model_int.h"

int align_model_test_volume(float *v, size_t n)
{
	/* Centres within 0.22 n of the y axis and sigma <= 0.07 n: the blobs
	 * are below 1e-3 where rotation clips (radius 0.5 n). */
	static const double blob[][5] = { /* x, y, z (offset / n), sigma / n, amp */
		{0.00, 0.00, 0.00, 0.07, 0.6},    {0.15, -0.10, 0.08, 0.05, 1.0},
		{-0.12, 0.12, 0.14, 0.04, 0.8},   {-0.05, -0.20, -0.16, 0.06, 0.7},
		{0.10, 0.18, -0.15, 0.03, 0.9},   {-0.18, 0.05, -0.04, 0.035, 0.5},
	};
	if (!v || n == 0)
		return ALIGN_EINVAL;
	double c = ((double)n - 1) / 2, N = (double)n;
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < n; y++)
			for (size_t x = 0; x < n; x++) {
				double s = 0;
				for (size_t b = 0; b < sizeof blob / sizeof blob[0]; b++) {
					double dx = ((double)x - c) / N - blob[b][0];
					double dy = ((double)y - c) / N - blob[b][1];
					double dz = ((double)z - c) / N - blob[b][2];
					double sg = blob[b][3];
					s += blob[b][4] * exp(-(dx * dx + dy * dy + dz * dz) / (2 * sg * sg));
				}
				v[x + n * (y + n * z)] = (float)s;
			}
	return 0;
}

/* out[i] = in[i + t] along one row (len samples, stride apart), linearly
 * interpolated, 0 outside; an integer t copies exactly. */
static void shift_row(const float *in, float *out, size_t len, size_t stride,
                      double t)
{
	double fl = floor(t);
	float w = (float)(t - fl);
	long base = (long)fl, L = (long)len;
	for (long i = 0; i < L; i++) {
		long j = i + base;
		float a = j >= 0 && j < L ? in[(size_t)j * stride] : 0.0f;
		if (w != 0.0f) {
			float b = j + 1 >= 0 && j + 1 < L ? in[(size_t)(j + 1) * stride] : 0.0f;
			a = (1.0f - w) * a + w * b;
		}
		out[(size_t)i * stride] = a;
	}
}

/* dst(x, z) = src(x, z + a (x - c)) for every y: a z-shear. */
static void shear_z(const float *src, float *dst, size_t n, size_t ny, double a)
{
	double c = ((double)n - 1) / 2;
	for (size_t y = 0; y < ny; y++)
		for (size_t x = 0; x < n; x++)
			shift_row(src + x + n * y, dst + x + n * y, n, n * ny,
			          a * ((double)x - c));
}

/* dst(x, z) = src(x + b (z - c), z) for every y: an x-shear. */
static void shear_x(const float *src, float *dst, size_t n, size_t ny, double b)
{
	double c = ((double)n - 1) / 2;
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < ny; y++) {
			size_t o = n * (y + ny * z);
			shift_row(src + o, dst + o, n, 1, b * ((double)z - c));
		}
}

/* dst(p) = src(R(90 m) p), exactly: R(90) maps (x', z') to (z', n-1-x'). */
static void quarter(const float *src, float *dst, size_t n, size_t ny, int m)
{
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < ny; y++)
			for (size_t x = 0; x < n; x++) {
				size_t xs = x, zs = z;
				switch (m) {
				case 1: xs = z; zs = n - 1 - x; break;
				case 2: xs = n - 1 - x; zs = n - 1 - z; break;
				case 3: xs = n - 1 - z; zs = x; break;
				default: break;
				}
				dst[x + n * (y + ny * z)] = src[xs + n * (y + ny * zs)];
			}
}

int align_model_rotate3(const float *src, float *dst, size_t n, size_t ny,
                        double deg)
{
	if (!src || !dst || n == 0 || ny == 0)
		return ALIGN_EINVAL;
	if (!isfinite(deg))
		return ALIGN_EANGLE;
	size_t plane, count;
	if (align__mul(n, ny, &plane) || align__mul(plane, n, &count) ||
	    count > SIZE_MAX / sizeof(float))
		return ALIGN_EOVERFLOW;
	double r = remainder(deg, 90.0);
	double q = fmod((deg - r) / 90.0, 4.0);
	int m = ((int)lround(q) % 4 + 4) % 4;
	if (r == 0) {
		quarter(src, dst, n, ny, m);
		return 0;
	}
	float *t1 = malloc(count * sizeof *t1), *t2 = malloc(count * sizeof *t2);
	if (!t1 || !t2) {
		free(t1);
		free(t2);
		return ALIGN_ENOMEM;
	}
	/* R(deg) = R(90 m) R(r) and R(r) = Sz(a) Sx(b) Sz(a): pulling through
	 * the factors left to right gives the passes in this order. */
	double t = r * (M_PI / 180.0), a = -tan(t / 2), b = sin(t);
	quarter(src, t1, n, ny, m);
	shear_z(t1, t2, n, ny, a);
	shear_x(t2, t1, n, ny, b);
	shear_z(t1, dst, n, ny, a);
	free(t1);
	free(t2);
	return 0;
}

static double rms_diff(const float *a, const float *b, size_t count)
{
	double s = 0;
	for (size_t i = 0; i < count; i++) {
		double d = (double)a[i] - (double)b[i];
		s += d * d;
	}
	return sqrt(s / (double)count);
}

static int shear_half(const float *vol, size_t n, double step, size_t steps,
                      double *rmse)
{
	size_t count = n * n * n;
	float *cur = malloc(count * sizeof *cur), *next = malloc(count * sizeof *next);
	float *ref = malloc(count * sizeof *ref);
	int rc = cur && next && ref ? 0 : ALIGN_ENOMEM;
	if (rc == 0)
		memcpy(cur, vol, count * sizeof *cur);
	for (size_t i = 0; i < steps && rc == 0; i++) {
		rc = align_model_rotate3(cur, next, n, n, step);
		if (rc == 0)
			rc = align_model_rotate3(vol, ref, n, n, (double)(i + 1) * step);
		float *sw = cur;
		cur = next;
		next = sw;
		if (rc == 0)
			rmse[i] = rms_diff(cur, ref, count);
	}
	free(cur);
	free(next);
	free(ref);
	return rc;
}

/* RMS difference over the owned cells of two dvols on one layout. */
static double dvol_diff(const align_dvol *a, const align_dvol *b,
                        const align_layout *l)
{
	size_t n = align_layout_side(l), ny = align_layout_desc_of(l)->ny;
	unsigned P = align_layout_desc_of(l)->nodes;
	double s = 0;
	uint64_t count = 0;
	for (unsigned q = 0; q < P; q++) {
		const align_slab *sa = align_dvol_slab_c(a, q), *sb = align_dvol_slab_c(b, q);
		for (size_t h = 0; h < align_slab_held(sa); h++) {
			size_t slot = align_slab_held_slot(sa, h);
			if (!align_slab_is_owned(sa, slot))
				continue;
			for (size_t k = 0; k < n; k++) {
				const float *ca = align_slab_cell(sa, slot, k);
				const float *cb = align_slab_cell(sb, slot, k);
				for (size_t y = 0; y < ny; y++) {
					double d = (double)ca[y] - (double)cb[y];
					s += d * d;
				}
				count += ny;
			}
		}
	}
	return count ? sqrt(s / (double)count) : 0;
}

static int align_half(const float *vol, size_t n, unsigned nodes, double step,
                      size_t steps, double *rmse)
{
	align_layout_desc desc = {n, n, n, sizeof(float), nodes, ALIGN_PART_SLAB, 0};
	align_layout *l = NULL;
	align_dvol *inc = NULL, *ref = NULL;
	size_t bytes = n * n * n * sizeof(float);
	int rc = align_layout_create(&l, &desc);
	if (rc == 0)
		rc = align_dvol_create(&inc, l);
	if (rc == 0)
		rc = align_dvol_create(&ref, l);
	if (rc == 0)
		rc = align_dvol_load(inc, vol, bytes);
	for (size_t i = 0; i < steps && rc == 0; i++) {
		double to = (double)(i + 1) * step;
		rc = align_dvol_align(inc, to, 0, NULL);
		if (rc == 0)
			rc = align_dvol_load(ref, vol, bytes);
		if (rc == 0)
			rc = align_dvol_align(ref, to, 0, NULL);
		if (rc == 0)
			rmse[i] = dvol_diff(inc, ref, l);
	}
	align_dvol_destroy(inc);
	align_dvol_destroy(ref);
	align_layout_destroy(l);
	return rc;
}

int align_model_nondestructive(size_t n, unsigned nodes, double step_deg,
                               size_t steps, double *rmse_shear,
                               double *rmse_align)
{
	if ((!rmse_shear && !rmse_align) || steps == 0 || steps > 100000)
		return ALIGN_EINVAL;
	if (n < 2 || n > 256)
		return ALIGN_EDIMS;
	if (nodes == 0 || nodes > n)
		return ALIGN_ENODES;
	if (!isfinite(step_deg))
		return ALIGN_EANGLE;
	if (fabs(step_deg) > 45)
		return ALIGN_ERANGE;
	float *vol = malloc(n * n * n * sizeof *vol);
	if (!vol)
		return ALIGN_ENOMEM;
	int rc = align_model_test_volume(vol, n);
	if (rc == 0 && rmse_shear)
		rc = shear_half(vol, n, step_deg, steps, rmse_shear);
	if (rc == 0 && rmse_align)
		rc = align_half(vol, n, nodes, step_deg, steps, rmse_align);
	free(vol);
	return rc;
}
