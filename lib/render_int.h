/*
 * Internals of the ray caster (not installed), shared by render.c (set-up,
 * the per-ray march, skip tables), render_lut.c (the per-frame tables),
 * render_march.c (the column march) and render_batch.c (its scratch).
 */
#ifndef ALIGN_RENDER_INT_H
#define ALIGN_RENDER_INT_H

#include <math.h>
#include <string.h>
#include "internal.h"

#define MAXPAD 3
/* Half-spaces of a pass: the crop box's six, the clip planes, the view's. */
#define CUT_MAX (6 + ALIGN_MAX_CLIPS + 1)

/*
 * The transfer function as a table at evenly spaced values from its first
 * point (LUT_FAST_BINS + 1 of them up to its last, or on a grid of its
 * points up to LUT_BINS + 1: lut_grid_width), interpolated linearly; below and above
 * them its end colours, as the transfer function clamps.  A lookup is a few
 * instructions where the function's own evaluation is a search.  Its
 * opacity alpha becomes the extinction sigma = -ln(1 - alpha) (per opacity
 * unit).  With a step length dt > 0 (in opacity units) the table holds what
 * one step of that length adds, (a r, a g, a b, a) with
 * a = 1 - exp(-sigma dt) = 1 - (1 - alpha)^dt -- no exponential per sample;
 * with dt = 0, (sigma r, sigma g, sigma b, sigma), for pre-classification,
 * which interpolates extinctions.
 */
#define LUT_BINS 4096 /* the table's rows (64 KiB of floats) */
/* The bins a table over a span uses when it can: 16 KiB, which stays in
 * L1; points on no grid that fits them are then within a bin's width of
 * the function.  Points on a power-of-two grid that fits LUT_BINS bins
 * but not these (the whole numbers of a 12-bit CT's span) take the larger
 * table, exact at the points. */
#define LUT_FAST_BINS 1024
#define SPEC_BINS 1024 /* the specular power's table */

/* The column march looks the table up by a row index into c and a
 * fraction, computed in floats for a run of rows at once: values inside
 * [flo, fhi] (the floats inside [lo, hi]) at x = (v - flo0) fscale, the
 * others at the rows after the table, each twice, so that an index and
 * its next are always rows. */
#define LUT_BELOW (LUT_BINS + 1)
#define LUT_ABOVE (LUT_BINS + 3)
#define LUT_ZERO (LUT_BINS + 5)

struct align__tflut {
	double lo, hi, scale, dt;
	int timed; /* whether c and u8c are for dt */
	double w;  /* bin width when the points lie on its grid, else 0 */
	/* The function at each bin (and below and above it), and its
	 * extinction: c is these for a step of dt (align__tflut_retime). */
	float t[LUT_BINS + 1][4], tbelow[4], tabove[4];
	double s[LUT_BINS + 1], sbelow, sabove;
	float c[LUT_BINS + 7][4];
	float flo, fhi, flo0, fscale;
	int fast;  /* whether the float index serves (not a range past floats) */
	/* Emptiness: live[j] counts the bins below j where the function is
	 * not transparent (bin j spans values j and j+1 of the table). */
	uint16_t live[LUT_BINS + 1];
	int below_live, above_live;
	/* The same as interval indices (align__lut_lo/hi_index): ext[i]
	 * counts the live regions below index i, region 0 lying below the
	 * table and region LUT_BINS + 2 above it; for u8 voxels, ext at the
	 * indices of every value.  skip: whether the indices serve (the table
	 * has more than one point). */
	uint16_t ext[LUT_BINS + 3];
	uint16_t u8lo[256], u8hi[256];
	int skip;
	/* Specular term pow(x, shininess) for x in [0, 1]. */
	float spec[SPEC_BINS + 1];
	/* lut_at() at every u8 value, for pre-classification: a voxel's
	 * classification is one load. */
	float u8c[256][4];
};

/* Emptiness of value ranges as integers: [a, b] maps to the indices
 * lo_index(a) and hi_index(b), and the transfer function is transparent
 * on all of it iff ext[hi] <= ext[lo].  Both maps are monotonic, so a
 * union of ranges is the min of their lo and the max of their hi indices.
 * Conservative: a bin of the table either side is counted, so rounding can
 * only make a range live.  A NaN end widens its range to everything. */
static inline uint16_t align__lut_lo_index(const align__tflut *L, double a)
{
	if (a < L->lo || isnan(a))
		return 0;
	if (a > L->hi)
		return LUT_BINS + 1;
	double x = (a * 0.5 - L->lo * 0.5) * L->scale * 2;
	return (uint16_t)(1 + (x > 1 ? (long)x - 1 : 0));
}

static inline uint16_t align__lut_hi_index(const align__tflut *L, double b)
{
	if (b < L->lo)
		return 1;
	if (b > L->hi || isnan(b))
		return LUT_BINS + 2;
	double x = (b * 0.5 - L->lo * 0.5) * L->scale * 2;
	return (uint16_t)(1 + (x < LUT_BINS - 2 ? (long)x + 2 : LUT_BINS));
}


static inline float spec_powf(const align__tflut *L, float x)
{
	float f = x * SPEC_BINS; /* x in [0, 1]: int conversions are the cheap ones */
	int32_t i = f < SPEC_BINS ? (int32_t)f : SPEC_BINS - 1;
	float t = f - (float)i;
	return L->spec[i] + t * (L->spec[i + 1] - L->spec[i]);
}

static inline double spec_pow(const align__tflut *L, double x)
{
	return spec_powf(L, (float)x);
}

/* The table at v into t: interpolated inside it, its end colours below
 * and above, transparent for NaN. */
static inline void lut_at(const align__tflut *L, double v, float t[4])
{
	const float *a;
	if (v >= L->lo && v <= L->hi && L->scale > 0) {
		double x = (v * 0.5 - L->lo * 0.5) * L->scale * 2;
		int32_t i = x < LUT_BINS ? (int32_t)x : LUT_BINS - 1;
		float f = (float)(x - (double)i);
		const float *p = L->c[i], *q = L->c[i + 1];
		for (int k = 0; k < 4; k++) /* four floats: one vector */
			t[k] = p[k] + f * (q[k] - p[k]);
		return;
	}
	if (v < L->lo)
		a = L->c[LUT_BELOW];
	else if (v > L->hi)
		a = L->c[LUT_ABOVE];
	else if (v == L->lo) {
		for (int k = 0; k < 4; k++) /* a single value: the later point of a step */
			t[k] = L->c[0][k];
		return;
	} else {
		t[0] = t[1] = t[2] = t[3] = 0; /* NaN */
		return;
	}
	for (int k = 0; k < 4; k++)
		t[k] = a[k];
}

static inline void lut_eval(const align__tflut *L, double v, double c[4])
{
	float t[4];
	lut_at(L, v, t);
	for (int k = 0; k < 4; k++)
		c[k] = t[k];
}

/* Scratch of the column march (render_march.c), per call of a renderer:
 * per ray its colour and transmittance, and the rays still marching; per
 * row of voxels the filtered value and gradient parts and the shading. */
typedef struct batch {
	double *C[3], *T;             /* per ray: colour, transmittance */
	float *A, *A4, *Gu, *Gy, *Gm; /* A4: 4 per row */
	float *S, *W;                 /* shading: the colour's scale, and what the
	                               * lights add per unit of opacity */
	float *K[4];                  /* a sample's shaded colour and opacity */
	int32_t *alive;               /* rays still marching, ascending */
} batch;

typedef struct env {
	const align_base_geom *g;
	const align__tflut *lut;
	const align_render_opts *o;
	const align_tf *tf;
	const int32_t *P;
	int type, sigma, pad, ua, ma;
	size_t vb, rowstride, n;
	int32_t eu, em, ey;    /* extents along u, m and y */
	double cm, cy;
	double spc[3];         /* spacing along u, y, m */
	double L[ALIGN_MAX_LIGHTS][3], H[ALIGN_MAX_LIGHTS][3]; /* in (u, y, m) world axes */
	double dt;             /* world length between samples */
	int post, lit;
	unsigned nlights;
	double ka, kd, ks;     /* ambient, diffuse, specular */
	double gfull;          /* gradient length from which shading is whole */
	/* The column march's float gradients are in units of gfull (gscale =
	 * 1 / gfull, or 1 where that is not a finite number), so that their
	 * squares hold in a float whatever the voxels' scale; grow is gfull in
	 * those units. */
	double gscale, grow;
	/* gscale over 1 and 2 spacings along u and m: the factors of central
	 * differences one-sided [1] and whole [2] */
	double hu[3], hm[3];
	/* Empty-space skipping: per plane k and block b of SKIP_ROWS rows, bit
	 * b % 64 of bits[k * nw + b / 64] is 0 if the transfer function is
	 * transparent over every value a sample in planes k..k+1 and that
	 * block can reconstruct from; NULL when not skipping.  See
	 * align__column_live. */
	const uint64_t *bits;
	size_t nb, nw;
	const unsigned char *quad; /* the quads of the pass's axes, qb bytes each */
	size_t qb;
	batch *bt;             /* the column march's scratch; NULL: per ray */
	const align__vsum *vs; /* the volume's row ranges, or NULL */
	/* Cutting away (render_cut.c): keep a x + b y + c z <= d, voxel
	 * coordinates, for each of the ncut rows (a, b, c, d). */
	int ncut;
	double cut[CUT_MAX][4];
} env;

/* Cutting away (render_cut.c).  Whether the position with coordinates u,
 * y, m along the pass's axes is on the kept side of half-space c: the one
 * test every path asks, so that all agree. */
static inline int cut_side(const env *e, const double *c, double u, double y, double m)
{
	double x = e->ua == 0 ? u : m, z = e->ua == 0 ? m : u;
	return c[0] * x + c[1] * y + c[2] * z <= c[3];
}

static inline int cut_keeps(const env *e, double u, double y, double m)
{
	for (int i = 0; i < e->ncut; i++)
		if (!cut_side(e, e->cut[i], u, y, m))
			return 0;
	return 1;
}

/* Whether o's cutting fields are valid (align_render_pad's codes); e's
 * half-spaces for o seen as g; [*t0, *t1] narrowed to where the ray A + t B
 * (x, y, z) may keep a sample, margin voxels past each plane; and the rays
 * [*q0, *qn] of a column position (u, m shared, ray q at y = (q + off) +
 * ay) narrowed to those kept, 0 if none is. */
int align__cut_check(const align_render_opts *o);
void align__cut_setup(env *e, const align_render_opts *o, const align_base_geom *g);
void align__cut_interval(const env *e, const double A[3], const double B[3], double margin,
                         double *t0, double *t1);
int align__cut_rows(const env *e, double u, double m, int32_t off, double ay, int64_t *q0,
                    int64_t *qn);
/* Whether no sample of base column U0 can be kept (conservative). */
int align__cut_column_away(const env *e, int32_t U0);

#define SKIP_ROWS 8

typedef struct ray {
	const unsigned char *col[2 * MAXPAD + 1];
	int32_t U0;
} ray;

static inline float load(const unsigned char *p, int type)
{
	switch (type) {
	case ALIGN_U8: return *p;
	case ALIGN_U16: { uint16_t v; memcpy(&v, p, 2); return v; }
	case ALIGN_I16: { int16_t v; memcpy(&v, p, 2); return v; }
	default: { float v; memcpy(&v, p, 4); return v; }
	}
}

/* The ray loop is compiled once per voxel type (cast_typed below): the
 * type travels as a constant argument through these always-inlined steps. */
#if defined(__GNUC__)
#define ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE static inline
#endif

/* floor() for the coordinates of a march (|x| < 2^31): a libm call on
 * baseline x86-64, this is two instructions. */
static inline double ffloor(double x)
{
	double t = (double)(int64_t)x;
	return t - (t > x);
}

static inline int32_t clampi(int32_t v, int32_t lo, int32_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* 1 - e^-x, the opacity of a step of optical depth x = sigma * dt, to 2
 * float ulps (the sample's opacity is a float), in operations that
 * vectorize and give the same bits in every build of the march: libm's expm1, a call
 * per sample, was a sixth of a pre-classified frame.  x = n ln 2 + r,
 * |r| <= ln 2 / 2, and e^-x = 2^-n e^-r; with n = 0 the polynomial is the
 * opacity itself, which keeps its relative precision for a faint step.
 * Not above 0 (NaN too): 0; from 88 on, where e^-x is below floats: 1.
 * The range is masked, not chosen: a choice lets gcc split the paths and
 * the loops around stop vectorizing. */
static inline float opacity_of(double x)
{
	float xf = (float)x;
	int big = xf >= 88;
	int32_t xi, in = -(int32_t)((xf > 0) & (xf < 88));
	memcpy(&xi, &xf, sizeof xi);
	xi &= in; /* +0 outside (0, 88) */
	memcpy(&xf, &xi, sizeof xf);
	int32_t ni = (int32_t)(xf * 1.44269504f + 0.5f);
	float n = (float)ni;
	/* ln 2 in two parts, the first of 9 bits: n times it is exact */
	float r = (xf - n * 0.693359375f) - n * -2.12194440e-4f, s = -r;
	/* expm1(s) = s + s^2/2! + ... + s^8/8!, within 1e-9 for |s| <= 0.35 */
	float p = s * (1 + s * (0.5f + s * (1.6666667e-01f + s * (4.1666668e-02f + s *
	          (8.3333338e-03f + s * (1.3888889e-03f + s * (1.9841270e-04f + s *
	          2.4801587e-05f)))))));
	int32_t bits = (127 - ni) << 23; /* 2^-n, n in 0..127 */
	float scale;
	memcpy(&scale, &bits, sizeof scale);
	float a = ni > 0 ? 1 - scale * (1 + p) : 0 - p;
	return big ? 1 : a;
}

/* A reconstructed sample: scalar or classified colour, and its gradient. */
typedef struct sample {
	double v;        /* scalar (post-classification, MIP) */
	double c[4];     /* pre-classification: sigma*r, sigma*g, sigma*b, sigma */
	double g[3];
} sample;

static inline void classify(const env *e, double v, double c[4])
{
	lut_eval(e->lut, v, c);
}

/* Blinn-Phong with gradient g (world units along u, y, m), two-sided: a
 * surface is lit from whichever side faces the viewer.  A colour c becomes
 * c * scale + add.  No surface (g zero or not finite) leaves it unlit, and
 * a faint one is lit in proportion to its gradient's length up to
 * e->gfull: where the gradient is little more than noise its direction is
 * noise, and shading it whole would scatter bright and dark pixels over
 * flat regions. */
ALWAYS_INLINE void shade(const env *e, const double g[3], double *scale, double *add)
{
	double n2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
	*scale = 1, *add = 0;
	if (!(n2 > 0) || !isfinite(n2))
		return;
	double len = sqrt(n2), inv = 1 / len, N[3] = {-g[0] * inv, -g[1] * inv, -g[2] * inv};
	double diff = 0, spec = 0;
	for (unsigned l = 0; l < e->nlights; l++) {
		double nl = fabs(N[0] * e->L[l][0] + N[1] * e->L[l][1] + N[2] * e->L[l][2]);
		double nh = fabs(N[0] * e->H[l][0] + N[1] * e->H[l][1] + N[2] * e->H[l][2]);
		diff += nl;
		spec += spec_pow(e->lut, nh > 1 ? 1 : nh);
	}
	double w = len < e->gfull ? len / e->gfull : 1;
	*scale = 1 + w * (e->ka + e->kd * diff - 1);
	*add = w * e->ks * spec;
}
void align__clip(double a, double b, double lo, double hi, double *t0, double *t1);

/* One sample into its ray, front to back: C and T take what it adds.
 * 1 when the ray is now opaque enough to stop. */
ALWAYS_INLINE int accumulate(const env *e, const sample *smp, double C[3], double *T,
                             align_render_stats *st)
{
	/* c: what this step adds, opacity-weighted, and its opacity. */
	double c[4], alpha;
	if (e->post) {
		classify(e, smp->v, c);
		alpha = c[3];
	} else {
		/* Extinctions interpolated: opacity over
		 * this step's world length. */
		double sigma = smp->c[3];
		alpha = opacity_of(sigma * e->dt);
		for (int i = 0; i < 3; i++)
			c[i] = sigma > 0 ? smp->c[i] / sigma * alpha : 0;
	}
	if (!(alpha > 0))
		return 0;
	if (e->lit) { /* c is the colour times alpha, and the light adds alpha * add */
		double scale, add;
		shade(e, smp->g, &scale, &add);
		for (int i = 0; i < 3; i++) {
			c[i] = c[i] * scale + alpha * add;
			if (!e->post) /* the table's colours are finite; densities may not be */
				c[i] = isfinite(c[i]) ? c[i] : 0;
		}
	}
	for (int i = 0; i < 3; i++)
		C[i] += *T * c[i];
	*T *= 1 - alpha;
	if (e->o->ert > 0 && 1 - *T >= e->o->ert) {
		st->terminated++;
		return 1;
	}
	return 0;
}

/* A MIP ray's pixel from its largest sample vmax (-inf: none): the
 * transfer function's colour there, opaque (+inf is its last point, as in
 * composite mode); transparent where there is no maximum above -inf. */
static inline void mip_out(const env *e, double vmax, float out[4])
{
	out[0] = out[1] = out[2] = out[3] = 0;
	if (!(vmax > -INFINITY))
		return;
	float c[4];
	align_tf_eval(e->tf, vmax, c);
	for (int i = 0; i < 3; i++)
		out[i] = isfinite(c[i]) ? c[i] : 0;
	out[3] = 1;
}

/* render_sum.c: column summaries for the slots a ray slot reads, kept
 * while the window of slots slides along a PU, so that each column is
 * summarized once per call; and the skip table of a ray slot from them.
 * A summary is, per plane, a pointer to nb block minima followed by nb
 * maxima, u8 for u8 voxels and float for the others. */
typedef struct colsum {
	const uint8_t **lo8;
	const float **lof;
	uint8_t *own8;         /* storage for ranges taken from the slab */
	float *ownf;
} colsum;
typedef struct sumcache {
	size_t slot[2 * MAXPAD + 2];
	colsum col[2 * MAXPAD + 2];
	unsigned long used[2 * MAXPAD + 2], clock;
	int count;
	uint8_t *w;            /* the u8 windows' scratch */
} sumcache;
size_t align__sumcache_bytes(const env *e, int ncols);
void align__sumcache_init(sumcache *sc, const env *e, int ncols, void *mem);
const colsum *align__summary(const env *e, sumcache *sc, size_t slot, const unsigned char *col);
/* The skip table of base column U0 (e->bits' layout) from the volume's
 * quads and ranges (cs NULL) or the slab's summaries cs of the ray slot's
 * 2 * sampling + 1 columns: the same bits either way.  The number of
 * planes where the column reads a cell inside the volume. */
int32_t align__column_live(const env *e, const colsum *const *cs, int32_t U0, uint64_t *bits);
/* Whether a column's skip table pays for the bookkeeping it adds to the
 * march: not when nearly every block of the planes inside the volume
 * (the column's inside) is live -- blocks outside are never sampled, so
 * skipping them buys nothing.  A function of the table alone, so the same
 * decision on every node and thread. */
int align__skip_pays(const env *e, const uint64_t *bits, int32_t inside);
const unsigned char *align__vsum_quads(const align__vsum *s, const align__tflut *L, int ua,
                                       size_t *qb);

/* render_batch.c: whether the column march serves e's pass, its scratch
 * for nv rays (aligned for doubles), and the march of all nv rays of ray
 * slot r's base column into col. */
int align__batch_ok(const env *e);
size_t align__batch_bytes(const env *e, size_t nv);
void align__batch_init(batch *bt, const env *e, size_t nv, void *mem);
void align__march_column(const env *e, const ray *r, float *col, align_render_stats *st);
/* The instruction sets the march is built for, whether this build and
 * processor run one, and forcing one (-1 or one it cannot run: the best
 * there is again), between frames; the one forced before, or -1. */
enum { ALIGN__ISA_BASE, ALIGN__ISA_AVX2, ALIGN__ISA_AVX512, ALIGN__ISA_N };
int align__isa_has(int isa);
int align__isa_force(int isa);
/* render_march.c, once for each instruction set. */
void align__march_base(const env *e, const ray *r, float *col, align_render_stats *st);
void align__march_avx2(const env *e, const ray *r, float *col, align_render_stats *st);
void align__march_avx512(const env *e, const ray *r, float *col, align_render_stats *st);

#endif
