/*
 * Cutting away (align/render.h): the crop box, the clip planes and the
 * view plane as one list of half-spaces a x + b y + c z <= d in voxel
 * coordinates, set up once per pass (the view plane turns with the view).
 *
 * A sample is kept when its position satisfies every half-space, tested by
 * cut_keeps() (render_int.h) exactly as written there, so that every path
 * that asks about a position gets the same answer.  The region is convex:
 * the per-ray march narrows its interval to where the ray may be inside
 * and tests only those samples; the column march, whose rays share u and
 * m at a position and differ by whole rows in y, narrows each position's
 * run of rays by one search per half-space (align__cut_rows).  Either way
 * a ray or a position outside costs no sample and no skip.
 */
#include <math.h>
#include "render_int.h"

static int finite_all(const double *v, int n)
{
	for (int i = 0; i < n; i++)
		if (!isfinite(v[i]))
			return 0;
	return 1;
}

int align__cut_check(const align_render_opts *o)
{
	if ((o->crop != 0 && o->crop != 1) || (o->clip_view != 0 && o->clip_view != 1) ||
	    o->nclips > ALIGN_MAX_CLIPS)
		return ALIGN_EINVAL;
	if (o->crop) {
		const double *b = o->crop_box;
		if (!finite_all(b, 6) || !(b[0] <= b[1] && b[2] <= b[3] && b[4] <= b[5]))
			return ALIGN_ERANGE;
	}
	for (unsigned i = 0; i < o->nclips; i++) {
		const double *c = o->clip[i];
		if (!finite_all(c, 4) || (c[0] == 0 && c[1] == 0 && c[2] == 0))
			return ALIGN_ERANGE;
	}
	if (o->clip_view && !isfinite(o->clip_depth))
		return ALIGN_ERANGE;
	return 0;
}

int align_crop_from_world(const align_volume *vol, const double world[6], double voxel[6])
{
	if (!vol || !world || !voxel)
		return ALIGN_EINVAL;
	const double org[3] = {vol->ox, vol->oy, vol->oz}, spc[3] = {vol->sx, vol->sy, vol->sz};
	double out[6];
	for (int a = 0; a < 3; a++) {
		if (!(spc[a] > 0) || !isfinite(spc[a]) || !isfinite(org[a]))
			return ALIGN_ERANGE;
		for (int k = 0; k < 2; k++)
			out[2 * a + k] = (world[2 * a + k] - org[a]) / spc[a];
	}
	if (!finite_all(world, 6) || !finite_all(out, 6) || !(world[0] <= world[1]) ||
	    !(world[2] <= world[3]) || !(world[4] <= world[5]))
		return ALIGN_ERANGE;
	for (int i = 0; i < 6; i++)
		voxel[i] = out[i];
	return 0;
}

int align_clip_from_world(const align_volume *vol, const double world[4], double voxel[4])
{
	if (!vol || !world || !voxel)
		return ALIGN_EINVAL;
	const double org[3] = {vol->ox, vol->oy, vol->oz}, spc[3] = {vol->sx, vol->sy, vol->sz};
	if (!finite_all(world, 4) || !finite_all(org, 3) || !finite_all(spc, 3) ||
	    (world[0] == 0 && world[1] == 0 && world[2] == 0))
		return ALIGN_ERANGE;
	/* n . (o + S i) <= d  <=>  (S n) . i <= d - n . o */
	double out[4] = {world[0] * spc[0], world[1] * spc[1], world[2] * spc[2],
	                 world[3] - (world[0] * org[0] + world[1] * org[1] + world[2] * org[2])};
	if (!finite_all(out, 4) || !(spc[0] > 0 && spc[1] > 0 && spc[2] > 0))
		return ALIGN_ERANGE;
	for (int i = 0; i < 4; i++)
		voxel[i] = out[i];
	return 0;
}

static void add(env *e, double a, double b, double c, double d)
{
	double *p = e->cut[e->ncut++];
	p[0] = a, p[1] = b, p[2] = c, p[3] = d;
}

void align__cut_setup(env *e, const align_render_opts *o, const align_base_geom *g)
{
	e->ncut = 0;
	if (o->crop) {
		const double *b = o->crop_box;
		add(e, -1, 0, 0, -b[0]);
		add(e, 1, 0, 0, b[1]);
		add(e, 0, -1, 0, -b[2]);
		add(e, 0, 1, 0, b[3]);
		add(e, 0, 0, -1, -b[4]);
		add(e, 0, 0, 1, b[5]);
	}
	for (unsigned i = 0; i < o->nclips; i++)
		add(e, o->clip[i][0], o->clip[i][1], o->clip[i][2], o->clip[i][3]);
	if (o->clip_view) {
		/* depth(p) = sum w_i (p_i - c_i), w_i = dhat_i s_i the world
		 * direction's part per voxel of axis i (dir_i = dhat_i / s_i);
		 * depth >= D  <=>  -w . p <= -D - w . c. */
		const double spc[3] = {g->sx, g->sy, g->sz};
		const double c[3] = {((double)g->nx - 1) / 2, ((double)g->ny - 1) / 2,
		                     ((double)g->nz - 1) / 2};
		double w[3], wc = 0;
		for (int i = 0; i < 3; i++) {
			w[i] = g->dir[i] * spc[i] * spc[i];
			wc += w[i] * c[i];
		}
		add(e, -w[0], -w[1], -w[2], -o->clip_depth - wc);
	}
}

void align__cut_interval(const env *e, const double A[3], const double B[3], double margin,
                         double *t0, double *t1)
{
	for (int i = 0; i < e->ncut && *t0 <= *t1; i++) {
		const double *c = e->cut[i];
		double a = c[0] * A[0] + c[1] * A[1] + c[2] * A[2];
		double b = c[0] * B[0] + c[1] * B[1] + c[2] * B[2];
		double hi = c[3] + margin * (fabs(c[0]) + fabs(c[1]) + fabs(c[2]) + 1e-9 * fabs(c[3]));
		align__clip(a, b, -INFINITY, hi, t0, t1);
	}
}

/* Whether ray q's position is on the kept side of half-space c. */
static inline int keeps_row(const env *e, const double *c, double u, double m, int64_t q,
                            int32_t off, double ay)
{
	return cut_side(e, c, u, (double)(q + off) + ay, m);
}

int align__cut_rows(const env *e, double u, double m, int32_t off, double ay, int64_t *q0,
                    int64_t *qn)
{
	int64_t lo = *q0, hi = *qn;
	for (int i = 0; i < e->ncut && lo <= hi; i++) {
		const double *c = e->cut[i];
		if (c[1] == 0) { /* the same for every ray of the position */
			if (!cut_side(e, c, u, 0, m))
				return 0;
			continue;
		}
		/* Where the plane crosses y, as a ray index, then exactly by the
		 * test itself (monotonic in q: sums and products round
		 * monotonically), from the estimate a step or two away. */
		double x = e->ua == 0 ? u : m, z = e->ua == 0 ? m : u;
		double qe = (c[3] - c[0] * x - c[2] * z) / c[1] - ay - off;
		if (c[1] > 0) { /* kept: q <= the bound */
			double f = floor(qe);
			int64_t b = !(f >= (double)(lo - 1)) ? lo - 1 : f > (double)hi ? hi : (int64_t)f;
			while (b < hi && keeps_row(e, c, u, m, b + 1, off, ay))
				b++;
			while (b >= lo && !keeps_row(e, c, u, m, b, off, ay))
				b--;
			hi = b;
		} else { /* kept: q >= the bound */
			double f = ceil(qe);
			int64_t b = !(f <= (double)(hi + 1)) ? hi + 1 : f < (double)lo ? lo : (int64_t)f;
			while (b > lo && keeps_row(e, c, u, m, b - 1, off, ay))
				b--;
			while (b <= hi && !keeps_row(e, c, u, m, b, off, ay))
				b++;
			lo = b;
		}
	}
	*q0 = lo, *qn = hi;
	return lo <= hi;
}

int align__cut_column_away(const env *e, int32_t U0)
{
	/* The column's rays sweep the sheet u = U0 + (m - cm) s over the
	 * volume's m and y (and a nearest sample reads a voxel within a voxel
	 * of it): away when one half-space leaves out all four corners. */
	double margin = e->o->sampling == ALIGN_SAMPLE_NEAREST ? 1 + 1e-6 : 1e-6;
	const double ms[2] = {-0.5, e->em - 0.5}, ys[2] = {-0.5, e->ey - 0.5};
	for (int i = 0; i < e->ncut; i++) {
		const double *c = e->cut[i];
		double hi = c[3] + margin * (fabs(c[0]) + fabs(c[1]) + fabs(c[2]) + 1e-9 * fabs(c[3]));
		int out = 1;
		for (int a = 0; a < 2 && out; a++)
			for (int b = 0; b < 2 && out; b++) {
				double u = U0 + (ms[a] - e->cm) * e->g->slope, x = e->ua == 0 ? u : ms[a];
				double z = e->ua == 0 ? ms[a] : u;
				out = !(c[0] * x + c[1] * ys[b] + c[2] * z <= hi);
			}
		if (out)
			return 1;
	}
	return 0;
}
