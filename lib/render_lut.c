/*
 * The per-frame tables of the ray loop: the transfer function sampled into
 * up to LUT_BINS + 1 bins with what one step adds, its emptiness as prefix
 * counts, and the specular power (render_int.h).
 */
#include <math.h>
#include <stdlib.h>
#include "render_int.h"

/* The function at v: its colour and opacity, and the extinction of that
 * opacity -- what a step of any length needs. */
static void tf_at(const align_tf *tf, double v, float t[4], double *s)
{
	align_tf_eval(tf, v, t);
	*s = align__extinction(t[3]);
}

/* What one step of length dt adds at such a value: opacity w and colour
 * times w; with dt 0 (pre-classification) the density itself.  a = 1 is
 * opaque at once, however short the step (1e30 dt is past 88, where
 * opacity_of is 1, for dt above 1e-28). */
static void step_entry(const float t[4], double s, double dt, float c[4])
{
	float w = dt > 0 ? (t[3] >= 1 ? 1 : opacity_of(s * dt)) : (float)s;
	for (int k = 0; k < 3; k++)
		c[k] = w * (isfinite(t[k]) ? t[k] : 0);
	c[3] = w;
}

/* Whether every point of tf lies on the grid of width w from lo. */
static int on_grid(const align_tf *tf, double lo, double w)
{
	size_t n = align_tf_points(tf);
	for (size_t i = 0; i < n; i++) {
		double p, q;
		align_tf_point(tf, i, &p, NULL);
		q = (p - lo) / w;
		if (q != floor(q) || lo + q * w != p)
			return 0;
	}
	return 1;
}

/* The finest power of two that fits span in bins bins. */
static double fit_width(double span, size_t bins)
{
	int e; /* span / bins = m 2^e, m in [0.5, 1): 2^e fits, 2^(e-1) if m = 0.5 */
	double m = frexp(span / (double)bins, &e), w = ldexp(1, m == 0.5 ? e - 1 : e);
	while (span / w > (double)bins)
		w *= 2;
	return w;
}

/*
 * The table's bin width: where every point of the transfer function lies on
 * a grid of a power of two that fits the span in LUT_FAST_BINS bins (any
 * whole numbers over a span up to 1024, as u8 transfer functions are), or
 * failing that in LUT_BINS (whole numbers up to 4096: 12-bit CT), the
 * finest such width, so that the points are the table's own entries and a
 * value the function makes transparent is transparent, an opacity of 1 is
 * 1, between bins as at them.  0 otherwise: the span in LUT_FAST_BINS bins,
 * within a bin's width of the function at its bends.
 */
static double grid_width(const align_tf *tf, double lo, double hi)
{
	double span = hi - lo;
	if (!(span > 0) || !isfinite(span))
		return 0;
	double w = fit_width(span, LUT_FAST_BINS);
	if (on_grid(tf, lo, w))
		return w;
	/* Points on a grid lie on every finer one: the finest that fits. */
	w = fit_width(span, LUT_BINS);
	return on_grid(tf, lo, w) ? w : 0;
}

/* Entry j's value. */
static double bin_value(const align__tflut *L, double half, size_t j)
{
	if (L->w > 0)
		return L->lo + (double)j * L->w;
	return L->scale > 0 ? L->lo + 2 * (half * ((double)j / LUT_FAST_BINS)) : L->lo;
}

/* The parts of the table that depend on the function and o alone. */
static void tflut_init(align__tflut *L, const align_tf *tf, const align_render_opts *o)
{
	align_tf_point(tf, 0, &L->lo, NULL);
	align_tf_point(tf, align_tf_points(tf) - 1, &L->hi, NULL);
	tf_at(tf, -INFINITY, L->tbelow, &L->sbelow);
	tf_at(tf, INFINITY, L->tabove, &L->sabove);
	/* Halving keeps hi - lo finite across the whole double range. */
	double half = L->hi * 0.5 - L->lo * 0.5;
	L->w = grid_width(tf, L->lo, L->hi);
	L->scale = L->w > 0 ? 1 / L->w : half > 0 ? LUT_FAST_BINS / 2 / half : 0;
	for (size_t j = 0; j <= LUT_BINS; j++)
		tf_at(tf, bin_value(L, half, j), L->t[j], &L->s[j]);
	/* The float index: the least float >= lo, the greatest <= hi. */
	L->fast = fabs(L->lo) <= 1e30 && fabs(L->hi) <= 1e30 &&
	          (L->scale == 0 || (L->scale >= 1e-30 && L->scale <= 1e30));
	if (L->fast) {
		float a = (float)L->lo, b = (float)L->hi;
		L->flo = a < L->lo ? nextafterf(a, INFINITY) : a;
		L->fhi = b > L->hi ? nextafterf(b, -INFINITY) : b;
		L->flo0 = a;
		L->fscale = (float)L->scale;
	}
	/* Live where the function is not transparent, whatever the step. */
	L->below_live = L->tbelow[3] > 0;
	L->above_live = L->tabove[3] > 0;
	L->live[0] = 0;
	for (size_t j = 0; j < LUT_BINS; j++) {
		double a = bin_value(L, half, j);
		double b = j + 1 == LUT_FAST_BINS && !(L->w > 0) ? L->hi : bin_value(L, half, j + 1);
		L->live[j + 1] = (uint16_t)(L->live[j] + (L->scale > 0 && !align_tf_empty(tf, a, b)));
	}
	L->skip = L->scale > 0;
	L->ext[0] = 0;
	for (size_t j = 0; j <= LUT_BINS; j++)
		L->ext[1 + j] = (uint16_t)(L->below_live + L->live[j]);
	L->ext[LUT_BINS + 2] = (uint16_t)(L->ext[LUT_BINS + 1] + L->above_live);
	for (int v = 0; v < 256; v++) {
		L->u8lo[v] = L->ext[L->skip ? align__lut_lo_index(L, v) : 0];
		L->u8hi[v] = L->ext[L->skip ? align__lut_hi_index(L, v) : LUT_BINS + 2];
	}
	for (size_t j = 0; j <= SPEC_BINS; j++)
		L->spec[j] = (float)pow((double)j / SPEC_BINS, o->shininess);
}

int align__tflut_retime(align__tflut *L, const align_render_opts *o, const align_base_geom *g)
{
	double dt = align__render_lut_dt(o, g), rdt = align__render_dt(o, g);
	/* A step of no length or none representable in opacity units. */
	if (o->mode == ALIGN_MODE_COMPOSITE && (!(rdt > 0) || !isfinite(rdt)))
		return ALIGN_ERANGE;
	if (L->timed && L->dt == dt)
		return 0;
	L->dt = dt, L->timed = 1;
	for (size_t j = 0; j <= LUT_BINS; j++)
		step_entry(L->t[j], L->s[j], dt, L->c[j]);
	step_entry(L->tbelow, L->sbelow, dt, L->c[LUT_BELOW]);
	step_entry(L->tabove, L->sabove, dt, L->c[LUT_ABOVE]);
	for (int k = 0; k < 4; k++) {
		L->c[LUT_BELOW + 1][k] = L->c[LUT_BELOW][k];
		L->c[LUT_ABOVE + 1][k] = L->c[LUT_ABOVE][k];
		L->c[LUT_ZERO][k] = L->c[LUT_ZERO + 1][k] = 0;
	}
	for (int v = 0; v < 256; v++)
		lut_at(L, v, L->u8c[v]);
	return 0;
}

int align__tflut_create(align__tflut **out, const align_tf *tf, const align_render_opts *o,
                        const align_base_geom *g)
{
	align__tflut *L = malloc(sizeof *L);
	if (!L)
		return ALIGN_ENOMEM;
	L->timed = 0;
	tflut_init(L, tf, o);
	int rc = align__tflut_retime(L, o, g);
	if (rc) {
		free(L);
		return rc;
	}
	*out = L;
	return 0;
}

double align__tflut_dt(const align__tflut *L)
{
	return L->dt;
}

void align__tflut_destroy(align__tflut *L)
{
	free(L);
}

/* Which table a pass needs: opacity per step for post-classification
 * (and MIP, which reads none), densities for pre-classification. */
double align__render_lut_dt(const align_render_opts *o, const align_base_geom *g)
{
	return o->classify == ALIGN_CLASSIFY_PRE && o->mode == ALIGN_MODE_COMPOSITE
	       ? 0 : align__render_dt(o, g);
}

double align__render_dt(const align_render_opts *o, const align_base_geom *g)
{
	return g->step / o->samples / o->opacity_unit;
}

/* 1e30 times the shortest step a volume can have (spacings are finite and
 * positive, so well above 1e-30 in practice) is far past where exp() is 0;
 * and eight of them still add up in a float. */
#define EXTINCTION_OPAQUE 1e30

double align__shade_full(const align_tf *tf, const align_base_geom *g)
{
	double lo, hi;
	align_tf_point(tf, 0, &lo, NULL);
	align_tf_point(tf, align_tf_points(tf) - 1, &hi, NULL);
	double s = fmin(g->sx, fmin(g->sy, g->sz)), span = hi * 0.5 - lo * 0.5;
	double v = span / 32 / s; /* (hi - lo) / 64, halved against overflow */
	return isfinite(v) ? v : 0;
}

double align__extinction(double a)
{
	if (!(a > 0))
		return 0; /* NaN too */
	return a < 1 ? -log1p(-a) : EXTINCTION_OPAQUE;
}
