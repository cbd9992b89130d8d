/*
 * View geometry (align/render.h): where the rays of a view start on the
 * base plane and how they run in voxel space, the default frame size, and
 * the warp from the base plane to the image.
 *
 * The angle the volume is aligned to is the yaw of the ray direction in
 * voxel units, so anisotropic x and z spacing still give exact patterns;
 * when the spacings agree it is the yaw itself, untouched, so that 45
 * degrees stays exactly 45.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define PI 3.14159265358979323846

void align__sincosd(double deg, double *s, double *c)
{
	double r = remainder(deg, 360.0); /* exact */
	if (r == 0) {
		*s = 0, *c = 1;
	} else if (r == 90) {
		*s = 1, *c = 0;
	} else if (r == -90) {
		*s = -1, *c = 0;
	} else if (r == 180 || r == -180) {
		*s = 0, *c = -1;
	} else {
		*s = sin(r * (PI / 180));
		*c = cos(r * (PI / 180));
	}
}

int align__axes(int sector, int *ua, int *ma)
{
	int z = align_sector_major(sector) == ALIGN_MAJOR_Z;
	*ua = z ? 0 : 2;
	*ma = z ? 2 : 0;
	return 0;
}

static int check_view(const align_view_angles *v)
{
	if (!isfinite(v->yaw) || !isfinite(v->pitch) || !isfinite(v->roll))
		return ALIGN_EANGLE;
	if (fabs(v->pitch) > 90)
		return ALIGN_ERANGE;
	return 0;
}

int align_base_geometry(const align_volume *vol, const align_view_angles *view,
                        align_base_geom *g)
{
	if (!vol || !view || !g)
		return ALIGN_EINVAL;
	int rc = check_view(view);
	if (rc)
		return rc;
	if (!vol->nx || !vol->ny || !vol->nz)
		return ALIGN_EDIMS;
	memset(g, 0, sizeof *g);
	g->nx = vol->nx, g->ny = vol->ny, g->nz = vol->nz;
	g->sx = vol->sx, g->sy = vol->sy, g->sz = vol->sz;
	double st, ct, sp, cp;
	align__sincosd(view->yaw, &st, &ct);
	align__sincosd(view->pitch, &sp, &cp);
	double D[3] = {st * cp / vol->sx, sp / vol->sy, ct * cp / vol->sz};
	memcpy(g->dir, D, sizeof D);
	g->yaw_index = vol->sx == vol->sz ? view->yaw
	                                  : atan2(st / vol->sx, ct / vol->sz) * (180 / PI);
	if ((rc = align_yaw_sector(g->yaw_index, &g->sector, &g->slope)) != 0)
		return rc;
	int ua, ma;
	align__axes(g->sector, &ua, &ma);
	size_t dims[3] = {vol->nx, vol->ny, vol->nz};
	double spc[3] = {vol->sx, vol->sy, vol->sz};
	double s = fabs(g->slope), cm = ((double)dims[ma] - 1) / 2, cy = ((double)vol->ny - 1) / 2;
	double eu = (double)dims[ua], em = (double)dims[ma], ey = (double)vol->ny;
	double ulo, uhi, vlo, vhi;
	g->ymajor = fabs(D[1]) > fabs(D[ma]);
	if (!g->ymajor) {
		g->ty = D[1] / D[ma];
		g->front = D[ma] > 0 ? 1 : -1;
		g->step = sqrt(pow(g->slope * spc[ua], 2) + pow(g->ty * spc[1], 2) + spc[ma] * spc[ma]);
		ulo = -1 - s * cm, uhi = eu + s * cm;
		vlo = -1 - fabs(g->ty) * cm, vhi = ey + fabs(g->ty) * cm;
	} else {
		g->ty = D[ma] / D[1];
		g->front = D[1] > 0 ? 1 : -1;
		g->step = sqrt(pow(g->ty * g->slope * spc[ua], 2) + spc[1] * spc[1] +
		               pow(g->ty * spc[ma], 2));
		ulo = -1 - s * (cm + 1), uhi = eu + s * (cm + 1);
		vlo = -1 - fabs(g->ty) * cy, vhi = em + fabs(g->ty) * cy;
	}
	g->u0 = (int32_t)floor(ulo);
	g->v0 = (int32_t)floor(vlo);
	g->nu = (size_t)((int64_t)ceil(uhi) - g->u0 + 1);
	g->nv = (size_t)((int64_t)ceil(vhi) - g->v0 + 1);
	return 0;
}

int align_base_create(align_base **out, const align_base_geom *g)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	size_t cells;
	if (!g || align__mul(g->nu, g->nv, &cells) || align__mul(cells, 4 * sizeof(float), &cells))
		return ALIGN_EINVAL;
	align_base *b = malloc(sizeof *b);
	if (!b)
		return ALIGN_ENOMEM;
	b->g = *g;
	b->rgba = calloc(g->nu * g->nv, 4 * sizeof(float));
	if (!b->rgba) {
		free(b);
		return ALIGN_ENOMEM;
	}
	*out = b;
	return 0;
}

void align_base_destroy(align_base *b)
{
	if (b) {
		free(b->rgba);
		free(b);
	}
}

void align_base_clear(align_base *b)
{
	if (b)
		memset(b->rgba, 0, b->g.nu * b->g.nv * 4 * sizeof(float));
}

/* Columns by owner: the inverse of the slot intercepts of render.c. */
int align_base_runs(const align_layout *l, unsigned q, const align_base_geom *g, uint32_t *runs,
                    size_t cap, size_t *nruns, size_t *ncols)
{
	if (!l || !g || (cap && !runs))
		return ALIGN_EINVAL;
	const align_layout_desc *d = align_layout_desc_of(l);
	if (d->nx != g->nx || d->ny != g->ny || d->nz != g->nz || q >= d->nodes ||
	    g->nu > UINT32_MAX)
		return ALIGN_EMISMATCH;
	/* Which PU owns the slot whose intercept is each residue mod n. */
	size_t n = align_layout_side(l), nr = 0, nc = 0;
	unsigned *own = malloc(n * sizeof *own);
	if (!own)
		return ALIGN_ENOMEM;
	for (size_t i = 0; i < n; i++)
		own[align__intercept(g->sector, i, n, g->nx, g->nz)] = align_layout_owner(l, i);
	int64_t u0 = g->u0, sn = (int64_t)n;
	size_t end = 0; /* one past the last run's last column */
	for (size_t a = 0; a < g->nu; a++) {
		if (own[(((u0 + (int64_t)a) % sn) + sn) % sn] != q)
			continue;
		if (nr > 0 && end == a) {
			if (nr <= cap)
				runs[2 * (nr - 1) + 1]++;
		} else {
			if (nr < cap) {
				runs[2 * nr] = (uint32_t)a;
				runs[2 * nr + 1] = 1;
			}
			nr++;
		}
		end = a + 1;
		nc++;
	}
	free(own);
	if (nruns)
		*nruns = nr;
	if (ncols)
		*ncols = nc;
	return nr > cap ? ALIGN_ERANGE : 0;
}

int align_frame_default_size(const align_volume *vol, size_t *w, size_t *h)
{
	if (!vol || !w || !h)
		return ALIGN_EINVAL;
	double d = sqrt(pow((double)vol->nx * vol->sx, 2) + pow((double)vol->ny * vol->sy, 2) +
	                pow((double)vol->nz * vol->sz, 2));
	if (!(d >= 1) || d > (double)ALIGN_FRAME_MAX_SIDE)
		return ALIGN_EDIMS;
	*w = *h = (size_t)ceil(d);
	return 0;
}

/* Base-plane coordinates of the ray through voxel-space point p. */
static void base_coords(const align_base_geom *g, const double p[3], double *a, double *b)
{
	int ua, ma;
	align__axes(g->sector, &ua, &ma);
	size_t dims[3] = {g->nx, g->ny, g->nz};
	double cm = ((double)dims[ma] - 1) / 2, cy = ((double)g->ny - 1) / 2;
	double U = p[ua] + (cm - p[ma]) * g->slope;
	double V = g->ymajor ? p[ma] + (cy - p[1]) * g->ty : p[1] + (cm - p[ma]) * g->ty;
	*a = U - g->u0;
	*b = V - g->v0;
}

int align_warp(const align_base *b, const align_view_angles *view, double zoom,
               align_frame *f)
{
	if (!b || !view || !f || !f->rgba)
		return ALIGN_EINVAL;
	int rc = check_view(view);
	if (rc)
		return rc;
	if (!isfinite(zoom) || !(zoom > 0))
		return ALIGN_ERANGE;
	align_volume meta;
	memset(&meta, 0, sizeof meta);
	meta.nx = b->g.nx, meta.ny = b->g.ny, meta.nz = b->g.nz;
	meta.sx = b->g.sx, meta.sy = b->g.sy, meta.sz = b->g.sz;
	align_base_geom g;
	if ((rc = align_base_geometry(&meta, view, &g)) != 0)
		return rc;
	if (g.sector != b->g.sector || g.slope != b->g.slope || g.ymajor != b->g.ymajor ||
	    g.ty != b->g.ty || g.u0 != b->g.u0 || g.v0 != b->g.v0)
		return ALIGN_EMISMATCH;
	double st, ct, sp, cp, sr, cr;
	align__sincosd(view->yaw, &st, &ct);
	align__sincosd(view->pitch, &sp, &cp);
	align__sincosd(view->roll, &sr, &cr);
	double r[3] = {ct, 0, -st}, u[3] = {-st * sp, cp, -ct * sp}, R[3], Uv[3];
	for (int i = 0; i < 3; i++) { /* roll turns r toward u */
		R[i] = cr * r[i] + sr * u[i];
		Uv[i] = -sr * r[i] + cr * u[i];
	}
	double spc[3] = {g.sx, g.sy, g.sz};
	double c[3] = {((double)g.nx - 1) / 2, ((double)g.ny - 1) / 2, ((double)g.nz - 1) / 2};
	double hw = ((double)f->w - 1) / 2, hh = ((double)f->h - 1) / 2;
	/* The map from pixel to base-plane coordinates is affine: find it from
	 * three pixels, then step along rows. */
	double a0, b0, ai, bi, aj, bj, p[3];
	for (int k = 0; k < 3; k++)
		p[k] = c[k] + ((-hw) * R[k] + hh * Uv[k]) / zoom / spc[k];
	base_coords(&g, p, &a0, &b0);
	for (int k = 0; k < 3; k++)
		p[k] = c[k] + ((1 - hw) * R[k] + hh * Uv[k]) / zoom / spc[k];
	base_coords(&g, p, &ai, &bi);
	for (int k = 0; k < 3; k++)
		p[k] = c[k] + ((-hw) * R[k] + (hh - 1) * Uv[k]) / zoom / spc[k];
	base_coords(&g, p, &aj, &bj);
	ai -= a0, bi -= b0, aj -= a0, bj -= b0;
	double nu = (double)g.nu, nv = (double)g.nv;
	for (size_t j = 0; j < f->h; j++)
		for (size_t i = 0; i < f->w; i++) {
			double a = a0 + (double)i * ai + (double)j * aj;
			double bb = b0 + (double)i * bi + (double)j * bj;
			float *o = f->rgba + 4 * (j * f->w + i);
			o[0] = o[1] = o[2] = o[3] = 0;
			if (!(a > -1 && bb > -1 && a < nu && bb < nv))
				continue; /* no base ray within reach: transparent */
			double fa = floor(a), fb = floor(bb), wa = a - fa, wb = bb - fb;
			double acc[4] = {0, 0, 0, 0};
			for (int dy = 0; dy < 2; dy++)
				for (int dx = 0; dx < 2; dx++) {
					double w = (dx ? wa : 1 - wa) * (dy ? wb : 1 - wb);
					double ia = fa + dx, ib = fb + dy;
					if (w == 0 || ia < 0 || ib < 0 || ia >= nu || ib >= nv)
						continue;
					const float *s = b->rgba + 4 * ((size_t)ia * g.nv + (size_t)ib);
					for (int k = 0; k < 4; k++)
						acc[k] += w * s[k];
				}
			for (int k = 0; k < 4; k++)
				o[k] = (float)acc[k];
		}
	return 0;
}
