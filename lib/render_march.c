/*
 * The column march: all nv rays of one base column at once, sample by
 * sample front to back (render_int.h).
 *
 * With m the marching axis, the rays of a base column share u and m at
 * every sample, and their y differ by whole voxels: the filter's weights
 * along u and m are the same for all of them.  So that part of the filter
 * is done once per row of voxels, into rows A (value) and Gu, Gy, Gm (the
 * gradient), and each ray then blends two neighbouring
 * rows -- shear-warp's slice compositing.  The rows of consecutive rays
 * still marching are filled, blended and shaded together, in loops over
 * rows of floats that the compiler vectorizes; then each ray classifies
 * and composites its own sample.  Row blocks that the skip table marks
 * empty are passed over with one test, and rays that are done are dropped
 * from the list of rays still marching.  MIP marches the same way, each
 * ray keeping its largest sample (in T, which it does not need).
 *
 * Every ray is still computed on its own, from its own samples in its own
 * order: a row's values depend on the row alone, not on which rows were
 * filled with it, so the result does not depend on which rays share a
 * call, and frames do not depend on the number of nodes or threads.
 *
 * The Makefile compiles this file once for each instruction set the
 * march runs on (render_batch.c chooses): ALIGN_MARCH_ISA names its
 * entry, align__march_<ISA>.  Every one does the same operations in the
 * same order, with no fused multiply-adds (-ffp-contract=off), so
 * they give the same bits.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include "render_int.h"

ALWAYS_INLINE size_t type_bytes(int type)
{
	return type == ALIGN_U8 ? 1 : type == ALIGN_F32 ? 4 : 2;
}

/* Plane k of column U (unwrapped), through the ray's column pointers. */
ALWAYS_INLINE const unsigned char *colk(const env *e, const ray *r, int32_t U, int32_t k)
{
	return r->col[U - e->P[k] - r->U0 + MAXPAD] + (size_t)k * e->rowstride;
}

/* What one sample position of the column reads: up to four (plane,
 * column) terms with their weights, and the central differences along u
 * and m at each, as pairs of columns (b - a) with a factor. */
typedef struct terms {
	int n, nu, nm;
	const unsigned char *p[4];
	float w[4];
	const unsigned char *ua[4], *ub[4], *ma[4], *mb[4];
	float fu[4], fm[4];
	float au, am;  /* the weights of the next column and plane, for lerps */
} terms;

/* The terms of planes k (weight 1 - am) and k + 1 (am), columns U (1 - au)
 * and U + 1 (au); a weightless plane or column is never read, as it may
 * lie past a face. */
static void make_terms(const env *e, const ray *r, int32_t U, double au, int32_t k, double am,
                       terms *t)
{
	t->n = t->nu = t->nm = 0;
	t->au = (float)au, t->am = (float)am;
	for (int pk = 0; pk < 2; pk++) {
		double wk = pk ? am : 1 - am;
		if (wk == 0)
			continue;
		for (int pu = 0; pu < 2; pu++) {
			double w = wk * (pu ? au : 1 - au);
			if (pu && !(au > 0))
				continue;
			int32_t Uc = U + pu, kc = k + pk;
			t->p[t->n] = colk(e, r, Uc, kc);
			t->w[t->n++] = (float)w;
			if (!e->lit)
				continue;
			int32_t a = clampi(Uc - 1, 0, e->eu - 1), b = clampi(Uc + 1, 0, e->eu - 1);
			if (b > a) {
				t->ua[t->nu] = colk(e, r, a, kc), t->ub[t->nu] = colk(e, r, b, kc);
				t->fu[t->nu++] = (float)(w * e->hu[b - a]);
			}
			a = clampi(kc - 1, 0, e->em - 1), b = clampi(kc + 1, 0, e->em - 1);
			if (b > a) {
				t->ma[t->nm] = colk(e, r, Uc, a), t->mb[t->nm] = colk(e, r, Uc, b);
				t->fm[t->nm++] = (float)(w * e->hm[b - a]);
			}
		}
	}
}

/* d[y] = sum of w[i] * p[i][y], or with b, of w[i] * (b[i][y] - p[i][y]),
 * over n terms, for y in [y0, y1]: n and type constants, so that the loop
 * over rows vectorizes. */
ALWAYS_INLINE void rows_n(float *restrict d, const unsigned char *const *p,
                          const unsigned char *const *b,
                          const float *w, int n, int32_t y0, int32_t y1, int type)
{
	size_t vb = type_bytes(type);
	const unsigned char *p0 = p[0], *p1 = p[n > 1], *p2 = p[2 * (n > 2)], *p3 = p[3 * (n > 3)];
	const unsigned char *b0 = b ? b[0] : p0, *b1 = b ? b[n > 1] : p1;
	const unsigned char *b2 = b ? b[2 * (n > 2)] : p2, *b3 = b ? b[3 * (n > 3)] : p3;
	float w0 = w[0], w1 = w[n > 1], w2 = w[2 * (n > 2)], w3 = w[3 * (n > 3)];
	for (int32_t y = y0; y <= y1; y++) {
		size_t o = (size_t)y * vb;
#define TERM(pp, bb) (b ? load(bb + o, type) - load(pp + o, type) : load(pp + o, type))
		float s = w0 * TERM(p0, b0);
		if (n > 1)
			s += w1 * TERM(p1, b1);
		if (n > 2)
			s += w2 * TERM(p2, b2);
		if (n > 3)
			s += w3 * TERM(p3, b3);
#undef TERM
		d[y] = s;
	}
}

/* The value rows of t's terms as lerps, a + f (b - a): equal voxels give
 * their value exactly, where weights that add up to 1 only nearly would
 * not (a transfer function stepping at that value would see it below).
 * n: 1, 2 (a lerp by the only fraction there is) or 4. */
ALWAYS_INLINE void value_rows_n(float *restrict d, const terms *t, int n, int32_t y0, int32_t y1,
                                int type)
{
	size_t vb = type_bytes(type);
	const unsigned char *p0 = t->p[0], *p1 = t->p[n > 1], *p2 = t->p[2 * (n > 2)];
	const unsigned char *p3 = t->p[3 * (n > 3)];
	float f = n == 2 ? t->w[1] : t->au, g = t->am;
	for (int32_t y = y0; y <= y1; y++) {
		size_t o = (size_t)y * vb;
		float a = load(p0 + o, type);
		if (n > 1)
			a += f * (load(p1 + o, type) - a);
		if (n > 2) {
			float b = load(p2 + o, type);
			b += f * (load(p3 + o, type) - b);
			a += g * (b - a);
		}
		d[y] = a;
	}
}

ALWAYS_INLINE void value_rows(float *d, const terms *t, int32_t y0, int32_t y1, int type)
{
	switch (t->n) {
	case 1: value_rows_n(d, t, 1, y0, y1, type); break;
	case 2: value_rows_n(d, t, 2, y0, y1, type); break;
	default: value_rows_n(d, t, 4, y0, y1, type); break;
	}
}

ALWAYS_INLINE void rows(float *d, const unsigned char *const *p, const unsigned char *const *b,
                        const float *w, int n, int32_t y0, int32_t y1, int type)
{
	switch (n) {
	case 0: memset(d + y0, 0, (size_t)(y1 - y0 + 1) * sizeof *d); break;
	case 1: rows_n(d, p, b, w, 1, y0, y1, type); break;
	case 2: rows_n(d, p, b, w, 2, y0, y1, type); break;
	case 3: rows_n(d, p, b, w, 3, y0, y1, type); break;
	default: rows_n(d, p, b, w, 4, y0, y1, type); break;
	}
}

/* The pre-classified rows: A4 = sum of w[i] * classify(p[i][y]), over n
 * terms (a constant for u8 voxels, whose classification is a table row:
 * then a row is a few vector operations). */
ALWAYS_INLINE void rows_classified_n(const env *e, const terms *t, int n, int32_t y0, int32_t y1,
                                     int type)
{
	float *A4 = e->bt->A4;
	size_t vb = type_bytes(type);
	for (int32_t y = y0; y <= y1; y++) {
		float s[4] = {0, 0, 0, 0};
		for (int i = 0; i < n; i++) {
			float c[4];
			if (type == ALIGN_U8) /* the same values, tabulated */
				memcpy(c, e->lut->u8c[t->p[i][y]], sizeof c);
			else
				lut_at(e->lut, load(t->p[i] + (size_t)y * vb, type), c);
			for (int k = 0; k < 4; k++)
				s[k] += t->w[i] * c[k];
		}
		memcpy(A4 + 4 * (size_t)y, s, sizeof s);
	}
}

ALWAYS_INLINE void rows_classified(const env *e, const terms *t, int32_t y0, int32_t y1, int type)
{
	/* A position's terms are 1, 2 or 4 (make_terms). */
	if (type != ALIGN_U8)
		rows_classified_n(e, t, t->n, y0, y1, type);
	else if (t->n == 1)
		rows_classified_n(e, t, 1, y0, y1, type);
	else if (t->n == 2)
		rows_classified_n(e, t, 2, y0, y1, type);
	else
		rows_classified_n(e, t, 4, y0, y1, type);
}

/* d[y] = d[y] + ay (d[y + 1] - d[y]) on [y0, y1], in place (ascending). */
ALWAYS_INLINE void lerp_rows(float *restrict d, int32_t y0, int32_t y1, float ay)
{
	for (int32_t y = y0; y <= y1; y++)
		d[y] = d[y] + ay * (d[y + 1] - d[y]);
}

#if defined(__GNUC__)
#define NOINLINE __attribute__((noinline))
#else
#define NOINLINE
#endif
/* spec_powf() of x in [0, 1] (the same bits), in a form whose lookup
 * vectorizes. */
ALWAYS_INLINE float spec_at(const float *spec, float x)
{
	float f = x * SPEC_BINS;
	int32_t i = (int32_t)f;
	i = i < SPEC_BINS - 1 ? i : SPEC_BINS - 1;
	float t = f - (float)i;
	return spec[i] + t * (spec[i + 1] - spec[i]);
}

/* One light's part of light_rows() for one row: |N.L| into *D, and the
 * specular term. */
ALWAYS_INLINE float light_term(float gu, float gy, float gm, float R, float W, float Lu, float Ly,
                               float Lm, float Hu, float Hy, float Hm, const float *spec,
                               float *D)
{
	float dl = fabsf(gu * Lu + gy * Ly + gm * Lm) * R;
	float nh = fabsf(gu * Hu + gy * Hy + gm * Hm) * R;
	/* h is never NaN, so h times 0 is 0: a product, not a choice, keeps the
	 * lookup below one that vectorizes. */
	float h = nh < 1 ? nh : 1, NH = h * (float)(W > 0);
	*D += dl;
	return spec_at(spec, NH);
}

/* Two-sided Blinn-Phong of rows [y0, y1] from the gradient rows (blended
 * along y by fy when lerp), as shade() in render_int.h: S the scale of
 * the colour and AD what the lights add per unit of opacity.  No surface
 * (g zero or not finite) leaves a row unlit.  Each value is computed,
 * then chosen, branch-free, so that the loop vectorizes.  A loop of its
 * own: fused with the colour's, the live values outgrow the vector
 * registers. */
ALWAYS_INLINE void light_rows(const float *restrict Gu, const float *restrict Gy,
                              const float *restrict Gm, float *restrict S, float *restrict AD,
                              const env *e, float fy, int32_t y0, int32_t y1, int lerp,
                              unsigned nl)
{
	const float *spec = e->lut->spec;
	float gfull = (float)e->grow, ka = (float)e->ka, kd = (float)e->kd, ks = (float)e->ks;
	float Lu[ALIGN_MAX_LIGHTS], Ly[ALIGN_MAX_LIGHTS], Lm[ALIGN_MAX_LIGHTS];
	float Hu[ALIGN_MAX_LIGHTS], Hy[ALIGN_MAX_LIGHTS], Hm[ALIGN_MAX_LIGHTS];
	for (unsigned l = 0; l < nl; l++) {
		Lu[l] = (float)e->L[l][0], Ly[l] = (float)e->L[l][1], Lm[l] = (float)e->L[l][2];
		Hu[l] = (float)e->H[l][0], Hy[l] = (float)e->H[l][1], Hm[l] = (float)e->H[l][2];
	}
	for (int32_t y = y0; y <= y1; y++) {
#define BLEND(R, y) (lerp ? R[y] + fy * (R[(y) + 1] - R[y]) : R[y])
		float gu = BLEND(Gu, y), gy = BLEND(Gy, y), gm = BLEND(Gm, y);
#undef BLEND
		float n2 = gu * gu + gy * gy + gm * gm;
		float len = sqrtf(n2), r = 1 / len, fq = len / gfull, w = fq < 1 ? fq : 1;
		int ok = (n2 > 0) & (n2 <= FLT_MAX);
		float R = ok ? r : 0, W = ok ? w : 0, D = 0;
		float sum = light_term(gu, gy, gm, R, W, Lu[0], Ly[0], Lm[0], Hu[0], Hy[0], Hm[0],
		                       spec, &D);
		for (unsigned l = 1; l < nl; l++)
			sum += light_term(gu, gy, gm, R, W, Lu[l], Ly[l], Lm[l], Hu[l], Hy[l], Hm[l],
			                  spec, &D);
		S[y] = W > 0 ? 1 + W * (ka + kd * D - 1) : 1;
		AD[y] = W * ks * sum;
	}
}

/* Rows [y0, y1], from the filtered rows to what each row's sample adds,
 * into K (colour times opacity, and opacity): the sample (blended along y
 * by fy when lerp), its colour and opacity -- post: the table's at its
 * value (the float index); pre: from its interpolated colour and
 * extinction over the step -- and, lit, its shading from S and AD
 * (light_rows).  No lookup is left for compositing. */
ALWAYS_INLINE void colour_rows(const float *restrict A, const float *restrict A4,
                               const float *restrict S, const float *restrict AD,
                               float *restrict Kr, float *restrict Kg,
                               float *restrict Kb, float *restrict Ka, const env *e, float fy,
                               int32_t y0, int32_t y1, int lerp, int pre, int lit)
{
	const align__tflut *L = e->lut;
	const float *tab = &L->c[0][0];
	float lo = L->flo, hi = L->fhi, l0 = L->flo0, sc = L->fscale;
	double dt = e->dt;
	for (int32_t y = y0; y <= y1; y++) {
		float fr, fg, fb, fa;
		if (pre) {
			const float *a = A4 + 4 * (size_t)y, *b = a + 4;
#define BLEND4(k) (lerp ? a[k] + fy * (b[k] - a[k]) : a[k])
			float s0 = BLEND4(0), s1 = BLEND4(1), s2 = BLEND4(2), s3 = BLEND4(3);
#undef BLEND4
			fa = opacity_of(s3 * dt);
			/* fa / s3 overflows for a denormal density: both scaled by
			 * an exact power of two there, the same bits elsewhere. */
			float k = s3 < 0x1p-64f ? 0x1p64f : 1, q = s3 > 0 ? fa / (s3 * k) : 0;
			fr = s0 * k * q, fg = s1 * k * q, fb = s2 * k * q;
		} else {
			float v = lerp ? A[y] + fy * (A[y + 1] - A[y]) : A[y], x = (v - l0) * sc;
			x = x > 0 ? x : 0; /* NaN too */
			x = x < LUT_BINS ? x : LUT_BINS;
			int32_t i = (int32_t)x;
			i = i < LUT_BINS - 1 ? i : LUT_BINS - 1;
			float f = x - (float)i;
			int in = (v >= lo) & (v <= hi);
			int32_t out = v < lo ? LUT_BELOW : v > hi ? LUT_ABOVE : LUT_ZERO;
			i = 4 * (in ? i : out);
			f = in ? f : 0;
#define LERP(k) (tab[i + k] + f * (tab[i + 4 + k] - tab[i + k]))
			fr = LERP(0), fg = LERP(1), fb = LERP(2), fa = LERP(3);
#undef LERP
		}
		if (lit) {
			float s = S[y], ad = fa * AD[y];
			fr = fr * s + ad, fg = fg * s + ad, fb = fb * s + ad;
		}
		if (pre) { /* densities may not be finite */
			fr = isfinite(fr) ? fr : 0, fg = isfinite(fg) ? fg : 0;
			fb = isfinite(fb) ? fb : 0;
		}
		Kr[y] = fr, Kg[y] = fg, Kb[y] = fb, Ka[y] = fa;
	}
}

/* light_rows() into S and W, for e's lights (none: nothing). */
ALWAYS_INLINE void lit_rows(const env *e, double ay, int32_t y0, int32_t y1)
{
	const batch *bt = e->bt;
	float fy = (float)ay;
	int lerp = ay > 0, nl = e->lit ? e->nlights : 0;
	if (nl == 1)
		lerp ? light_rows(bt->Gu, bt->Gy, bt->Gm, bt->S, bt->W, e, fy, y0, y1, 1, 1)
		     : light_rows(bt->Gu, bt->Gy, bt->Gm, bt->S, bt->W, e, fy, y0, y1, 0, 1);
	else if (nl > 1)
		lerp ? light_rows(bt->Gu, bt->Gy, bt->Gm, bt->S, bt->W, e, fy, y0, y1, 1, nl)
		     : light_rows(bt->Gu, bt->Gy, bt->Gm, bt->S, bt->W, e, fy, y0, y1, 0, nl);
}

/* Not inlined: restrict holds for parameters, which is what lets the
 * loops vectorize. */
static NOINLINE void light_rows_of(const env *e, double ay, int32_t y0, int32_t y1)
{
	lit_rows(e, ay, y0, y1);
}

static NOINLINE void colour_rows_of(const env *e, double ay, int32_t y0, int32_t y1)
{
	const batch *bt = e->bt;
	float fy = (float)ay;
	int lerp = ay > 0, nl = e->lit ? e->nlights : 0;
	lit_rows(e, ay, y0, y1);
#define CALL(lerp, pre, lit)                                                                    \
	colour_rows(bt->A, bt->A4, bt->S, bt->W, bt->K[0], bt->K[1], bt->K[2], bt->K[3], e, fy, y0, \
	            y1, lerp, pre, lit)
#define CALLS(pre)                                                                              \
	do {                                                                                    \
		if (nl == 0)                                                                    \
			lerp ? CALL(1, pre, 0) : CALL(0, pre, 0);                                \
		else                                                                            \
			lerp ? CALL(1, pre, 1) : CALL(0, pre, 1);                                \
	} while (0)
	if (e->post)
		CALLS(0);
	else
		CALLS(1);
#undef CALLS
#undef CALL
}

/* Fill, blend and shade the rows of rays with Y in [y0, y1] at one sample
 * position: after it, A[Y] (or A4) is ray Y's sample and S, W, NH its
 * shading. */
ALWAYS_INLINE void fill_rows(const env *e, const terms *t, double ay, int32_t y0, int32_t y1,
                             int type)
{
	const batch *bt = e->bt;
	int32_t ye = y1 + (ay > 0), a0 = y0, a1 = ye;
	if (e->lit) { /* the y differences read a row more each side */
		a0 = y0 > 0 ? y0 - 1 : 0;
		a1 = ye < e->ey - 1 ? ye + 1 : ye;
	}
	if (e->post || e->lit)
		value_rows(bt->A, t, a0, a1, type);
	if (!e->post)
		rows_classified(e, t, y0, ye, type);
	if (e->lit) {
		rows(bt->Gu, t->ua, t->ub, t->fu, t->nu, y0, ye, type);
		rows(bt->Gm, t->ma, t->mb, t->fm, t->nm, y0, ye, type);
		/* The y part from the filtered values, one-sided at the faces. */
		float *restrict Gy = bt->Gy;
		const float *restrict A = bt->A;
		float h1 = (float)(e->gscale / e->spc[1]), h2 = (float)(e->gscale / (2 * e->spc[1]));
		int32_t i0 = y0 > 0 ? y0 : 1, i1 = ye < e->ey - 1 ? ye : e->ey - 2;
		for (int32_t y = i0; y <= i1; y++)
			Gy[y] = (A[y + 1] - A[y - 1]) * h2;
		if (y0 == 0)
			Gy[0] = e->ey > 1 ? (A[1] - A[0]) * h1 : 0;
		if (ye == e->ey - 1 && e->ey > 1)
			Gy[ye] = (A[ye] - A[ye - 1]) * h1;
	}
	/* Pre-classification composites, never MIP (render.c). */
	if (!e->post || (e->lut->fast && e->o->mode == ALIGN_MODE_COMPOSITE)) {
		colour_rows_of(e, ay, y0, y1);
		return;
	}
	/* MIP (max_rows) needs the blended values alone; composite() the
	 * shading too. */
	if (ay > 0)
		lerp_rows(bt->A, y0, y1, (float)ay);
	if (e->lit && e->o->mode == ALIGN_MODE_COMPOSITE)
		light_rows_of(e, ay, y0, y1);
}

/* Row Y's sample into its ray, front to back, post-classified where the
 * float index does not serve (a range past floats): C and T take what it
 * adds (as accumulate() in render_int.h).  1 when the ray is now opaque
 * enough to stop. */
ALWAYS_INLINE int composite(const env *e, int32_t q, int32_t Y, double ert, align_render_stats *st,
                            int lit)
{
	const batch *bt = e->bt;
	const align__tflut *L = e->lut;
	float c[4], alpha;
	lut_at(L, bt->A[Y], c);
	alpha = c[3];
	if (!(alpha > 0))
		return 0;
	if (lit) { /* c is the colour times alpha, and the light adds alpha * W */
		float scale = bt->S[Y], add = bt->W[Y];
		for (int i = 0; i < 3; i++)
			c[i] = c[i] * scale + alpha * add;
	}
	double t = bt->T[q];
	for (int i = 0; i < 3; i++)
		bt->C[i][q] += t * c[i];
	bt->T[q] = t * (1 - (double)alpha);
	if (ert > 0 && 1 - bt->T[q] >= ert) {
		st->terminated++;
		return 1;
	}
	return 0;
}

/* composite() for the rays q in [qa, qb] at once from their rows' K
 * (colour_rows), composited in doubles: the same operations lane by lane,
 * and a ray done or past its end (1 - T >= ert), or a transparent sample,
 * adds nothing.  The number of rays that stopped. */
static NOINLINE int64_t composite_rows_of(const env *e, int32_t off, int32_t qa,
                                                 int32_t qb)
{
	const batch *bt = e->bt;
	double *restrict Cr = bt->C[0], *restrict Cg = bt->C[1], *restrict Cb = bt->C[2];
	double *restrict T = bt->T;
	const float *restrict Kr = bt->K[0], *restrict Kg = bt->K[1], *restrict Kb = bt->K[2];
	const float *restrict Ka = bt->K[3];
	double ert = e->o->ert, stop = ert > 0 ? ert : INFINITY;
	int64_t stopped = 0;
	for (int32_t q = qa; q <= qb; q++) {
		int32_t y = q + off;
		double r = Kr[y], g = Kg[y], b = Kb[y], a = Ka[y];
		/* m: 1 if the sample adds, else 0, and 0 times a finite
		 * colour adds exactly nothing. */
		double t = T[q], t2 = t * (1 - a), m = ((a > 0) & (1 - t < stop)) ? 1.0 : 0.0;
		Cr[q] = Cr[q] + m * (t * r);
		Cg[q] = Cg[q] + m * (t * g);
		Cb[q] = Cb[q] + m * (t * b);
		T[q] = m > 0 ? t2 : t;
		stopped += (m > 0) & (1 - t2 >= stop);
	}
	return stopped;
}

/* MIP: each ray q in [qa, qb] keeps in M[q] the largest of its samples
 * (NaN never is), as the per-ray march does. */
static NOINLINE void max_rows(double *restrict M, const float *restrict A, int32_t off,
                                     int32_t qa, int32_t qb)
{
	for (int32_t q = qa; q <= qb; q++) {
		double v = A[q + off];
		M[q] = v > M[q] ? v : M[q];
	}
}

/* The first of n ascending a[] at or after v; lo itself first, which is
 * where the march's searches mostly end. */
static inline int64_t lower_bound(const int32_t *a, int64_t lo, int64_t n, int64_t v)
{
	if (lo < n && a[lo] >= v)
		return lo;
	while (lo < n) {
		int64_t mid = lo + (n - lo) / 2;
		if (a[mid] < v)
			lo = mid + 1;
		else
			n = mid;
	}
	return lo;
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

/* Rays more than this many rows apart are filled apart: a gap of done
 * rays costs its rows, a separate fill its set-up. */
#define GAP 4

/* One sample position for the marching rays alive[i0 .. i1), row Y = q +
 * off: rows filled in runs of near rays, each ray composited; a ray done
 * is marked -1.  The number that stopped. */
ALWAYS_INLINE int64_t sample_rays(const env *e, const terms *t, double ay, int32_t off, int64_t i0,
                                  int64_t i1, align_render_stats *st, int type)
{
	const batch *bt = e->bt;
	int32_t *alive = bt->alive;
	int64_t ended = 0;
	double ert = e->o->ert;
	while (i0 < i1) {
		int64_t j = i1; /* rays without a gap: one run */
		if (alive[i1 - 1] - alive[i0] != i1 - 1 - i0)
			for (j = i0 + 1; j < i1 && alive[j] - alive[j - 1] <= GAP; j++)
				;
		fill_rows(e, t, ay, alive[i0] + off, alive[j - 1] + off, type);
		/* Lit or not as a constant: two loops, each lean. */
#define COMPOSITE(lit)                                                                  \
	for (int64_t x = i0; x < j; x++) {                                             \
		int32_t q = alive[x];                                                  \
		if (composite(e, q, q + off, ert, st, lit))                           \
			alive[x] = -1, ended++;                                        \
	}
		if (e->o->mode == ALIGN_MODE_MIP) {
			max_rows(bt->T, bt->A, off, alive[i0], alive[j - 1]);
		} else if (!e->post || e->lut->fast) {
			int64_t n = composite_rows_of(e, off, alive[i0], alive[j - 1]);
			st->terminated += (uint64_t)n;
			for (int64_t x = i0; n > 0 && x < j; x++)
				if (1 - bt->T[alive[x]] >= ert)
					alive[x] = -1, ended++, n--;
		} else if (e->lit)
			COMPOSITE(1)
		else
			COMPOSITE(0)
#undef COMPOSITE
		i0 = j;
	}
	return ended;
}

/* The column's first sample position, its count and its direction: as the
 * per-ray march clips, with half a voxel of margin (each ray is clipped
 * along y on its own, by the position's run of rays).  The rays in play
 * (their y meets [-0.5, ey - 0.5] for some t) into the list of rays still
 * marching, every ray's colour and transmittance cleared; the number in
 * play. */
ALWAYS_INLINE int64_t march_start(const env *e, double um, int64_t *j, int64_t *cnt,
                                  int64_t *dj)
{
	const align_base_geom *g = e->g;
	const batch *bt = e->bt;
	unsigned K = e->o->samples;
	double t0 = -0.5, t1 = e->em - 0.5, ty = g->ty;
	align__clip(um, g->slope, -0.5, e->eu - 0.5, &t0, &t1);
	double ya = (t0 - e->cm) * ty, yb = (t1 - e->cm) * ty;
	double ylo = (ya < yb ? ya : yb) + g->v0, yhi = (ya < yb ? yb : ya) + g->v0;
	int64_t left = 0, nv = (int64_t)g->nv;
	for (int64_t q = 0; q < nv; q++) {
		if (t0 <= t1 && q + yhi >= -0.5 && q + ylo <= e->ey - 0.5)
			bt->alive[left++] = (int32_t)q;
		bt->C[0][q] = bt->C[1][q] = bt->C[2][q] = 0;
		bt->T[q] = e->o->mode == ALIGN_MODE_MIP ? -INFINITY : 1; /* MIP: the maximum */
	}
	/* An empty interval can lie near 1e20 at a slope near 0: no sample,
	 * and bounds the casts below can hold. */
	if (!(t0 <= t1))
		t0 = 1, t1 = 0;
	int64_t j0 = (int64_t)ceil(t0 * K), j1 = (int64_t)floor(t1 * K);
	*j = g->front > 0 ? j0 : j1, *dj = g->front > 0 ? 1 : -1, *cnt = j1 - j0 + 1;
	return left;
}

/* One sample position of the column: where its filter reads and which
 * rays it reaches. */
typedef struct spot {
	int32_t k, U;     /* the plane and column of its first corner */
	double au, am;    /* the weights of the next column and plane */
	double ay;        /* the same fraction along y for every ray */
	int32_t off, kl;  /* ray q's row is q + off; kl the skip table's plane */
	int64_t q0, qn;   /* the rays whose rows are inside (and kept by the cut) */
} spot;

/* Position t = m of the column into *p; 0 when it reads outside the
 * volume or no ray has a row there (or the cut keeps none). */
ALWAYS_INLINE int march_spot(const env *e, const ray *r, double um, double t, spot *p, int cut)
{
	const align_base_geom *g = e->g;
	int near = e->o->sampling == ALIGN_SAMPLE_NEAREST;
	double m = t, u = um + g->slope * m;
	p->am = p->au = 0;
	if (near) { /* the slot's own voxel of the nearest plane */
		p->k = (int32_t)ffloor(m + 0.5);
		if (p->k < 0 || p->k >= e->em || (p->U = r->U0 + e->P[p->k]) < 0 || p->U >= e->eu)
			return 0;
	} else {
		if (!(u >= 0 && u <= e->eu - 1))
			return 0;
		if (e->o->sampling == ALIGN_SAMPLE_BILINEAR) {
			p->k = (int32_t)ffloor(m + 0.5);
			if (p->k < 0 || p->k >= e->em)
				return 0;
		} else {
			if (!(m >= 0 && m <= e->em - 1))
				return 0;
			double fm = ffloor(m);
			p->k = (int32_t)fm, p->am = m - fm;
		}
		double fu = ffloor(u);
		p->U = (int32_t)fu, p->au = u - fu;
	}
	/* Ray q's row is Y = q + off, the same fraction ay for all (the
	 * nearest row, ay = 0, for nearest sampling). */
	double dy = (t - e->cm) * g->ty, fdy = ffloor(near ? dy + 0.5 : dy);
	p->ay = near ? 0 : dy - fdy;
	p->off = (int32_t)fdy + g->v0;
	int32_t last = e->ey - 1 - (p->ay > 0);
	p->q0 = p->off < 0 ? -(int64_t)p->off : 0, p->qn = (int64_t)last - p->off;
	if (p->qn > (int64_t)g->nv - 1)
		p->qn = (int64_t)g->nv - 1;
	p->kl = clampi((int32_t)ffloor(m), 0, e->em - 1);
	if (p->q0 > p->qn)
		return 0;
	return !cut || align__cut_rows(e, near ? p->U : u, near ? p->k : m, p->off, p->ay, &p->q0,
	                               &p->qn);
}

/* The marching rays of row blocks [rs, re] of position p from alive[*at]
 * on, *at advanced past them and *taken counting them; p's terms made
 * the first time a run has rays (*made), as most positions have none. */
ALWAYS_INLINE int64_t sample_run(const env *e, const ray *r, const spot *p, terms *t,
                                 int *made, int64_t rs, int64_t re, int64_t *at, int64_t i1,
                                 int64_t *taken, align_render_stats *st, int type)
{
	const int32_t *alive = e->bt->alive;
	int64_t a = lower_bound(alive, *at, i1, rs * SKIP_ROWS - p->off);
	int64_t b = lower_bound(alive, a, i1, (re + 1) * SKIP_ROWS - p->off);
	*taken += b - a, *at = b;
	if (a == b)
		return 0;
	if (!*made)
		make_terms(e, r, p->U, p->au, p->k, p->am, t), *made = 1;
	return sample_rays(e, t, p->ay, p->off, a, b, st, type);
}

/* The marching rays alive[i0 .. i1) of position p in runs of live row
 * blocks, by the skip table's bits: an empty block costs nothing.  *taken
 * counts the rays that took a sample; the number that stopped. */
ALWAYS_INLINE int64_t sample_blocks(const env *e, const ray *r, const spot *p, int64_t i0,
                                    int64_t i1, int64_t *taken, align_render_stats *st, int type)
{
	terms tm;
	int made = 0;
	size_t b0 = (size_t)(p->q0 + p->off) / SKIP_ROWS, b1 = (size_t)(p->qn + p->off) / SKIP_ROWS;
	int64_t at = i0, rs = -1, re = -1, ended = 0; /* the run of blocks [rs, re] */
	for (size_t wi = b0 / 64; wi <= b1 / 64; wi++) {
		uint64_t bm = e->bits[(size_t)p->kl * e->nw + wi];
		if (wi == b0 / 64)
			bm &= ~(uint64_t)0 << (b0 % 64);
		if (wi == b1 / 64 && b1 % 64 != 63)
			bm &= ((uint64_t)1 << (b1 % 64 + 1)) - 1;
		for (; bm; bm &= bm - 1) {
			int64_t blk = (int64_t)(wi * 64) + ctz64(bm);
			if (rs >= 0 && blk == re + 1) {
				re = blk;
				continue;
			}
			if (rs >= 0)
				ended += sample_run(e, r, p, &tm, &made, rs, re, &at, i1, taken, st,
				                    type);
			rs = re = blk;
		}
	}
	if (rs >= 0)
		ended += sample_run(e, r, p, &tm, &made, rs, re, &at, i1, taken, st, type);
	return ended;
}

/* The rays done (marked -1, all in alive[i0 .. i1)) out of alive[i0 ..
 * left); the number left. */
ALWAYS_INLINE int64_t drop_done(int32_t *alive, int64_t i0, int64_t i1, int64_t left)
{
	int64_t n = i0;
	for (int64_t x = i0; x < i1; x++)
		if (alive[x] >= 0)
			alive[n++] = alive[x];
	memmove(alive + n, alive + i1, (size_t)(left - i1) * sizeof *alive);
	return n + left - i1;
}

/* All rays of base column r into out, front to back.  What a ray skips is
 * the count of rays marching at a position less those that took a sample
 * there: rays the cut leaves out are neither. */
ALWAYS_INLINE void march(const env *e, const ray *r, float *out, align_render_stats *st, int type,
                         int cut)
{
	const batch *bt = e->bt;
	int64_t nv = (int64_t)e->g->nv, j, cnt, dj;
	double um = r->U0 - e->cm * e->g->slope, invk = 1.0 / e->o->samples;
	int64_t left = march_start(e, um, &j, &cnt, &dj);
	st->rays += (uint64_t)left;
	for (; cnt > 0 && left > 0; cnt--, j += dj) {
		spot p;
		if (!march_spot(e, r, um, (double)j * invk, &p, cut))
			continue;
		int64_t i0 = lower_bound(bt->alive, 0, left, p.q0);
		int64_t i1 = lower_bound(bt->alive, i0, left, p.qn + 1);
		if (i0 == i1)
			continue;
		int64_t ended, taken = i1 - i0;
		if (!e->bits) {
			terms tm;
			make_terms(e, r, p.U, p.au, p.k, p.am, &tm);
			ended = sample_rays(e, &tm, p.ay, p.off, i0, i1, st, type);
		} else {
			taken = 0;
			ended = sample_blocks(e, r, &p, i0, i1, &taken, st, type);
			st->skipped += (uint64_t)(i1 - i0 - taken);
		}
		st->samples += (uint64_t)taken;
		if (ended)
			left = drop_done(bt->alive, i0, i1, left);
	}
	if (e->o->mode == ALIGN_MODE_MIP) {
		for (int64_t q = 0; q < nv; q++)
			mip_out(e, bt->T[q], out + 4 * q);
		return;
	}
	for (int64_t q = 0; q < nv; q++) {
		for (int i = 0; i < 3; i++)
			out[4 * q + i] = (float)bt->C[i][q];
		out[4 * q + 3] = (float)(1 - bt->T[q]);
	}
}

/* By voxel type, and whether the pass cuts: a pass without cutting runs
 * the march it always ran. */
#define MARCH_TYPED(name, T, cut)                                                         \
	static void name(const env *e, const ray *r, float *col, align_render_stats *st) \
	{                                                                                 \
		march(e, r, col, st, T, cut);                                             \
	}
MARCH_TYPED(march_u8, ALIGN_U8, 0)
MARCH_TYPED(march_u16, ALIGN_U16, 0)
MARCH_TYPED(march_i16, ALIGN_I16, 0)
MARCH_TYPED(march_f32, ALIGN_F32, 0)
MARCH_TYPED(march_u8_cut, ALIGN_U8, 1)
MARCH_TYPED(march_u16_cut, ALIGN_U16, 1)
MARCH_TYPED(march_i16_cut, ALIGN_I16, 1)
MARCH_TYPED(march_f32_cut, ALIGN_F32, 1)

#ifndef ALIGN_MARCH_ISA
#define ALIGN_MARCH_ISA base
#endif
#define MARCH_NAME_(isa) align__march_##isa
#define MARCH_NAME(isa) MARCH_NAME_(isa)

void MARCH_NAME(ALIGN_MARCH_ISA)(const env *e, const ray *r, float *col, align_render_stats *st)
{
	switch (e->type + 8 * (e->ncut > 0)) {
	case ALIGN_U8: march_u8(e, r, col, st); break;
	case ALIGN_U16: march_u16(e, r, col, st); break;
	case ALIGN_I16: march_i16(e, r, col, st); break;
	case ALIGN_F32: march_f32(e, r, col, st); break;
	case ALIGN_U8 + 8: march_u8_cut(e, r, col, st); break;
	case ALIGN_U16 + 8: march_u16_cut(e, r, col, st); break;
	case ALIGN_I16 + 8: march_i16_cut(e, r, col, st); break;
	default: march_f32_cut(e, r, col, st); break;
	}
}
