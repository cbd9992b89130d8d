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

struct align__vsum {
	size_t nx, nz, nb;
	int type;
	uint8_t *u8; /* u8: lo, hi per block of each row (x, z) */
	float *f;    /* other types */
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
	free(s);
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

/* Blocks [b0, b0 + n) of plane k: the union over the columns and planes
 * k..k1 of field F (lo8 or lof, of type T) into lo, hi, which start at
 * LO0, HI0. */
#define UNITE(T, F, LO0, HI0)                                                        \
	do {                                                                      \
		for (size_t b = 0; b < n; b++)                                    \
			lo[b] = LO0, hi[b] = HI0;                                 \
		for (int c = 0; c < ncols; c++)                                   \
			for (int32_t kk = k; kk <= k1; kk++) {                    \
				const T *l = cs[c]->F[kk] + b0, *h = l + nb;            \
				for (size_t b = 0; b < n; b++)                    \
					lo[b] = MIN(lo[b], l[b]), hi[b] = MAX(hi[b], h[b]); \
			}                                                         \
	} while (0)

/* The union of ranges is taken in values (the indices are monotonic in
 * them) and mapped to the transfer function's indices once per entry. */
void align__build_live(const env *e, const colsum *const *cs, int ncols, unsigned char *live,
                       uint64_t *bits)
{
	const align__tflut *L = e->lut;
	size_t nb = e->nb;
	for (int32_t k = 0; k < e->em; k++) {
		int32_t k1 = k + 1 < e->em ? k + 1 : k;
		unsigned char *lv = live + (size_t)k * nb;
		uint64_t *w = bits + (size_t)k * e->nw;
		for (size_t b0 = 0; b0 < nb; b0 += 64) {
			size_t n = nb - b0 < 64 ? nb - b0 : 64;
			uint64_t word = 0;
			if (e->type == ALIGN_U8) {
				uint8_t lo[64], hi[64];
				UNITE(uint8_t, lo8, 255, 0);
				for (size_t b = 0; b < n; b++) {
					int on = L->u8hi[hi[b]] > L->u8lo[lo[b]];
					lv[b0 + b] = (unsigned char)on;
					word |= (uint64_t)on << b;
				}
			} else {
				float lo[64], hi[64];
				UNITE(float, lof, INFINITY, -INFINITY);
				for (size_t b = 0; b < n; b++) {
					int on = lo[b] <= hi[b] && L->ext[align__lut_hi_index(L, hi[b])] >
					                                   L->ext[align__lut_lo_index(L, lo[b])];
					lv[b0 + b] = (unsigned char)on;
					word |= (uint64_t)on << b;
				}
			}
			w[b0 / 64] = word;
		}
	}
}
