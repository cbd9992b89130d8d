/*
 * An independent direct renderer for the tests: image-order rays from
 * the design conventions (DESIGN.md, shared with the project) section 3,
 * double precision, straight from the unaligned
 * volume.  It shares no rendering code with the library; it implements the
 * same specification: samples where a ray crosses the slices of its
 * marching axis (the major axis in x-z, or y when the pitch is steeper than
 * that), nearest / bilinear-on-the-nearest-slice / trilinear
 * reconstruction, samples outside the box of voxel centres empty, a grey
 * ramp transfer function of opacities (VTK's meaning: a world unit of
 * material at opacity a lets 1 - a through) and front-to-back
 * emission-absorption; with a
 * light, two-sided Blinn-Phong on the interpolated central-difference
 * gradients of the corners.
 */
#ifndef ALIGN_DIRECT_H
#define ALIGN_DIRECT_H

#include <math.h>
#include "testutil.h"

typedef struct dr_tf { double v0, v1, amax; } dr_tf; /* grey ramp to opacity amax (< 1) */
typedef struct dr_light { double L[3], ka, kd, ks, n; } dr_light; /* a direction in world axes */

static inline void dr_sincos(double deg, double *s, double *c)
{
	double r = fmod(deg, 360.0);
	if (r < 0)
		r += 360;
	if (r == 0) { *s = 0; *c = 1; return; }
	if (r == 90) { *s = 1; *c = 0; return; }
	if (r == 180) { *s = 0; *c = -1; return; }
	if (r == 270) { *s = -1; *c = 0; return; }
	*s = sin(r * M_PI / 180);
	*c = cos(r * M_PI / 180);
}

static inline double dr_voxel(const align_volume *v, long x, long y, long z)
{
	return align_volume_get(v, (size_t)x, (size_t)y, (size_t)z);
}

/* Linear along the axes where lin[a] is set, nearest on the others. */
static inline double dr_ramp(const dr_tf *tf, double val)
{
	double g = (val - tf->v0) / (tf->v1 - tf->v0);
	return g < 0 ? 0 : g > 1 ? 1 : g;
}

/* Extinction of the ramp at grey g: -ln(1 - opacity), so that a step of
 * world length dt is 1 - (1 - opacity)^dt opaque. */
static inline double dr_sigma(const dr_tf *tf, double g)
{
	return -log1p(-g * tf->amax);
}

/* With tf, classify first: out[0] = interpolated sigma*grey, out[1] = sigma. */
/* Central difference along axis a at voxel q in world units, one-sided at faces. */
static inline double dr_diff(const align_volume *v, const long q[3], int a, const double spc[3])
{
	long n[3] = {(long)v->nx, (long)v->ny, (long)v->nz}, lo[3], hi[3];
	for (int b = 0; b < 3; b++)
		lo[b] = hi[b] = q[b];
	lo[a] = q[a] > 0 ? q[a] - 1 : 0;
	hi[a] = q[a] + 1 < n[a] ? q[a] + 1 : n[a] - 1;
	if (hi[a] == lo[a])
		return 0;
	return (dr_voxel(v, hi[0], hi[1], hi[2]) - dr_voxel(v, lo[0], lo[1], lo[2])) /
	       ((double)(hi[a] - lo[a]) * spc[a]);
}

/* With grad, also the corners' gradients interpolated alike. */
static inline int dr_sample3(const align_volume *v, const double p[3], const int lin[3],
                             const dr_tf *tf, double out[2], double *grad)
{
	long n[3] = {(long)v->nx, (long)v->ny, (long)v->nz}, i0[3];
	double w[3];
	for (int a = 0; a < 3; a++) {
		if (lin[a]) {
			if (!(p[a] >= 0 && p[a] <= n[a] - 1))
				return 0;
			i0[a] = (long)floor(p[a]);
			w[a] = p[a] - (double)i0[a];
		} else {
			i0[a] = (long)floor(p[a] + 0.5);
			if (i0[a] < 0 || i0[a] >= n[a])
				return 0;
			w[a] = 0;
		}
	}
	double acc = 0, acc2 = 0;
	for (int c = 0; c < 8; c++) {
		double wt = 1;
		long q[3];
		for (int a = 0; a < 3; a++) {
			int bit = (c >> a) & 1;
			wt *= bit ? w[a] : 1 - w[a];
			q[a] = i0[a] + bit;
		}
		if (wt == 0)
			continue;
		double val = dr_voxel(v, q[0], q[1], q[2]);
		if (grad) {
			double spc[3] = {v->sx, v->sy, v->sz};
			for (int a = 0; a < 3; a++)
				grad[a] += wt * dr_diff(v, q, a, spc);
		}
		if (tf) {
			double g = dr_ramp(tf, val);
			acc += wt * dr_sigma(tf, g) * g;
			acc2 += wt * dr_sigma(tf, g);
		} else
			acc += wt * val;
	}
	out[0] = acc;
	out[1] = acc2;
	return 1;
}

static inline int dr_sample2(const align_volume *v, const double p[3], const int lin[3],
                             const dr_tf *tf, double out[2])
{
	return dr_sample3(v, p, lin, tf, out, NULL);
}

/* Two-sided Blinn-Phong of grey under light lt, viewed along world
 * direction d, faded to the unlit grey as |g| falls below gfull. */
static inline double dr_shade(const dr_light *lt, const double g[3], const double d[3], double grey,
                              double gfull)
{
	double n2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
	if (!(n2 > 0))
		return grey;
	double w = sqrt(n2) < gfull ? sqrt(n2) / gfull : 1;
	double ln = sqrt(lt->L[0] * lt->L[0] + lt->L[1] * lt->L[1] + lt->L[2] * lt->L[2]);
	double h[3], hn = 0, nl = 0, nh = 0;
	for (int a = 0; a < 3; a++) {
		h[a] = lt->L[a] / ln - d[a];
		hn += h[a] * h[a];
	}
	for (int a = 0; a < 3; a++) {
		nl += -g[a] / sqrt(n2) * lt->L[a] / ln;
		nh += -g[a] / sqrt(n2) * h[a] / sqrt(hn);
	}
	double lit = grey * (lt->ka + lt->kd * fabs(nl)) + lt->ks * pow(fabs(nh) > 1 ? 1 : fabs(nh), lt->n);
	return grey + w * (lit - grey);
}

/* Render one frame into rgba (w*h*4 doubles). */
static inline void dr_render_lit(const align_volume *v, const dr_tf *tf, const dr_light *lt,
                                 int sampling, unsigned K, int mip, int pre, double yaw,
                                 double pitch, double roll, size_t W, size_t H, double zoom,
                                 double *rgba)
{
	double st, ct, sp, cp, sr, cr;
	dr_sincos(yaw, &st, &ct);
	dr_sincos(pitch, &sp, &cp);
	dr_sincos(roll, &sr, &cr);
	double d[3] = {-st * cp, -sp, -ct * cp}, r[3] = {ct, 0, -st}, u[3] = {-st * sp, cp, -ct * sp};
	double R[3], U[3], spc[3] = {v->sx, v->sy, v->sz};
	for (int a = 0; a < 3; a++) {
		R[a] = cr * r[a] + sr * u[a];
		U[a] = -sr * r[a] + cr * u[a];
	}
	double D[3] = {d[0] / spc[0], d[1] / spc[1], d[2] / spc[2]};
	double c[3] = {(v->nx - 1) / 2.0, (v->ny - 1) / 2.0, (v->nz - 1) / 2.0};
	/* Marching axis: the x-z major axis of the yaw (z on ties; it names the
	 * slices even when the pitch is 90), or y if steeper. */
	int ma = fabs(st / spc[0]) > fabs(ct / spc[2]) ? 0 : 2, mk = fabs(D[1]) > fabs(D[ma]) ? 1 : ma;
	int lin[3] = {0, 0, 0};
	if (sampling == 1) { /* bilinear: linear across, nearest slice of the x-z major axis */
		lin[0] = lin[1] = lin[2] = 1;
		lin[ma] = 0;
	} else if (sampling == 2)
		lin[0] = lin[1] = lin[2] = 1;
	double len = 0;
	for (int a = 0; a < 3; a++)
		len += (D[a] / D[mk] * spc[a]) * (D[a] / D[mk] * spc[a]);
	double dt = sqrt(len) / K;
	long nk[3] = {(long)v->nx, (long)v->ny, (long)v->nz};
	/* Shading is whole from a 64th of the ramp's span per finest voxel. */
	double gfull = (tf->v1 - tf->v0) / 64 / fmin(spc[0], fmin(spc[1], spc[2]));
	for (size_t j = 0; j < H; j++)
		for (size_t i = 0; i < W; i++) {
			double p0[3];
			for (int a = 0; a < 3; a++)
				p0[a] = c[a] + (((double)i - (W - 1) / 2.0) * R[a] + ((H - 1) / 2.0 - (double)j) * U[a]) / zoom / spc[a];
			double T = 1, C = 0, vmax = -INFINITY;
			int any = 0;
			long jlo = -2 * (long)K, jhi = (nk[mk] + 1) * (long)K;
			long jj = D[mk] > 0 ? jlo : jhi, dj = D[mk] > 0 ? 1 : -1;
			for (long cnt = jhi - jlo + 1; cnt > 0; cnt--, jj += dj) {
				double t = (double)jj / K, p[3], sv[2], g[3] = {0, 0, 0};
				for (int a = 0; a < 3; a++)
					p[a] = p0[a] + (t - p0[mk]) * D[a] / D[mk];
				p[mk] = t;
				if (!dr_sample3(v, p, lin, pre && !mip ? tf : NULL, sv, lt ? g : NULL))
					continue;
				if (mip) {
					if (sv[0] > vmax)
						vmax = sv[0];
					any = 1;
					continue;
				}
				double sigma, grey;
				if (pre) {
					sigma = sv[1];
					grey = sigma > 0 ? sv[0] / sigma : 0;
				} else {
					grey = dr_ramp(tf, sv[0]);
					sigma = dr_sigma(tf, grey);
				}
				if (!(sigma > 0))
					continue;
				double a = -expm1(-sigma * dt);
				if (lt)
					grey = dr_shade(lt, g, d, grey, gfull);
				C += T * a * grey;
				T *= 1 - a;
			}
			double *o = rgba + 4 * (j * W + i);
			if (mip) {
				double g = any ? dr_ramp(tf, vmax) : 0;
				o[0] = o[1] = o[2] = g;
				o[3] = any ? 1 : 0;
			} else {
				o[0] = o[1] = o[2] = C;
				o[3] = 1 - T;
			}
		}
}

static inline void dr_render(const align_volume *v, const dr_tf *tf, int sampling, unsigned K,
                             int mip, int pre, double yaw, double pitch, double roll, size_t W,
                             size_t H, double zoom, double *rgba)
{
	dr_render_lit(v, tf, NULL, sampling, K, mip, pre, yaw, pitch, roll, W, H, zoom, rgba);
}

#endif
