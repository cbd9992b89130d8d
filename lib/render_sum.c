/*
 * The skip tables' summaries (render_int.h).
 *
 * A summary holds, per plane k and block b of SKIP_ROWS rows, the range of
 * values there -- rows one past the block on each side, for interpolation
 * -- as the transfer function's interval indices.  A cell is one voxel row
 * (x, all y, z) of the volume, moved whole by the shears: so its ranges can
 * be taken from the slab each frame, or once per volume (align__vsum) and
 * looked up by the voxel row the cell shows.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "render_int.h"

#define MIN(a, b) ((a) < (b) ? (a) : (b))
#define MAX(a, b) ((a) > (b) ? (a) : (b))

/* Rows [*y0, *y1] of block b, of ny rows. */
static void block_rows(size_t b, int32_t ny, int32_t *y0, int32_t *y1)
{
	*y0 = (int32_t)(b * SKIP_ROWS) - 1, *y1 = (int32_t)((b + 1) * SKIP_ROWS);
	*y0 = *y0 < 0 ? 0 : *y0;
	*y1 = *y1 > ny - 1 ? ny - 1 : *y1;
}

/* Ranges of a row p of ny u8 values into lo, hi: minima and maxima over
 * windows of 2, 4 and 8 rows, each a pass the compiler vectorizes, and a
 * block's rows are then two windows.  w: 4 * ny bytes. */
static void ranges_u8(const uint8_t *p, int32_t ny, size_t nb, uint8_t *lo, uint8_t *hi,
                      uint8_t *w)
{
	uint8_t *lo2 = w, *hi2 = w + ny, *lo8 = w + 2 * (size_t)ny, *hi8 = w + 3 * (size_t)ny;
	for (int32_t y = 0; y + 1 < ny; y++)
		lo2[y] = MIN(p[y], p[y + 1]), hi2[y] = MAX(p[y], p[y + 1]);
	for (int32_t y = 0; y + 3 < ny; y++)
		lo8[y] = MIN(lo2[y], lo2[y + 2]), hi8[y] = MAX(hi2[y], hi2[y + 2]);
	for (int32_t y = 0; y + 7 < ny; y++)
		lo8[y] = MIN(lo8[y], lo8[y + 4]), hi8[y] = MAX(hi8[y], hi8[y + 4]);
	for (size_t b = 0; b < nb; b++) {
		int32_t y0, y1;
		block_rows(b, ny, &y0, &y1);
		if (y1 - y0 >= 7) { /* [y0, y0 + 7] and [y1 - 1, y1] */
			lo[b] = MIN(lo8[y0], lo2[y1 - 1]);
			hi[b] = MAX(hi8[y0], hi2[y1 - 1]);
		} else { /* a short block at the last face */
			lo[b] = hi[b] = p[y0];
			for (int32_t y = y0 + 1; y <= y1; y++)
				lo[b] = MIN(lo[b], p[y]), hi[b] = MAX(hi[b], p[y]);
		}
	}
}

/* The same for any type, voxels vb bytes apart.  NaN compares false both
 * ways, so it never enters a range: a NaN sample is transparent anyway.  A
 * block of NaN alone stays an empty range (lo > hi). */
static void ranges_any(const unsigned char *p, int type, size_t vb, int32_t ny, size_t nb,
                       float *lo, float *hi)
{
	for (size_t b = 0; b < nb; b++) {
		int32_t y0, y1;
		block_rows(b, ny, &y0, &y1);
		float l = INFINITY, h = -INFINITY;
		for (int32_t y = y0; y <= y1; y++) {
			float v = load(p + (size_t)y * vb, type);
			l = v < l ? v : l;
			h = v > h ? v : h;
		}
		lo[b] = l, hi[b] = h;
	}
}

/* Skip quads of one pair of marching axes (u along x, m along z, or u along
 * z, m along x): per plane k and column U of the volume, the live bits of
 * the row blocks over cells U, U + 1 of planes k, k + 1 (clamped at the
 * faces) -- the hull every sample between them reconstructs from.  qb
 * bytes a quad, at (k eu + U) qb. */
typedef struct quads {
	unsigned char *bits;
	size_t eu, em;
	int built;
} quads;

static unsigned popcount64(uint64_t w)
{
#if defined(__GNUC__)
	return (unsigned)__builtin_popcountll(w);
#else
	unsigned n = 0;
	for (; w; w &= w - 1)
		n++;
	return n;
#endif
}

/* Skipping pays when at least an eighth of the blocks are empty: bench
 * speed's semi-transparent scene, 1.5% of its samples skipped, marched 6%
 * slower with its tables than without (10% more instructions); its
 * iso-like scene skips three quarters. */
static int pays(size_t live, size_t total)
{
	return 8 * (total - live) >= total;
}

struct align__vsum {
	size_t nx, nz, nb;
	int type;
	uint8_t *u8; /* u8: lo, hi per block of each row (x, z) */
	float *f;    /* other types */
	size_t qb;   /* bytes per quad: 1, 2, 4, or 8 per 64 blocks */
	quads q[2];  /* u along x, along z */
	/* The emptiness the quads were built for (what align__tflut_create
	 * derives it from). */
	int keyed, skip;
	double lo, hi, scale;
	uint16_t ext[LUT_BINS + 3];
};

int align__vsum_create(align__vsum **out, const align_volume *v)
{
	if (!out || !v || !v->data)
		return ALIGN_EINVAL;
	align__vsum *s = calloc(1, sizeof *s);
	if (!s)
		return ALIGN_ENOMEM;
	s->nx = v->nx, s->nz = v->nz, s->type = v->type;
	s->nb = (v->ny + SKIP_ROWS - 1) / SKIP_ROWS;
	s->qb = s->nb <= 8 ? 1 : s->nb <= 16 ? 2 : s->nb <= 32 ? 4 : 8 * ((s->nb + 63) / 64);
	size_t rows = v->nx * v->nz, vb = align_type_size(v->type);
	int32_t ny = (int32_t)v->ny;
	unsigned char *row = malloc(v->ny * vb + 4 * v->ny);
	if (v->type == ALIGN_U8)
		s->u8 = malloc(rows * s->nb * 2);
	else
		s->f = malloc(rows * s->nb * 2 * sizeof *s->f);
	if (!row || (!s->u8 && !s->f)) {
		free(row);
		align__vsum_destroy(s);
		return ALIGN_ENOMEM;
	}
	const unsigned char *d = v->data;
	for (size_t z = 0; z < v->nz; z++)
		for (size_t x = 0; x < v->nx; x++) {
			/* Gather the row along y: the volume is x fastest. */
			for (size_t y = 0; y < v->ny; y++)
				memcpy(row + y * vb, d + (x + v->nx * (y + v->ny * z)) * vb, vb);
			size_t at = (z * v->nx + x) * s->nb * 2;
			if (s->u8)
				ranges_u8(row, ny, s->nb, s->u8 + at, s->u8 + at + s->nb, row + v->ny);
			else
				ranges_any(row, v->type, vb, ny, s->nb, s->f + at, s->f + at + s->nb);
		}
	free(row);
	*out = s;
	return 0;
}

void align__vsum_destroy(align__vsum *s)
{
	if (!s)
		return;
	free(s->u8);
	free(s->f);
	free(s->q[0].bits);
	free(s->q[1].bits);
	free(s);
}

/* Word wi of quad p (qb bytes). */
static inline uint64_t quad_word(const unsigned char *p, size_t qb, size_t wi)
{
	switch (qb) {
	case 1: return p[0];
	case 2: { uint16_t v; memcpy(&v, p, 2); return v; }
	case 4: { uint32_t v; memcpy(&v, p, 4); return v; }
	default: { uint64_t v; memcpy(&v, p + 8 * wi, 8); return v; }
	}
}

static inline void quad_put(unsigned char *p, size_t qb, size_t wi, uint64_t w)
{
	switch (qb) {
	case 1: p[0] = (uint8_t)w; break;
	case 2: { uint16_t v = (uint16_t)w; memcpy(p, &v, 2); break; }
	case 4: { uint32_t v = (uint32_t)w; memcpy(p, &v, 4); break; }
	default: memcpy(p + 8 * wi, &w, 8); break;
	}
}

/* Blocks [b0, b0 + cnt) of the union of n cells' ranges (each a pointer
 * to nb minima and then nb maxima, u8 or float): bit b whether the
 * transfer function is live over block b0 + b's range. */
static uint64_t unite_word(const align__tflut *L, int u8, const void *const *cell, int n,
                           size_t nb, size_t b0, size_t cnt)
{
	uint64_t word = 0;
	if (u8) {
		uint8_t lo[64], hi[64];
		for (size_t b = 0; b < cnt; b++)
			lo[b] = 255, hi[b] = 0;
		for (int i = 0; i < n; i++) {
			const uint8_t *l = (const uint8_t *)cell[i] + b0, *h = l + nb;
			for (size_t b = 0; b < cnt; b++)
				lo[b] = MIN(lo[b], l[b]), hi[b] = MAX(hi[b], h[b]);
		}
		for (size_t b = 0; b < cnt; b++)
			word |= (uint64_t)(L->u8hi[hi[b]] > L->u8lo[lo[b]]) << b;
		return word;
	}
	float lo[64], hi[64];
	for (size_t b = 0; b < cnt; b++)
		lo[b] = INFINITY, hi[b] = -INFINITY;
	for (int i = 0; i < n; i++) {
		const float *l = (const float *)cell[i] + b0, *h = l + nb;
		for (size_t b = 0; b < cnt; b++)
			lo[b] = MIN(lo[b], l[b]), hi[b] = MAX(hi[b], h[b]);
	}
	for (size_t b = 0; b < cnt; b++) {
		int on = lo[b] <= hi[b] && L->ext[align__lut_hi_index(L, hi[b])] >
		                               L->ext[align__lut_lo_index(L, lo[b])];
		word |= (uint64_t)on << b;
	}
	return word;
}

/* Cell (u, m) of the volume's ranges, u along x when ux. */
static const void *vsum_cell(const align__vsum *s, int ux, size_t u, size_t m)
{
	size_t at = (ux ? m * s->nx + u : u * s->nx + m) * s->nb * 2;
	return s->u8 ? (const void *)(s->u8 + at) : (const void *)(s->f + at);
}

/* Every quad of q from the volume's ranges (u along x when ux). */
static void build_quads(const align__vsum *s, quads *q, int ux, const align__tflut *L)
{
	size_t nb = s->nb;
	for (size_t k = 0; k < q->em; k++)
		for (size_t U = 0; U < q->eu; U++) {
			size_t kk[2] = {k, k + 1 < q->em ? k + 1 : k};
			size_t uu[2] = {U, U + 1 < q->eu ? U + 1 : U};
			const void *cell[4];
			for (int i = 0; i < 4; i++)
				cell[i] = vsum_cell(s, ux, uu[i & 1], kk[i >> 1]);
			unsigned char *out = q->bits + (k * q->eu + U) * s->qb;
			for (size_t b0 = 0; b0 < nb; b0 += 64) {
				uint64_t w = unite_word(L, s->u8 != NULL, cell, 4, nb, b0,
				                        MIN(nb - b0, 64));
				quad_put(out, s->qb, b0 / 64, w);
			}
		}
	q->built = 1;
}

static int same_emptiness(const align__vsum *s, const align__tflut *L)
{
	return s->keyed && s->skip == L->skip && s->lo == L->lo && s->hi == L->hi &&
	       s->scale == L->scale && !memcmp(s->ext, L->ext, sizeof s->ext);
}

int align__vsum_prepare(align__vsum *s, const align__tflut *L, int sector)
{
	if (!s || !L)
		return ALIGN_EINVAL;
	if (!same_emptiness(s, L)) {
		s->q[0].built = s->q[1].built = 0;
		s->skip = L->skip, s->lo = L->lo, s->hi = L->hi, s->scale = L->scale;
		memcpy(s->ext, L->ext, sizeof s->ext);
		s->keyed = 1;
	}
	int ua, ma;
	align__axes(sector, &ua, &ma);
	quads *q = &s->q[ua != 0];
	if (q->built || !L->skip)
		return 0;
	q->eu = ua == 0 ? s->nx : s->nz, q->em = ua == 0 ? s->nz : s->nx;
	if (!q->bits && !(q->bits = malloc(q->eu * q->em * s->qb + 1)))
		return ALIGN_ENOMEM;
	build_quads(s, q, ua == 0, L);
	return 0;
}

const unsigned char *align__vsum_quads(const align__vsum *s, const align__tflut *L, int ua,
                                       size_t *qb)
{
	if (!s || !same_emptiness(s, L) || !s->q[ua != 0].built)
		return NULL;
	*qb = s->qb;
	return s->q[ua != 0].bits;
}

/* Plane kl's samples have m in [kl, kl + 1) (from -0.5 at the first face);
 * as u = um + slope m is monotonic in m, also in floating point, its floor
 * spans what the two ends give: the quads [*a, *b] hold every cell such a
 * sample reads (a nearest one reads the slot's voxel of plane kl or kl + 1). */
static void quad_span(const env *e, int32_t U0, double um, int32_t kl, int32_t *a, int32_t *b)
{
	if (e->o->sampling == ALIGN_SAMPLE_NEAREST) {
		/* Quads [a, b] cover the cells c1 .. c2 inside the volume: one
		 * inside at a face is still read (clamping a quad's start after
		 * its end, as this once did, lost it and skipped live samples). */
		int32_t c1 = U0 + e->P[kl], c2 = U0 + e->P[kl + 1 < e->em ? kl + 1 : kl];
		int32_t lo = MAX(MIN(c1, c2), 0), hi = MIN(MAX(c1, c2), e->eu - 1);
		if (lo > hi) {
			*a = 1, *b = 0;
			return;
		}
		*a = lo, *b = MAX(lo, hi - 1);
	} else {
		double m0 = kl > 0 ? kl : -0.5;
		double u1 = um + e->g->slope * m0, u2 = um + e->g->slope * (kl + 1.0);
		double lo = MIN(u1, u2), hi = MAX(u1, u2);
		if (!(hi >= 0 && lo <= e->eu - 1)) { /* no sample: the ray is outside */
			*a = 1, *b = 0;
			return;
		}
		*a = lo > 0 ? (int32_t)ffloor(lo) : 0;
		*b = hi < e->eu - 1 ? (int32_t)ffloor(hi) : e->eu - 1;
	}
	*a = MAX(*a, 0), *b = MIN(*b, e->eu - 1);
}

/* Cell (U, k) of base column U0: from the slab's summaries cs, the
 * columns within spad of the slot's (NULL past them: no sample reads it),
 * or from the volume's ranges. */
static const void *column_cell(const env *e, const colsum *const *cs, int spad, int32_t U0,
                               int32_t U, int32_t k)
{
	int32_t d = U - e->P[k] - U0;
	if (d < -spad || d > spad)
		return NULL;
	if (!cs)
		return vsum_cell(e->vs, e->ua == 0, (size_t)U, (size_t)k);
	return e->type == ALIGN_U8 ? (const void *)cs[d + spad]->lo8[k]
	                           : (const void *)cs[d + spad]->lof[k];
}

/* The skip table of base column U0 into bits: per plane kl, the union of
 * the live bits of the quads [a, b] its samples read, each quad's cells
 * those within the sampling's reach of the slot (a cell further off is
 * read by no sample).  A quad whose four cells are all in reach comes from
 * the volume's quads (e->quad) when there are any; the others are united
 * here, from cs (the slab's summaries) or the volume's ranges: the same
 * decisions either way. */
int32_t align__column_live(const env *e, const colsum *const *cs, int32_t U0, uint64_t *bits)
{
	double um = U0 - e->cm * e->g->slope;
	int spad = e->o->sampling, u8 = e->type == ALIGN_U8;
	int32_t inside = 0;
	for (int32_t k = 0; k < e->em; k++) {
		int32_t a, b, k1 = k + 1 < e->em ? k + 1 : k;
		quad_span(e, U0, um, k, &a, &b);
		inside += a <= b;
		const unsigned char *row = e->quad ? e->quad + (size_t)k * (size_t)e->eu * e->qb : NULL;
		for (size_t wi = 0; wi < e->nw; wi++)
			bits[(size_t)k * e->nw + wi] = 0;
		int32_t lo = MAX(U0 + e->P[k], U0 + e->P[k1]) - spad;  /* all cells in reach */
		int32_t hi = MIN(U0 + e->P[k], U0 + e->P[k1]) + spad;
		for (int32_t U = a; U <= b; U++) {
			int32_t U1 = U + 1 < e->eu ? U + 1 : U;
			if (row && U >= lo && U1 <= hi) {
				for (size_t wi = 0; wi < e->nw; wi++)
					bits[(size_t)k * e->nw + wi] |=
					    quad_word(row + (size_t)U * e->qb, e->qb, wi);
				continue;
			}
			const void *all[4] = {column_cell(e, cs, spad, U0, U, k),
			                      column_cell(e, cs, spad, U0, U1, k),
			                      column_cell(e, cs, spad, U0, U, k1),
			                      column_cell(e, cs, spad, U0, U1, k1)};
			const void *cell[4];
			int n = 0;
			for (int i = 0; i < 4; i++)
				if (all[i])
					cell[n++] = all[i];
			for (size_t wi = 0; wi < e->nw; wi++) {
				size_t b0 = 64 * wi;
				if (n)
					bits[(size_t)k * e->nw + wi] |=
					    unite_word(e->lut, u8, cell, n, e->nb, b0, MIN(e->nb - b0, 64));
			}
		}
	}
	return inside;
}

/* A column's summary: per plane, pointers to its block ranges, into the
 * volume's table for cells inside the volume and into the entry's own
 * storage, taken from the slab, for the others (the torus's spare slots). */
static void summarize(const env *e, size_t slot, const unsigned char *col, colsum *cs,
                      const sumcache *sc)
{
	const align__vsum *vs = e->vs;
	size_t nb = e->nb;
	int32_t ic = -1;
	if (vs && vs->nb == nb && vs->type == e->type)
		ic = (int32_t)align__intercept(e->g->sector, slot, e->n, e->g->nx, e->g->nz);
	for (int32_t k = 0; k < e->em; k++) {
		int64_t u = -1;
		if (ic >= 0) {
			u = ((int64_t)ic + e->P[k]) % (int64_t)e->n;
			u += u < 0 ? (int64_t)e->n : 0;
			u = u < e->eu ? u : -1;
		}
		size_t row = 0;
		if (u >= 0) {
			size_t x = e->ua == 0 ? (size_t)u : (size_t)k, z = e->ua == 0 ? (size_t)k : (size_t)u;
			row = (z * vs->nx + x) * nb * 2;
		}
		const unsigned char *p = col + (size_t)k * e->rowstride;
		if (e->type == ALIGN_U8) {
			uint8_t *own = cs->own8 + (size_t)k * 2 * nb;
			if (u >= 0)
				cs->lo8[k] = vs->u8 + row;
			else
				ranges_u8(p, e->ey, nb, own, own + nb, sc->w), cs->lo8[k] = own;
		} else {
			float *own = cs->ownf + (size_t)k * 2 * nb;
			if (u >= 0)
				cs->lof[k] = vs->f + row;
			else
				ranges_any(p, e->type, e->vb, e->ey, nb, own, own + nb), cs->lof[k] = own;
		}
	}
}

size_t align__sumcache_bytes(const env *e, int ncols)
{
	size_t em = (size_t)e->em, per = em * sizeof(void *) + em * 2 * e->nb * sizeof(float);
	return (size_t)(ncols + 1) * per + 4 * (size_t)e->ey;
}

void align__sumcache_init(sumcache *sc, const env *e, int ncols, void *mem)
{
	size_t em = (size_t)e->em, nb = e->nb;
	memset(sc, 0, sizeof *sc);
	sc->count = ncols + 1;
	unsigned char *m = mem; /* pointers first: mem is aligned for them */
	for (int c = 0; c < sc->count; c++, m += em * sizeof(void *)) {
		sc->col[c].lo8 = (const uint8_t **)(void *)m;
		sc->col[c].lof = (const float **)(void *)m;
		sc->slot[c] = (size_t)-1;
	}
	for (int c = 0; c < sc->count; c++, m += em * 2 * nb * sizeof(float)) {
		sc->col[c].ownf = (float *)(void *)m;
		sc->col[c].own8 = m;
	}
	sc->w = m;
}

const colsum *align__summary(const env *e, sumcache *sc, size_t slot, const unsigned char *col)
{
	int victim = 0;
	for (int i = 0; i < sc->count; i++) {
		if (sc->slot[i] == slot) {
			sc->used[i] = ++sc->clock;
			return &sc->col[i];
		}
		if (sc->used[i] < sc->used[victim])
			victim = i;
	}
	sc->slot[victim] = slot;
	sc->used[victim] = ++sc->clock;
	summarize(e, slot, col, &sc->col[victim], sc);
	return &sc->col[victim];
}

int align__skip_pays(const env *e, const uint64_t *bits, int32_t inside)
{
	size_t live = 0;
	for (size_t i = 0; i < (size_t)e->em * e->nw; i++)
		live += popcount64(bits[i]);
	return pays(live, (size_t)inside * e->nb);
}
