/*
 * Ray casting over one PU's aligned slab (align/render.h).
 *
 * The ray of slot i with base coordinate U0 meets plane k at u = U0 +
 * (k - c)s; the slab shows there the voxel U0 + P[k], and its neighbours
 * U0 + P[k] + d in slots i + sigma*d.  So any voxel (U, y, k) of the ray's
 * neighbourhood is read from column i + sigma*(U - P[k] - U0): a handful of
 * columns, fixed per ray, found once before the march.  Coordinates here
 * are unwrapped (u in [0, nx) is inside the volume), which is what keeps a
 * wrapped ray from ever blending with the ray across the seam.
 *
 * This file sets a pass up, walks a PU's slots and marches rays one at a
 * time where the column march (render_march.c) does not serve: steep
 * pitches, whose rays step along y.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include "render_int.h"



void align_render_opts_default(align_render_opts *o)
{
	if (!o)
		return;
	memset(o, 0, sizeof *o);
	o->sampling = ALIGN_SAMPLE_NEAREST;
	o->samples = 1;
	o->classify = ALIGN_CLASSIFY_POST;
	o->mode = ALIGN_MODE_COMPOSITE;
	o->ert = 0.99;
	o->opacity_unit = 1;
	o->skip_empty = 1;
	o->ambient = 0.3;
	o->diffuse = 0.7;
	o->specular = 0.3;
	o->shininess = 20;
	o->stride = 1;
}

int align_render_pad(const align_render_opts *o)
{
	if (!o || o->sampling < 0 || o->sampling > 2 || o->samples < 1 ||
	    o->samples > ALIGN_MAX_SAMPLES || (o->classify != 0 && o->classify != 1) ||
	    (o->mode != 0 && o->mode != 1) || o->nlights > ALIGN_MAX_LIGHTS)
		return ALIGN_EINVAL;
	if (!(o->ert >= 0 && o->ert <= 1) || !(o->opacity_unit > 0) ||
	    !isfinite(o->opacity_unit) || o->stride > ALIGN_MAX_STRIDE)
		return ALIGN_ERANGE;
	for (unsigned l = 0; l < o->nlights; l++) {
		double u[3]; /* any finite direction but zero */
		if (align__unit3(o->light[l], u))
			return ALIGN_ERANGE;
	}
	/* ka, kd, ks in [0, 1], as vtkVolumeProperty clamps them. */
	if (o->nlights && (!(o->ambient >= 0 && o->ambient <= 1) ||
	                   !(o->diffuse >= 0 && o->diffuse <= 1) ||
	                   !(o->specular >= 0 && o->specular <= 1) ||
	                   !(o->shininess >= 0 && o->shininess <= ALIGN_MAX_SHININESS)))
		return ALIGN_ERANGE;
	int rc = align__cut_check(o);
	if (rc)
		return rc;
	/* Gradients are only needed for lights, and only composite shades. */
	int lit = o->nlights && o->mode == ALIGN_MODE_COMPOSITE;
	return o->sampling + lit;
}


/* Voxel (U, y, k), inside the volume by the caller's checks. */

ALWAYS_INLINE float vox(const env *e, const ray *r, int32_t U, int32_t y, int32_t k, int type)
{
	int32_t d = U - e->P[k] - r->U0;
	const unsigned char *c = r->col[d + MAXPAD];
	return load(c + (size_t)k * e->rowstride + (size_t)y * e->vb, type);
}


/* Central-difference gradient at voxel (U, y, k) in world units along
 * (u, y, m), one-sided at the volume's faces. */
ALWAYS_INLINE void grad(const env *e, const ray *r, int32_t U, int32_t y, int32_t k, double g[3],
                        int type)
{
	int32_t a = clampi(U - 1, 0, e->eu - 1), b = clampi(U + 1, 0, e->eu - 1);
	g[0] = b > a ? ((double)vox(e, r, b, y, k, type) - vox(e, r, a, y, k, type)) / ((b - a) * e->spc[0]) : 0;
	a = clampi(y - 1, 0, e->ey - 1), b = clampi(y + 1, 0, e->ey - 1);
	g[1] = b > a ? ((double)vox(e, r, U, b, k, type) - vox(e, r, U, a, k, type)) / ((b - a) * e->spc[1]) : 0;
	a = clampi(k - 1, 0, e->em - 1), b = clampi(k + 1, 0, e->em - 1);
	g[2] = b > a ? ((double)vox(e, r, U, y, b, type) - vox(e, r, U, y, a, type)) / ((b - a) * e->spc[2]) : 0;
}


/* Accumulate corner (U, y, k) with weight w into the sample. */
ALWAYS_INLINE void corner(const env *e, const ray *r, int32_t U, int32_t y, int32_t k, double w,
                          sample *s, int type)
{
	if (w == 0)
		return; /* never read past a face for a weightless corner */
	if (!e->post) { /* a post-classified value is lerped (plane_value) */
		double c[4];
		classify(e, vox(e, r, U, y, k, type), c);
		for (int i = 0; i < 4; i++)
			s->c[i] += w * c[i];
	}
	if (e->lit) {
		double g[3];
		grad(e, r, U, y, k, g, type);
		for (int i = 0; i < 3; i++)
			s->g[i] += w * g[i];
	}
}

/* The value at (U + au, Y + ay) on plane k as lerps, a + f (b - a), so
 * that equal voxels give their value exactly (weights adding up to 1 only
 * nearly would not); a weightless corner is never read. */
ALWAYS_INLINE double plane_value(const env *e, const ray *r, int32_t U, double au, int32_t Y,
                                 double ay, int32_t k, int type)
{
	double a = vox(e, r, U, Y, k, type);
	if (au > 0)
		a += au * (vox(e, r, U + 1, Y, k, type) - a);
	if (ay > 0) {
		double b = vox(e, r, U, Y + 1, k, type);
		if (au > 0)
			b += au * (vox(e, r, U + 1, Y + 1, k, type) - b);
		a += ay * (b - a);
	}
	return a;
}

/* Bilinear in (u, y) on plane k: the gradient (and pre-classified colour)
 * weighted by w into s; the post-classified value returned. */
ALWAYS_INLINE double plane(const env *e, const ray *r, double u, double y, int32_t k, double w,
                           sample *s, int type)
{
	double fu = ffloor(u), fy = ffloor(y), au = u - fu, ay = y - fy;
	int32_t U = (int32_t)fu, Y = (int32_t)fy;
	if (!e->post || e->lit) {
		corner(e, r, U, Y, k, w * (1 - au) * (1 - ay), s, type);
		corner(e, r, U + 1, Y, k, w * au * (1 - ay), s, type);
		corner(e, r, U, Y + 1, k, w * (1 - au) * ay, s, type);
		corner(e, r, U + 1, Y + 1, k, w * au * ay, s, type);
	}
	return e->post ? plane_value(e, r, U, au, Y, ay, k, type) : 0;
}

/* Whether the pass's filter can sample at (u, y, m): inside the volume. */
ALWAYS_INLINE int inside(const env *e, const ray *r, double u, double y, double m)
{
	if (e->o->sampling == ALIGN_SAMPLE_NEAREST) {
		int32_t k = (int32_t)ffloor(m + 0.5), Y = (int32_t)ffloor(y + 0.5);
		if (k < 0 || k >= e->em || Y < 0 || Y >= e->ey)
			return 0;
		int32_t U = r->U0 + e->P[k];
		return U >= 0 && U < e->eu;
	}
	if (!(u >= 0 && u <= e->eu - 1 && y >= 0 && y <= e->ey - 1))
		return 0;
	if (e->o->sampling == ALIGN_SAMPLE_BILINEAR) {
		int32_t k = (int32_t)ffloor(m + 0.5);
		return k >= 0 && k < e->em;
	}
	return m >= 0 && m <= e->em - 1;
}

/* Reconstruct at (u, y, m), inside() the volume. */
ALWAYS_INLINE void reconstruct(const env *e, const ray *r, double u, double y, double m,
                               sample *s, int type)
{
	s->v = 0;
	if (!e->post)
		s->c[0] = s->c[1] = s->c[2] = s->c[3] = 0;
	if (e->lit)
		s->g[0] = s->g[1] = s->g[2] = 0;
	if (e->o->sampling == ALIGN_SAMPLE_NEAREST) {
		int32_t k = (int32_t)ffloor(m + 0.5), Y = (int32_t)ffloor(y + 0.5);
		int32_t U = r->U0 + e->P[k];
		corner(e, r, U, Y, k, 1, s, type);
		if (e->post)
			s->v = vox(e, r, U, Y, k, type);
	} else if (e->o->sampling == ALIGN_SAMPLE_BILINEAR) {
		s->v = plane(e, r, u, y, (int32_t)ffloor(m + 0.5), 1, s, type);
	} else {
		double fm = ffloor(m), am = m - fm;
		int32_t k = (int32_t)fm;
		s->v = plane(e, r, u, y, k, 1 - am, s, type);
		if (am > 0) {
			double v1 = plane(e, r, u, y, k + 1, am, s, type);
			s->v += am * (v1 - s->v);
		}
	}
}

/* t-interval on which a + b t stays in [lo, hi], intersected into [*t0, *t1]. */
void align__clip(double a, double b, double lo, double hi, double *t0, double *t1)
{
	if (b == 0) {
		if (a < lo || a > hi)
			*t0 = 1, *t1 = 0;
		return;
	}
	double x = (lo - a) / b, y = (hi - a) / b;
	if (x > y) {
		double t = x;
		x = y;
		y = t;
	}
	if (x > *t0)
		*t0 = x;
	if (y < *t1)
		*t1 = y;
}

/* Whether the sample at (u, y, m), inside() the volume, is kept by the
 * cut: by its position, a nearest sample's being the voxel it reads. */
ALWAYS_INLINE int cut_sample(const env *e, const ray *r, double u, double y, double m)
{
	if (e->o->sampling == ALIGN_SAMPLE_NEAREST) {
		int32_t k = (int32_t)ffloor(m + 0.5);
		return cut_keeps(e, r->U0 + e->P[k], ffloor(y + 0.5), k);
	}
	return cut_keeps(e, u, y, m);
}

/* [*t0, *t1] narrowed to where the ray u = u0 + du t, y = y0 + dy t, m =
 * m0 + dm t may keep a sample: a nearest sample reads a voxel within a
 * voxel of the ray (half of one along y and m). */
static void cut_ray(const env *e, double u0, double du, double y0, double dy, double m0,
                    double dm, double *t0, double *t1)
{
	int z = e->ua == 0;
	double A[3] = {z ? u0 : m0, y0, z ? m0 : u0}, B[3] = {z ? du : dm, dy, z ? dm : du};
	double margin = e->o->sampling == ALIGN_SAMPLE_NEAREST ? 1 + 1e-6 : 1e-6;
	align__cut_interval(e, A, B, margin, t0, t1);
}

/* One ray; cut: a constant, whether the pass cuts (e->ncut), so that a
 * pass without cutting runs the loop it always ran. */
ALWAYS_INLINE void cast(const env *e, const ray *r, int32_t V0, float out[4],
                        align_render_stats *st,
                        int type, int cut)
{
	const align_base_geom *g = e->g;
	unsigned K = e->o->samples;
	/* March coordinate t: m (m-major) or y (y-major); find where the ray
	 * is near the volume, half a voxel of margin for nearest sampling. */
	double t0 = -0.5, t1, s = g->slope, ty = g->ty;
	double um, mm; /* u = um + s * m;  m = mm + ty * t (y-major) */
	if (!g->ymajor) {
		t1 = e->em - 0.5;
		um = r->U0 - e->cm * s;
		align__clip(um, s, -0.5, e->eu - 0.5, &t0, &t1);
		align__clip(V0 - e->cm * ty, ty, -0.5, e->ey - 0.5, &t0, &t1);
		mm = 0;
	} else {
		t1 = e->ey - 0.5;
		mm = V0 - e->cy * ty;
		um = r->U0 - e->cm * s;
		align__clip(mm, ty, -0.5, e->em - 0.5, &t0, &t1);
		align__clip(um + s * mm, s * ty, -1.5, e->eu + 0.5, &t0, &t1);
	}
	if (cut && t0 <= t1) {
		if (!g->ymajor)
			cut_ray(e, um, s, V0 - e->cm * ty, ty, 0, 1, &t0, &t1);
		else
			cut_ray(e, um + s * mm, s * ty, 0, 1, mm, ty, &t0, &t1);
	}
	out[0] = out[1] = out[2] = out[3] = 0;
	if (t0 > t1)
		return;
	st->rays++;
	int64_t j0 = (int64_t)ceil(t0 * K), j1 = (int64_t)floor(t1 * K);
	int64_t j = g->front > 0 ? j0 : j1, dj = g->front > 0 ? 1 : -1;
	double C[3] = {0, 0, 0}, T = 1, vmax = -INFINITY;
	int any = 0;
	double invk = 1.0 / K;
	for (int64_t cnt = j1 - j0 + 1; cnt > 0; cnt--, j += dj) {
		double t = (double)j * invk, m, y;
		if (!g->ymajor)
			m = t, y = V0 + (t - e->cm) * ty;
		else
			y = t, m = mm + ty * t;
		if (!inside(e, r, um + s * m, y, m))
			continue;
		if (cut && !cut_sample(e, r, um + s * m, y, m))
			continue;
		if (e->bits) {
			double fm = ffloor(m), fy = ffloor(y);
			int32_t k = clampi((int32_t)fm, 0, e->em - 1);
			int32_t bl = clampi((int32_t)fy, 0, e->ey - 1) / SKIP_ROWS;
			if (!(e->bits[(size_t)k * e->nw + (size_t)bl / 64] >> (bl % 64) & 1)) {
				st->skipped++;
				continue;
			}
		}
		sample smp;
		reconstruct(e, r, um + s * m, y, m, &smp, type);
		st->samples++;
		if (e->o->mode == ALIGN_MODE_MIP) {
			if (smp.v > vmax)
				vmax = smp.v;
			any = 1;
			continue;
		}
		if (accumulate(e, &smp, C, &T, st))
			break;
	}
	if (e->o->mode == ALIGN_MODE_MIP) {
		mip_out(e, any ? vmax : -INFINITY, out);
		return;
	}
	for (int i = 0; i < 3; i++)
		out[i] = (float)C[i];
	out[3] = (float)(1 - T);
}

static int setup(env *e, const align_slab *sl, const align_volume *vol, const align_tf *tf,
                 const align_render_opts *o, const align_base_geom *g)
{
	const align_layout *l = align_slab_layout(sl);
	const align_layout_desc *d = align_layout_desc_of(l);
	if (d->nx != g->nx || d->ny != g->ny || d->nz != g->nz || vol->nx != g->nx ||
	    vol->ny != g->ny || vol->nz != g->nz || align_type_size(vol->type) != d->voxel_bytes)
		return ALIGN_EMISMATCH;
	int pad = align_render_pad(o);
	if (pad < 0)
		return pad;
	if ((unsigned)pad > d->pad)
		return ALIGN_ESTATE;
	memset(e, 0, sizeof *e);
	e->g = g, e->o = o, e->tf = tf;
	e->n = align_layout_side(l);
	e->type = vol->type;
	e->vb = d->voxel_bytes;
	e->rowstride = align__slab_rowstride(sl);
	e->pad = pad;
	e->sigma = align__sigma(g->sector);
	e->P = align_slab_pattern(sl);
	align__axes(g->sector, &e->ua, &e->ma);
	size_t dims[3] = {g->nx, g->ny, g->nz};
	double spc[3] = {g->sx, g->sy, g->sz};
	e->eu = (int32_t)dims[e->ua], e->em = (int32_t)dims[e->ma], e->ey = (int32_t)g->ny;
	e->cm = ((double)e->em - 1) / 2, e->cy = ((double)e->ey - 1) / 2;
	e->spc[0] = spc[e->ua], e->spc[1] = spc[1], e->spc[2] = spc[e->ma];
	e->dt = align__render_dt(o, g);
	e->post = o->classify == ALIGN_CLASSIFY_POST || o->mode == ALIGN_MODE_MIP;
	e->lit = o->nlights && o->mode == ALIGN_MODE_COMPOSITE;
	e->nlights = o->nlights;
	e->ka = o->ambient, e->kd = o->diffuse, e->ks = o->specular;
	e->gfull = align__shade_full(tf, g);
	e->gscale = e->gfull > 0 && isfinite(1 / e->gfull) ? 1 / e->gfull : 1;
	e->grow = e->gfull * e->gscale;
	for (int h = 1; h <= 2; h++)
		e->hu[h] = e->gscale / (h * e->spc[0]), e->hm[h] = e->gscale / (h * e->spc[2]);
	align__cut_setup(e, o, g);
	/* The slab must be in the state the geometry asks for. */
	if (align_slab_sector(sl) != g->sector)
		return ALIGN_ESTATE;
	int32_t *want = malloc(e->n * sizeof *want);
	if (!want)
		return ALIGN_ENOMEM;
	int rc = align_pattern(e->n, (size_t)e->em, g->slope, want);
	if (rc == 0 && memcmp(want, e->P, e->n * sizeof *want))
		rc = ALIGN_ESTATE;
	free(want);
	if (rc)
		return rc;
	/* Lights and the half vectors in the (u, y, m) axes; view = -dir. */
	double vw[3] = {-g->dir[0] * g->sx, -g->dir[1] * g->sy, -g->dir[2] * g->sz};
	double vn = sqrt(vw[0] * vw[0] + vw[1] * vw[1] + vw[2] * vw[2]);
	int ax[3] = {e->ua, 1, e->ma};
	for (unsigned li = 0; li < o->nlights; li++) {
		double lu[3], h[3], hn = 0;
		align__unit3(o->light[li], lu); /* checked by align_render_pad() */
		for (int k = 0; k < 3; k++) {
			e->L[li][k] = lu[ax[k]];
			h[k] = e->L[li][k] + vw[ax[k]] / vn;
			hn += h[k] * h[k];
		}
		hn = hn > 0 ? sqrt(hn) : 1;
		for (int k = 0; k < 3; k++)
			e->H[li][k] = h[k] / hn;
	}
	return 0;
}

/* All nv rays of one base column, by voxel type and whether the pass
 * cuts: a pass without cutting runs the loop it always ran. */
#define CAST_TYPED(name, T, cut)                                                      \
	static void name(const env *e, const ray *r, float *col, align_render_stats *st) \
	{                                                                             \
		for (size_t bv = 0; bv < e->g->nv; bv++)                              \
			cast(e, r, e->g->v0 + (int32_t)bv, col + 4 * bv, st, T, cut); \
	}
CAST_TYPED(cast_u8, ALIGN_U8, 0)
CAST_TYPED(cast_u16, ALIGN_U16, 0)
CAST_TYPED(cast_i16, ALIGN_I16, 0)
CAST_TYPED(cast_f32, ALIGN_F32, 0)
CAST_TYPED(cast_u8_cut, ALIGN_U8, 1)
CAST_TYPED(cast_u16_cut, ALIGN_U16, 1)
CAST_TYPED(cast_i16_cut, ALIGN_I16, 1)
CAST_TYPED(cast_f32_cut, ALIGN_F32, 1)

#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void cast_column_cut(const env *e, const ray *r, float *col, align_render_stats *st)
{
	switch (e->type) {
	case ALIGN_U8: cast_u8_cut(e, r, col, st); break;
	case ALIGN_U16: cast_u16_cut(e, r, col, st); break;
	case ALIGN_I16: cast_i16_cut(e, r, col, st); break;
	default: cast_f32_cut(e, r, col, st); break;
	}
}

static void cast_column(const env *e, const ray *r, float *col, align_render_stats *st)
{
	if (e->bt) {
		align__march_column(e, r, col, st);
		return;
	}
	if (e->ncut) {
		cast_column_cut(e, r, col, st);
		return;
	}
	switch (e->type) {
	case ALIGN_U8: cast_u8(e, r, col, st); break;
	case ALIGN_U16: cast_u16(e, r, col, st); break;
	case ALIGN_I16: cast_i16(e, r, col, st); break;
	default: cast_f32(e, r, col, st); break;
	}
}

/* Held slot h's ray: its columns, of slots slot + sigma*d for d = -pad ..
 * pad, into r and near; its slot. */
static int slot_ray(const env *e, const align_slab *sl, size_t h, ray *r, size_t *near,
                    size_t *slot)
{
	*slot = align_slab_held_slot(sl, h);
	memset(r, 0, sizeof *r);
	for (int d = -e->pad; d <= e->pad; d++) {
		int64_t sd = ((int64_t)*slot + e->sigma * d) % (int64_t)e->n;
		near[d + MAXPAD] = (size_t)(sd < 0 ? sd + (int64_t)e->n : sd);
		r->col[d + MAXPAD] = align__slab_column(sl, near[d + MAXPAD]);
		if (!r->col[d + MAXPAD])
			return ALIGN_ESTATE; /* the layout holds every pad: cannot happen */
	}
	return 0;
}

/* The first base column of slot's rays (every one congruent to its
 * intercept mod n, up to g->u0 + g->nu). */
static int64_t slot_first(const env *e, size_t slot)
{
	const align_base_geom *g = e->g;
	int64_t ic = (int64_t)align__intercept(g->sector, slot, e->n, g->nx, g->nz);
	return g->u0 + (((ic - g->u0) % (int64_t)e->n) + (int64_t)e->n) % (int64_t)e->n;
}

/* The slots whose skip tables tables_pay() looks at, at most. */
#define PAYS_SAMPLES 16

/* Whether skip tables pay for a pass over slab sl's owned slots: when a
 * quarter of the tables of the first column of PAYS_SAMPLES slots spread
 * over them pay, as align__skip_pays() judges one; the tables from the
 * volume's quads, or from sc's summaries of the slab.  Building every
 * table costs a node a scan of its whole slab a frame, and a pass from
 * quads the bookkeeping of the march; where nearly every block is live,
 * neither buys anything.  A function of the slab alone, not of which of
 * its slots a thread renders: a ring decides as the renderer does, and
 * counts the same samples.  Frames do not depend on it. */
static int tables_pay(const env *e, const align_slab *sl, sumcache *sc, size_t owned,
                      uint64_t *bits)
{
	size_t seen = 0, paying = 0, step = (owned + PAYS_SAMPLES - 1) / PAYS_SAMPLES;
	int spad = e->o->sampling;
	for (size_t h = 0; h < owned; h += step) {
		ray r;
		size_t near[2 * MAXPAD + 1], slot;
		if (slot_ray(e, sl, h, &r, near, &slot))
			return 1;
		int64_t U0 = slot_first(e, slot);
		if (U0 >= e->g->u0 + (int64_t)e->g->nu)
			continue;
		const colsum *cs[2 * MAXPAD + 1];
		for (int d = -spad; sc && d <= spad; d++)
			cs[d + spad] = align__summary(e, sc, near[d + MAXPAD], r.col[d + MAXPAD]);
		int32_t inside = align__column_live(e, sc ? cs : NULL, (int32_t)U0, bits);
		if (!inside)
			continue; /* no sample: it says nothing */
		seen++;
		paying += (size_t)align__skip_pays(e, bits, inside);
	}
	return 4 * paying >= seen;
}

/* The rays of sl's owned slots into out: column a (ray U0 = g->u0 + a) at
 * out + 4 * nv * (colmap ? colmap[a] : a). */
static int render_owned(const align_slab *sl, const align_volume *vol, const align_tf *tf,
                        const align__tflut *lut, const align__vsum *vs,
                        const align_render_opts *o, const align_base_geom *g, float *out,
                        const int32_t *colmap, size_t h0, size_t h1, atomic_int *pays,
                        align_render_stats *st)
{
	env e;
	int rc = setup(&e, sl, vol, tf, o, g);
	if (rc)
		return rc;
	if (align__tflut_dt(lut) != align__render_lut_dt(o, g))
		return ALIGN_EINVAL; /* a table for another pass */
	e.lut = lut;
	align_render_stats local = {0, 0, 0, 0};
	const align_layout *l = align_slab_layout(sl);
	/* Skipping needs the columns a sample can read: the sampling's pad. */
	int spad = o->sampling, ncols = 2 * spad + 1;
	int skip = o->skip_empty && o->mode == ALIGN_MODE_COMPOSITE && lut->skip;
	sumcache sc;
	e.nb = ((size_t)e.ey + SKIP_ROWS - 1) / SKIP_ROWS;
	e.vs = vs;
	/* One block of scratch: the column march's (per ray C, T, the rows,
	 * the rays still marching), the skip table's bit words, the slab's
	 * summaries. */
	size_t nv = g->nv;
	size_t nd = align__batch_ok(&e) ? (align__batch_bytes(&e, nv) + 7) / 8 : 0;
	/* The volume's quads and ranges when it has them, else the slab's. */
	e.quad = skip ? align__vsum_quads(vs, lut, e.ua, &e.qb) : NULL;
	size_t ns = skip && !e.quad ? align__sumcache_bytes(&e, ncols) : 0;
	e.nw = (e.nb + 63) / 64;
	size_t nbits = skip ? (size_t)e.em * e.nw : 0;
	/* Doubles and bit words, the summaries' pointers and ranges. */
	double *scratch = malloc((nd + nbits) * sizeof(double) + ns + 1);
	if (!scratch)
		return ALIGN_ENOMEM;
	uint64_t *bits = (uint64_t *)(void *)(scratch + nd);
	unsigned char *sums = (unsigned char *)(bits + nbits);
	if (ns)
		align__sumcache_init(&sc, &e, ncols, sums);
	batch bt;
	if (nd) {
		align__batch_init(&bt, &e, nv, scratch);
		e.bt = &bt;
	}
	size_t owned = align_layout_owned(l, align_slab_node(sl));
	if (h1 > owned)
		h1 = owned;
	if (skip && h0 < h1) {
		int p = pays ? atomic_load_explicit(pays, memory_order_relaxed) : -1;
		if (p < 0) {
			p = tables_pay(&e, sl, ns ? &sc : NULL, owned, bits);
			if (pays)
				atomic_store_explicit(pays, p, memory_order_relaxed);
		}
		if (!p)
			skip = 0, ns = 0, e.quad = NULL;
	}
	for (size_t h = h0; h < h1 && rc == 0; h++) {
		ray r;
		size_t near[2 * MAXPAD + 1], slot; /* slot i + sigma*d, for d = -pad..pad */
		if ((rc = slot_ray(&e, sl, h, &r, near, &slot)) != 0)
			break;
		/* Every base column congruent to this slot's intercept mod n; a
		 * slot whose columns the cut leaves out needs no skip table. */
		int64_t first = slot_first(&e, slot), end = g->u0 + (int64_t)g->nu, sn = (int64_t)e.n;
		int kept = !e.ncut;
		for (int64_t U0 = first; !kept && U0 < end; U0 += sn)
			kept = !align__cut_column_away(&e, (int32_t)U0);
		const colsum *cs[2 * MAXPAD + 1];
		for (int d = -spad; ns && kept && d <= spad; d++)
			cs[d + spad] = align__summary(&e, &sc, near[d + MAXPAD], r.col[d + MAXPAD]);
		for (int64_t U0 = first; U0 < end; U0 += sn) {
			r.U0 = (int32_t)U0;
			size_t a = (size_t)(U0 - g->u0);
			if (colmap && colmap[a] < 0) {
				rc = ALIGN_ESTATE; /* align_base_runs() disagrees: cannot happen */
				break;
			}
			float *col = out + 4 * (colmap ? (size_t)colmap[a] : a) * g->nv;
			if ((e.ncut && align__cut_column_away(&e, r.U0)) ||
			    (o->stride > 1 && r.U0 % (int32_t)o->stride)) { /* align_base_fill's */
				memset(col, 0, 4 * g->nv * sizeof *col); /* what its march would write */
				continue;
			}
			if (skip) {
				int32_t inside = align__column_live(&e, ns ? cs : NULL, r.U0, bits);
				e.bits = align__skip_pays(&e, bits, inside) ? bits : NULL;
			}
			cast_column(&e, &r, col, &local);
		}
	}
	free(scratch);
	align__render_stats_add(st, &local);
	return rc;
}

void align__render_stats_add(align_render_stats *a, const align_render_stats *b)
{
	if (!a)
		return;
	a->rays += b->rays;
	a->samples += b->samples;
	a->skipped += b->skipped;
	a->terminated += b->terminated;
}

int align_render_slab(const align_slab *sl, const align_volume *vol, const align_tf *tf,
                      const align_render_opts *o, align_base *b, align_render_stats *st)
{
	if (!sl || !vol || !tf || !o || !b)
		return ALIGN_EINVAL;
	align__tflut *lut = NULL;
	int rc = align__tflut_create(&lut, tf, o, &b->g);
	if (rc == 0)
		rc = render_owned(sl, vol, tf, lut, NULL, o, &b->g, b->rgba, NULL, 0, SIZE_MAX, NULL, st);
	align__tflut_destroy(lut);
	return rc;
}

int align__render_slots(const align_slab *sl, const align_volume *vol, const align_tf *tf,
                        const align__tflut *lut, const align__vsum *vs,
                        const align_render_opts *o, align_base *b, size_t h0, size_t h1,
                        atomic_int *pays, align_render_stats *st)
{
	if (!sl || !vol || !tf || !lut || !o || !b)
		return ALIGN_EINVAL;
	return render_owned(sl, vol, tf, lut, vs, o, &b->g, b->rgba, NULL, h0, h1, pays, st);
}

int align_render_tile(const align_slab *sl, const align_volume *vol, const align_tf *tf,
                      const align_render_opts *o, const align_base_geom *g, float *tile,
                      size_t ncols, align_render_stats *st)
{
	if (!sl || !vol || !tf || !o || !g || (ncols && !tile))
		return ALIGN_EINVAL;
	const align_layout *l = align_slab_layout(sl);
	size_t nr, nc;
	uint32_t *runs = malloc((g->nu ? g->nu : 1) * 2 * sizeof *runs);
	int32_t *colmap = malloc((g->nu ? g->nu : 1) * sizeof *colmap);
	int rc = runs && colmap ? 0 : ALIGN_ENOMEM;
	if (rc == 0)
		rc = align_base_runs(l, align_slab_node(sl), g, runs, g->nu, &nr, &nc);
	if (rc == 0 && nc != ncols)
		rc = ALIGN_EINVAL;
	if (rc == 0) {
		for (size_t a = 0; a < g->nu; a++)
			colmap[a] = -1;
		int32_t k = 0;
		for (size_t j = 0; j < nr; j++)
			for (uint32_t c = 0; c < runs[2 * j + 1]; c++)
				colmap[runs[2 * j] + c] = k++;
		align__tflut *lut = NULL;
		rc = align__tflut_create(&lut, tf, o, g);
		if (rc == 0)
			rc = render_owned(sl, vol, tf, lut, NULL, o, g, tile, colmap, 0, SIZE_MAX, NULL, st);
		align__tflut_destroy(lut);
	}
	free(runs);
	free(colmap);
	return rc;
}
