/*
 * The column march: all nv rays of one base column at once, sample by
 * sample front to back (render_int.h).
 *
 * With m the marching axis, the rays of a base column share u and m at
 * every sample, and their y differ by whole voxels: the filter's weights
 * along u and m are the same for all of them.  So that part of the filter
 * is done once per row of voxels, into rows A (value) and Gu, Gy, Gm (the
 * gradient), and each ray then blends two neighbouring
 * rows -- shear-warp's slice compositing.  A row block that the skip table
 * marks empty is passed over for all its rays with one test, and rays that
 * are done are stepped over.
 *
 * Every ray is still computed on its own, from its own samples in its own
 * order: the result does not depend on which rays share a call, so frames
 * do not depend on the number of nodes or threads.
 */
#include <math.h>
#include <string.h>
#include "render_int.h"

int align__batch_ok(const env *e)
{
	return !e->g->ymajor && e->o->mode == ALIGN_MODE_COMPOSITE;
}

HOT size_t type_bytes(int type)
{
	return type == ALIGN_U8 ? 1 : type == ALIGN_F32 ? 4 : 2;
}

/* Plane k of column U (unwrapped), through the ray's column pointers. */
HOT const unsigned char *colk(const env *e, const ray *r, int32_t U, int32_t k)
{
	return r->col[U - e->P[k] - r->U0 + MAXPAD] + (size_t)k * e->rowstride;
}

/* d[y] += f * (b[y] - a[y]) for y in [y0, y1]. */
HOT void add_diff(double *d, const unsigned char *a, const unsigned char *b, double f,
                  int32_t y0, int32_t y1, int type)
{
	size_t vb = type_bytes(type);
	for (int32_t y = y0; y <= y1; y++)
		d[y] += f * ((double)load(b + (size_t)y * vb, type) - load(a + (size_t)y * vb, type));
}

/* Column U of plane k with weight w: its values into A on [a0, a1] (for
 * post-classification, or the y differences), its classified values into
 * A4 on [g0, g1] for pre-classification, and its central differences along
 * u and m (one-sided at faces) into Gu, Gm on [g0, g1] when lit. */
HOT void add_column(const env *e, const ray *r, int32_t U, int32_t k, double w, int32_t a0,
                    int32_t a1, int32_t g0, int32_t g1, int type)
{
	const batch *bt = e->bt;
	const unsigned char *p = colk(e, r, U, k);
	size_t vb = type_bytes(type);
	if (e->post || e->lit)
		for (int32_t y = a0; y <= a1; y++)
			bt->A[y] += w * load(p + (size_t)y * vb, type);
	if (!e->post)
		for (int32_t y = g0; y <= g1; y++) {
			double c[4];
			classify(e, load(p + (size_t)y * vb, type), c);
			for (int i = 0; i < 4; i++)
				bt->A4[4 * y + i] += w * c[i];
		}
	if (!e->lit)
		return;
	int32_t a = clampi(U - 1, 0, e->eu - 1), b = clampi(U + 1, 0, e->eu - 1);
	if (b > a)
		add_diff(bt->Gu, colk(e, r, a, k), colk(e, r, b, k), w / ((b - a) * e->spc[0]), g0, g1,
		         type);
	a = clampi(k - 1, 0, e->em - 1), b = clampi(k + 1, 0, e->em - 1);
	if (b > a)
		add_diff(bt->Gm, colk(e, r, U, a), colk(e, r, U, b), w / ((b - a) * e->spc[2]), g0, g1,
		         type);
}

/* The rows rays with Y in [y0, y1] read at a sample on planes k (weight
 * 1 - am) and k + 1 (am), between columns U and U + 1 (au); a weightless
 * plane, column or row is never read, as it may lie past a face. */
HOT void fill_rows(const env *e, const ray *r, int32_t U, double au, int32_t k, double am,
                   int ay_pos, int32_t y0, int32_t y1, int type)
{
	const batch *bt = e->bt;
	int32_t ye = y1 + ay_pos, a0 = y0, a1 = ye;
	if (e->lit) { /* the y differences read a row more each side */
		a0 = y0 > 0 ? y0 - 1 : 0;
		a1 = ye < e->ey - 1 ? ye + 1 : ye;
	}
	if (e->post || e->lit)
		memset(bt->A + a0, 0, (size_t)(a1 - a0 + 1) * sizeof *bt->A);
	if (!e->post)
		memset(bt->A4 + 4 * y0, 0, 4 * (size_t)(ye - y0 + 1) * sizeof *bt->A4);
	if (e->lit) {
		memset(bt->Gu + y0, 0, (size_t)(ye - y0 + 1) * sizeof *bt->Gu);
		memset(bt->Gm + y0, 0, (size_t)(ye - y0 + 1) * sizeof *bt->Gm);
	}
	for (int pk = 0; pk < 2; pk++) {
		double wk = pk ? am : 1 - am;
		if (wk == 0)
			continue;
		add_column(e, r, U, k + pk, wk * (1 - au), a0, a1, y0, ye, type);
		if (au > 0)
			add_column(e, r, U + 1, k + pk, wk * au, a0, a1, y0, ye, type);
	}
	if (!e->lit)
		return;
	/* The y part from the filtered values, one-sided at the faces. */
	const double *A = bt->A;
	double h1 = 1 / e->spc[1], h2 = 1 / (2 * e->spc[1]);
	int32_t i0 = y0 > 0 ? y0 : 1, i1 = ye < e->ey - 1 ? ye : e->ey - 2;
	for (int32_t y = i0; y <= i1; y++)
		bt->Gy[y] = (A[y + 1] - A[y - 1]) * h2;
	if (y0 == 0)
		bt->Gy[0] = e->ey > 1 ? (A[1] - A[0]) * h1 : 0;
	if (ye == e->ey - 1 && e->ey > 1)
		bt->Gy[ye] = (A[ye] - A[ye - 1]) * h1;
}

/* The ray's sample from rows Y and Y + 1 (weight ay). */
HOT void blend(const env *e, int32_t Y, double ay, sample *s)
{
	const batch *bt = e->bt;
	if (!e->post) {
		const double *a = bt->A4 + 4 * Y;
		for (int i = 0; i < 4; i++)
			s->c[i] = ay > 0 ? (1 - ay) * a[i] + ay * a[i + 4] : a[i];
	}
	if (ay > 0) {
		double by = 1 - ay;
		s->v = e->post ? by * bt->A[Y] + ay * bt->A[Y + 1] : 0;
		if (e->lit) {
			s->g[0] = by * bt->Gu[Y] + ay * bt->Gu[Y + 1];
			s->g[1] = by * bt->Gy[Y] + ay * bt->Gy[Y + 1];
			s->g[2] = by * bt->Gm[Y] + ay * bt->Gm[Y + 1];
		}
	} else {
		s->v = e->post ? bt->A[Y] : 0;
		if (e->lit)
			s->g[0] = bt->Gu[Y], s->g[1] = bt->Gy[Y], s->g[2] = bt->Gm[Y];
	}
}

/* The first ray at or after q still marching: next[q] == q for those, and
 * a path to one for the others, halved as it is walked. */
static inline int64_t alive(int32_t *next, int64_t q)
{
	while (next[q] != q) {
		next[q] = next[next[q]];
		q = next[q];
	}
	return q;
}

/* A Fenwick tree over the rays, fen[1..nv]: how many still march. */
static void fen_build(int32_t *fen, const int32_t *next, int64_t nv)
{
	for (int64_t i = 1; i <= nv; i++)
		fen[i] = next[i - 1] == i - 1;
	for (int64_t i = 1; i <= nv; i++) {
		int64_t j = i + (i & -i);
		if (j <= nv)
			fen[j] += fen[i];
	}
}

static void fen_add(int32_t *fen, int64_t nv, int64_t q, int32_t d)
{
	for (int64_t i = q + 1; i <= nv; i += i & -i)
		fen[i] += d;
}

/* Rays below q still marching. */
static int64_t fen_sum(const int32_t *fen, int64_t q)
{
	int64_t n = 0;
	for (int64_t i = q; i > 0; i -= i & -i)
		n += fen[i];
	return n;
}

static inline int ctz64(uint64_t m)
{
#if defined(__GNUC__)
	return __builtin_ctzll(m);
#else
	int n = 0;
	for (; !(m & 1); m >>= 1)
		n++;
	return n;
#endif
}

HOT void march(const env *e, const ray *r, float *out, align_render_stats *st, int type)
{
	const align_base_geom *g = e->g;
	const batch *bt = e->bt;
	int64_t nv = (int64_t)g->nv;
	unsigned K = e->o->samples;
	double s = g->slope, ty = g->ty, um = r->U0 - e->cm * s, invk = 1.0 / K;
	int tri = e->o->sampling == ALIGN_SAMPLE_TRILINEAR;
	int near = e->o->sampling == ALIGN_SAMPLE_NEAREST;
	/* The samples of the column: as the per-ray march clips, with half a
	 * voxel of margin; each ray is clipped along y on its own. */
	double t0 = -0.5, t1 = e->em - 0.5;
	align__clip(um, s, -0.5, e->eu - 0.5, &t0, &t1);
	/* A ray is in play if its y meets [-0.5, ey - 0.5] for some t. */
	double ya = (t0 - e->cm) * ty, yb = (t1 - e->cm) * ty;
	double ylo = (ya < yb ? ya : yb) + g->v0, yhi = (ya < yb ? yb : ya) + g->v0;
	int64_t left = 0;
	for (int64_t q = 0; q < nv; q++) {
		int in = t0 <= t1 && q + yhi >= -0.5 && q + ylo <= e->ey - 0.5;
		bt->next[q] = in ? (int32_t)q : (int32_t)q + 1;
		left += in;
		bt->C[3 * q] = bt->C[3 * q + 1] = bt->C[3 * q + 2] = 0;
		bt->T[q] = 1;
	}
	bt->next[nv] = (int32_t)nv;
	fen_build(bt->fen, bt->next, nv);
	st->rays += (uint64_t)left;
	/* An empty interval can lie near 1e20 at a slope near 0: no sample,
	 * and bounds the casts below can hold. */
	if (!(t0 <= t1))
		t0 = 1, t1 = 0;
	int64_t j0 = (int64_t)ceil(t0 * K), j1 = (int64_t)floor(t1 * K);
	int64_t j = g->front > 0 ? j0 : j1, dj = g->front > 0 ? 1 : -1;
	sample smp = {0, {0, 0, 0, 0}, {0, 0, 0}}; /* blend sets what the pass reads */
	for (int64_t cnt = j1 - j0 + 1; cnt > 0 && left > 0; cnt--, j += dj) {
		double t = (double)j * invk, m = t, u = um + s * m, am = 0, au = 0;
		int32_t k, U;
		if (near) { /* the slot's own voxel of the nearest plane */
			k = (int32_t)ffloor(m + 0.5);
			if (k < 0 || k >= e->em || (U = r->U0 + e->P[k]) < 0 || U >= e->eu)
				continue;
		} else {
			if (!(u >= 0 && u <= e->eu - 1))
				continue;
			if (!tri) {
				k = (int32_t)ffloor(m + 0.5);
				if (k < 0 || k >= e->em)
					continue;
			} else {
				if (!(m >= 0 && m <= e->em - 1))
					continue;
				double fm = ffloor(m);
				k = (int32_t)fm, am = m - fm;
			}
			double fu = ffloor(u);
			U = (int32_t)fu, au = u - fu;
		}
		/* Ray q's row is Y = q + off, the same fraction ay for all (the
		 * nearest row, ay = 0, for nearest sampling). */
		double dy = (t - e->cm) * ty, fdy = ffloor(near ? dy + 0.5 : dy), ay = near ? 0 : dy - fdy;
		int32_t off = (int32_t)fdy + g->v0, last = e->ey - 1 - (ay > 0);
		int64_t q0 = off < 0 ? -(int64_t)off : 0, qn = (int64_t)last - off;
		if (qn > nv - 1)
			qn = nv - 1;
		int32_t kl = clampi((int32_t)ffloor(m), 0, e->em - 1);
		if (q0 > qn)
			continue;
		/* The live row blocks of the rays' rows, by the skip table's bits:
		 * an empty block costs nothing, and what its rays skip is the
		 * count of rays marching less those that took a sample. */
		int64_t before = e->live ? fen_sum(bt->fen, qn + 1) - fen_sum(bt->fen, q0) : 0, taken = 0;
		size_t b0 = (size_t)(q0 + off) / SKIP_ROWS, b1 = (size_t)(qn + off) / SKIP_ROWS;
		for (size_t wi = b0 / 64; wi <= b1 / 64; wi++) {
			uint64_t bm = e->live ? e->bits[(size_t)kl * e->nw + wi] : ~(uint64_t)0;
			if (wi == b0 / 64)
				bm &= ~(uint64_t)0 << (b0 % 64);
			if (wi == b1 / 64 && b1 % 64 != 63)
				bm &= ((uint64_t)1 << (b1 % 64 + 1)) - 1;
			for (; bm; bm &= bm - 1) {
				int64_t blk = (int64_t)(wi * 64) + ctz64(bm);
				int64_t lo = blk * SKIP_ROWS - off, hi = lo + SKIP_ROWS - 1;
				hi = hi > qn ? qn : hi;
				/* The block's rays still marching: rows only as far as they reach. */
				int64_t qs[SKIP_ROWS];
				int nq = 0;
				for (int64_t q = alive(bt->next, lo < q0 ? q0 : lo); q <= hi;
				     q = alive(bt->next, q + 1))
					qs[nq++] = q;
				if (!nq)
					continue;
				fill_rows(e, r, U, au, k, am, ay > 0, (int32_t)(qs[0] + off),
				          (int32_t)(qs[nq - 1] + off), type);
				for (int i = 0; i < nq; i++) {
					int64_t q = qs[i];
					blend(e, (int32_t)(q + off), ay, &smp);
					taken++;
					if (accumulate(e, &smp, bt->C + 3 * q, bt->T + q, st)) {
						bt->next[q] = (int32_t)q + 1, left--;
						fen_add(bt->fen, nv, q, -1);
					}
				}
			}
		}
		st->samples += (uint64_t)taken;
		if (e->live)
			st->skipped += (uint64_t)(before - taken);
	}
	for (int64_t q = 0; q < nv; q++) {
		for (int i = 0; i < 3; i++)
			out[4 * q + i] = (float)bt->C[3 * q + i];
		out[4 * q + 3] = (float)(1 - bt->T[q]);
	}
}

#define MARCH_TYPED(name, T)                                                              \
	static void name(const env *e, const ray *r, float *col, align_render_stats *st) \
	{                                                                                 \
		march(e, r, col, st, T);                                                  \
	}
MARCH_TYPED(march_u8, ALIGN_U8)
MARCH_TYPED(march_u16, ALIGN_U16)
MARCH_TYPED(march_i16, ALIGN_I16)
MARCH_TYPED(march_f32, ALIGN_F32)

void align__march_column(const env *e, const ray *r, float *col, align_render_stats *st)
{
	switch (e->type) {
	case ALIGN_U8: march_u8(e, r, col, st); break;
	case ALIGN_U16: march_u16(e, r, col, st); break;
	case ALIGN_I16: march_i16(e, r, col, st); break;
	default: march_f32(e, r, col, st); break;
	}
}
