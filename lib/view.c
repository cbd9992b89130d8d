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
#include <float.h>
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

double align__norm3(double x, double y, double z)
{
	double m = fmax(fabs(x), fmax(fabs(y), fabs(z)));
	if (isnan(x) || isnan(y) || isnan(z))
		return NAN;
	if (m > 0x1p-500 && m < 0x1p500) /* no square leaves the range */
		return sqrt(x * x + y * y + z * z);
	if (m == 0 || isinf(m))
		return m;
	x /= m, y /= m, z /= m;
	return m * sqrt(x * x + y * y + z * z);
}

int align__unit3(const double v[3], double u[3])
{
	double n = align__norm3(v[0], v[1], v[2]), w[3] = {v[0], v[1], v[2]};
	if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]) || !(n > 0))
		return ALIGN_ERANGE;
	if (!(n >= DBL_MIN && n <= DBL_MAX)) { /* subnormal or past DBL_MAX */
		double m = fmax(fabs(v[0]), fmax(fabs(v[1]), fabs(v[2])));
		for (int k = 0; k < 3; k++)
			w[k] = v[k] / m;
		n = align__norm3(w[0], w[1], w[2]);
	}
	for (int k = 0; k < 3; k++)
		u[k] = w[k] / n;
	return 0;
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

/* Positive, finite, and with a finite reciprocal: the ray direction in
 * voxels divides by it. */
static int spacing_ok(double s)
{
	return s > 0 && isfinite(1 / s) && isfinite(s);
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
	if (!spacing_ok(vol->sx) || !spacing_ok(vol->sy) || !spacing_ok(vol->sz))
		return ALIGN_ERANGE;
	memset(g, 0, sizeof *g);
	g->nx = vol->nx, g->ny = vol->ny, g->nz = vol->nz;
	g->sx = vol->sx, g->sy = vol->sy, g->sz = vol->sz;
	double st, ct, sp, cp;
	align__sincosd(view->yaw, &st, &ct);
	align__sincosd(view->pitch, &sp, &cp);
	/* Rays run from the camera, which sits along e, toward the centre. */
	double D[3] = {-st * cp / vol->sx, -sp / vol->sy, -ct * cp / vol->sz};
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
		g->step = align__norm3(g->slope * spc[ua], g->ty * spc[1], spc[ma]);
		ulo = -1 - s * cm, uhi = eu + s * cm;
		vlo = -1 - fabs(g->ty) * cm, vhi = ey + fabs(g->ty) * cm;
	} else {
		g->ty = D[ma] / D[1];
		g->front = D[1] > 0 ? 1 : -1;
		g->step = align__norm3(g->ty * g->slope * spc[ua], spc[1], g->ty * spc[ma]);
		ulo = -1 - s * (cm + 1), uhi = eu + s * (cm + 1);
		vlo = -1 - fabs(g->ty) * cy, vhi = em + fabs(g->ty) * cy;
	}
	/* The world length of a step past DBL_MAX (spacings near it). */
	if (!isfinite(g->step))
		return ALIGN_ERANGE;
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

int align_base_fill(align_base *b, const align_render_opts *o)
{
	if (!b || !o)
		return ALIGN_EINVAL;
	if (o->stride > ALIGN_MAX_STRIDE)
		return ALIGN_ERANGE;
	int64_t k = o->stride, nu = (int64_t)b->g.nu, nv = (int64_t)b->g.nv;
	for (int64_t a = 0; k > 1 && a < nu; a++) {
		int64_t r = ((b->g.u0 + a) % k + k) % k, l = a - r, h = l + k;
		if (!r)
			continue;
		/* (1 - t) L + t H in float, the same on every machine */
		float t = (float)r / (float)k, *c = b->rgba + 4 * a * nv;
		const float *L = l >= 0 ? b->rgba + 4 * l * nv : NULL;
		const float *H = h < nu ? b->rgba + 4 * h * nv : NULL;
		for (int64_t i = 0; i < 4 * nv; i++)
			c[i] = (L ? (1 - t) * L[i] : 0) + (H ? t * H[i] : 0);
	}
	return 0;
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
	double d = align__norm3((double)vol->nx * vol->sx, (double)vol->ny * vol->sy,
	                        (double)vol->nz * vol->sz);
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

/* x pixels in voxels along an axis of spacing s: x / zoom / s as it always
 * was, unless a quotient on the way leaves the range of normal doubles
 * (zoom 1e-300 at spacing 1e300), then x / (zoom s). */
static double to_voxels(double x, double zoom, double s)
{
	double t = x / zoom, q = t / s;
	if (x == 0 || (isfinite(q) && fabs(t) >= DBL_MIN && fabs(q) >= DBL_MIN))
		return q;
	return x / (zoom * s);
}

int align__warp_setup(const align_base *b, const align_view_angles *view, double zoom,
                      const align_frame *f, align__warp_map *m)
{
	if (!b || !view || !f || !f->rgba || !m)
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
	double hw = ((double)f->w - 1) / 2, hh = ((double)f->h - 1) / 2, p[3];
	/* The map from pixel to base-plane coordinates is affine: find it from
	 * three pixels. */
	for (int k = 0; k < 3; k++)
		p[k] = c[k] + to_voxels((-hw) * R[k] + hh * Uv[k], zoom, spc[k]);
	base_coords(&g, p, &m->a0, &m->b0);
	for (int k = 0; k < 3; k++)
		p[k] = c[k] + to_voxels((1 - hw) * R[k] + hh * Uv[k], zoom, spc[k]);
	base_coords(&g, p, &m->ai, &m->bi);
	for (int k = 0; k < 3; k++)
		p[k] = c[k] + to_voxels((-hw) * R[k] + (hh - 1) * Uv[k], zoom, spc[k]);
	base_coords(&g, p, &m->aj, &m->bj);
	m->ai -= m->a0, m->bi -= m->b0, m->aj -= m->a0, m->bj -= m->b0;
	/* A frame whose pixels lie beyond the double range in voxels. */
	if (!isfinite(m->a0) || !isfinite(m->b0) || !isfinite(m->ai) || !isfinite(m->bi) ||
	    !isfinite(m->aj) || !isfinite(m->bj))
		return ALIGN_ERANGE;
	return 0;
}

/* Coordinate x(i) = x0 + i dx of pixel i in a row, as the loops compute it.
 * In float: within an ulp of nu (2^-15 of a ray spacing at 256 rays) of the
 * exact map, far below what the interpolation itself resolves, and half the
 * cost of double. */
static inline float at(float x0, float dx, size_t i)
{
	return x0 + (float)i * dx;
}

/* The first i in [s, e] from which on x(i) has passed c, going the way dx
 * goes (passed upward: x > c, or x >= c when not strict; downward: not
 * that); e if it never does.  x(i) is monotonic (so is rounding): walk from
 * where the exact line crosses c. */
static size_t cross(float x0, float dx, float c, int strict, size_t s, size_t e)
{
	int up = dx > 0;
#define PASSED(i) ((strict ? at(x0, dx, i) > c : at(x0, dx, i) >= c) == up)
	double t = ceil(((double)c - x0) / dx);
	size_t i = !(t > (double)s) ? s : !(t < (double)e) ? e : (size_t)t;
	while (i > s && PASSED(i - 1))
		i--;
	while (i < e && !PASSED(i))
		i++;
	return i;
#undef PASSED
}

/* Narrow [*s, *e) to the pixels with lo < x(i) < hi (lo <= x(i) if closed). */
static void clip(float x0, float dx, float lo, float hi, int closed, size_t *s, size_t *e)
{
	if (*s >= *e)
		return;
	if (dx == 0) {
		if (!((closed ? x0 >= lo : x0 > lo) && x0 < hi))
			*e = *s;
		return;
	}
	size_t tl = cross(x0, dx, lo, !closed, *s, *e), th = cross(x0, dx, hi, 0, *s, *e);
	size_t from = dx > 0 ? tl : th, to = dx > 0 ? th : tl;
	*s = from > *s ? from : *s;
	*e = to < *e ? to : *e;
	if (*e < *s)
		*e = *s;
}

/* Bilinear from the four rays around (fa + wa, fb + wb), t[dx][dy]. */
static inline void blend(const float *restrict t00, const float *restrict t01,
                         const float *restrict t10, const float *restrict t11, float wa,
                         float wb, float *restrict o)
{
	float w00 = (1 - wa) * (1 - wb), w01 = (1 - wa) * wb;
	float w10 = wa * (1 - wb), w11 = wa * wb;
	for (int k = 0; k < 4; k++)
		o[k] = w00 * t00[k] + w01 * t01[k] + w10 * t10[k] + w11 * t11[k];
}

/* A pixel near the base image's edge: rays outside it are transparent. */
static void edge_pixel(const align_base *b, float a, float bb, float *o)
{
	static const float zero[4] = {0, 0, 0, 0};
	size_t nu = b->g.nu, nv = b->g.nv;
	if (!(a > -1 && bb > -1 && a < (float)nu && bb < (float)nv)) {
		memset(o, 0, 4 * sizeof *o); /* no ray within reach */
		return;
	}
	float fa = floorf(a), fb = floorf(bb);
	const float *t[2][2];
	for (int dx = 0; dx < 2; dx++)
		for (int dy = 0; dy < 2; dy++) {
			float ia = fa + (float)dx, ib = fb + (float)dy;
			t[dx][dy] = ia < 0 || ib < 0 || ia >= (float)nu || ib >= (float)nv ? zero
			          : b->rgba + 4 * ((size_t)ia * nv + (size_t)ib);
		}
	blend(t[0][0], t[0][1], t[1][0], t[1][1], a - fa, bb - fb, o);
}

/* Pixels whose rays are all inside, a run at a time: first where they
 * fall (a loop the compiler vectorizes: a whole run, clamped, so that
 * pixels past the run's end and rounding cannot leave the image), then
 * the rays. */
#define RUN 64

static void inside_run(const float *src, size_t nv, float amax, float bmax, float ar,
                       float ai, float br, float bi, size_t i, size_t n, float *out)
{
	int32_t ia[RUN], ib[RUN];
	float wa[RUN], wb[RUN], fi = (float)i;
	for (int k = 0; k < RUN; k++) {
		float a = ar + (fi + (float)k) * ai, bb = br + (fi + (float)k) * bi;
		a = a > 0 ? a : 0;
		a = a < amax ? a : amax;
		bb = bb > 0 ? bb : 0;
		bb = bb < bmax ? bb : bmax;
		ia[k] = (int32_t)a, ib[k] = (int32_t)bb; /* >= 0: floor */
		wa[k] = a - (float)ia[k], wb[k] = bb - (float)ib[k];
	}
	for (size_t k = 0; k < n; k++) {
		const float *t0 = src + 4 * ((size_t)ia[k] * nv + (size_t)ib[k]), *t1 = t0 + 4 * nv;
		blend(t0, t0 + 4, t1, t1 + 4, wa[k], wb[k], out + 4 * k);
	}
}

void align__warp_rows(const align__warp_map *m, const align_base *b, align_frame *f,
                      size_t j0, size_t j1)
{
	size_t w = f->w, nv = b->g.nv;
	float nuf = (float)b->g.nu, nvf = (float)b->g.nv;
	/* The largest coordinates whose four rays are inside. */
	float amax = nextafterf(nuf - 1, 0), bmax = nextafterf(nvf - 1, 0);
	float ai = (float)m->ai, bi = (float)m->bi;
	for (size_t j = j0; j < j1; j++) {
		float *row = f->rgba + 4 * j * w;
		/* Each row steps from its own start, so rows do not depend on
		 * which rows a call was given. */
		float ar = (float)(m->a0 + (double)j * m->aj), br = (float)(m->b0 + (double)j * m->bj);
		/* [s, e): a ray within reach; [is, ie): all four inside. */
		size_t s = 0, e = w;
		clip(ar, ai, -1, nuf, 1, &s, &e);
		clip(br, bi, -1, nvf, 1, &s, &e);
		size_t is = s, ie = e;
		clip(ar, ai, 0, nuf - 1, 0, &is, &ie);
		clip(br, bi, 0, nvf - 1, 0, &is, &ie);
		if (is >= ie)
			is = ie = e;
		memset(row, 0, 4 * s * sizeof *row);
		memset(row + 4 * e, 0, 4 * (w - e) * sizeof *row);
		for (size_t i = s; i < is; i++)
			edge_pixel(b, at(ar, ai, i), at(br, bi, i), row + 4 * i);
		for (size_t i = is; i < ie; i += RUN)
			inside_run(b->rgba, nv, amax, bmax, ar, ai, br, bi, i,
			           ie - i < RUN ? ie - i : RUN, row + 4 * i);
		for (size_t i = ie; i < e; i++)
			edge_pixel(b, at(ar, ai, i), at(br, bi, i), row + 4 * i);
	}
}

int align_warp(const align_base *b, const align_view_angles *view, double zoom,
               align_frame *f)
{
	align__warp_map m;
	int rc = align__warp_setup(b, view, zoom, f, &m);
	if (rc == 0)
		align__warp_rows(&m, b, f, 0, f->h);
	return rc;
}
