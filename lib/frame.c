/* Frames: RGBA float images, their 8-bit sRGB encoding, PPM output
 * (align/frame.h). */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

int align_frame_create(align_frame **out, size_t w, size_t h)
{
	if (!out)
		return ALIGN_EINVAL;
	if (w == 0 || h == 0 || w > ALIGN_FRAME_MAX_SIDE ||
	    h > ALIGN_FRAME_MAX_SIDE)
		return ALIGN_EDIMS;
	size_t n;
	if (align__mul(w, h, &n) || align__mul(n, 4 * sizeof(float), &n))
		return ALIGN_EOVERFLOW;
	align_frame *f = malloc(sizeof *f);
	if (!f)
		return ALIGN_ENOMEM;
	/* calloc: all-bits-zero is 0.0f, transparent black. */
	f->rgba = calloc(1, n);
	if (!f->rgba) {
		free(f);
		return ALIGN_ENOMEM;
	}
	f->w = w;
	f->h = h;
	*out = f;
	return 0;
}

void align_frame_destroy(align_frame *f)
{
	if (!f)
		return;
	free(f->rgba);
	free(f);
}

int align_frame_equal(const align_frame *a, const align_frame *b)
{
	if (!a || !b || !a->rgba || !b->rgba || a->w != b->w || a->h != b->h)
		return 0;
	/* w, h <= 2^15 each, so this cannot overflow on a 64-bit size_t;
	 * on 32 bits such a frame could not have been allocated. */
	return memcmp(a->rgba, b->rgba, a->w * a->h * 4 * sizeof(float)) == 0;
}

int align__frame_check(const align_frame *f, float limit, align_error *err)
{
	static const char chan[4] = {'R', 'G', 'B', 'A'};
	if (!f || !f->rgba)
		return align__fail(err, ALIGN_EINVAL, "NULL frame");
	if (f->w == 0 || f->h == 0 || f->w > ALIGN_FRAME_MAX_SIDE ||
	    f->h > ALIGN_FRAME_MAX_SIDE)
		return align__fail(err, ALIGN_EDIMS, "frame size %zu x %zu is "
		                   "outside 1..%zu", f->w, f->h,
		                   ALIGN_FRAME_MAX_SIDE);
	size_t n = f->w * f->h * 4;
	/* A pass without exits, which vectorizes, then the first bad value if
	 * there is one.  !(|v| <= limit) is also true for NaN. */
	int ok = 1;
	for (size_t k = 0; k < n; k++)
		ok &= fabsf(f->rgba[k]) <= limit;
	for (size_t k = 0; !ok && k < n; k++) {
		float v = f->rgba[k];
		if (!(fabsf(v) <= limit)) {
			size_t px = k / 4;
			return align__fail(err, ALIGN_ERANGE,
			                   "pixel (%zu, %zu) channel %c is %s",
			                   px % f->w, px / f->w, chan[k % 4],
			                   isnan(v) ? "NaN" : isinf(v) ? "infinite" :
			                   "beyond the largest half (65504)");
		}
	}
	return 0;
}

/* Coverage to a byte: clamped (NaN to 0), rounded to nearest, not encoded. */
static unsigned char to_byte(float c)
{
	c = c > 0 ? c : 0;
	c = c < 1 ? c : 1;
	return (unsigned char)(int)(c * 255.0f + 0.5f);
}

/*
 * The sRGB transfer function of IEC 61966-2-1 on a linear value c:
 *   c clamped to [0, 1] (NaN to 0),
 *   S(c) = 12.92 c                   for c <= 0.0031308,
 *          1.055 c^(1/2.4) - 0.055   above,
 *   byte = floor(255 S(c) + 1/2), rounded to nearest.
 * S increases, so byte >= k exactly when c >= S^-1((k - 1/2) / 255).  Those
 * 255 thresholds, computed once per frame, decide every value.  (No
 * threshold falls between the two pieces' ends, 0.0031308 and
 * 0.04045 / 12.92, so the inverse below is that of S exactly.)  A value's
 * exponent and first mantissa bits pick a bucket whose lower end's byte is
 * a lower bound of the value's; the thresholds above it, seldom more than
 * one, finish the count: the bytes of a search over all 255, at a few
 * comparisons less than its eight.
 */
#define SRGB_EXP0 1010 /* biased exponent of 2^-13, below t[1] = 1.5e-4 */
#define SRGB_SUB 7     /* mantissa bits per bucket */
#define SRGB_BUCKETS ((1023 - SRGB_EXP0) << SRGB_SUB) /* [2^-13, 1) */

typedef struct srgb_table {
	double t[256]; /* t[k]: the least c that encodes to k or more; t[0] unused */
	unsigned char lo[SRGB_BUCKETS]; /* the byte of each bucket's lower end */
} srgb_table;

static unsigned char srgb_search(const srgb_table *s, double c)
{
	unsigned k = 0;
	for (unsigned step = 128; step; step >>= 1)
		if (c >= s->t[k + step]) /* false for NaN */
			k += step;
	return (unsigned char)k;
}

static void srgb_table_init(srgb_table *s)
{
	s->t[0] = 0;
	for (int k = 1; k < 256; k++) {
		double y = (k - 0.5) / 255.0;
		s->t[k] = y <= 0.04045 ? y / 12.92 : pow((y + 0.055) / 1.055, 2.4);
	}
	for (int b = 0; b < SRGB_BUCKETS; b++)
		s->lo[b] = srgb_search(s, ldexp(1 + (b & ((1 << SRGB_SUB) - 1)) /
		                                (double)(1 << SRGB_SUB),
		                                (b >> SRGB_SUB) + SRGB_EXP0 - 1023));
}

static unsigned char srgb_byte(const srgb_table *s, double c)
{
	if (!(c >= s->t[1])) /* NaN too */
		return 0;
	if (c >= 1)
		return 255;
	uint64_t u;
	memcpy(&u, &c, sizeof u);
	unsigned k = s->lo[(((u >> 52) - SRGB_EXP0) << SRGB_SUB) |
	                   ((u >> (52 - SRGB_SUB)) & ((1u << SRGB_SUB) - 1))];
	while (k < 255 && c >= s->t[k + 1])
		k++;
	return (unsigned char)k;
}

/* The frame's values and the background (NULL: black, into *bg) checked.
 * FLT_MAX: infinities are refused too, not clamped. */
static int check(const align_frame *f, const float background[3],
                 const float **bg, align_error *err)
{
	static const float black[3] = {0, 0, 0};
	int rc = align__frame_check(f, FLT_MAX, err);
	if (rc < 0)
		return rc;
	*bg = background ? background : black;
	for (int k = 0; k < 3; k++)
		if (!((*bg)[k] >= 0 && (*bg)[k] <= 1))
			return align__fail(err, ALIGN_ERANGE, "background component "
			                   "%d (%g) is outside [0, 1]", k,
			                   (double)(*bg)[k]);
	return 0;
}

/* align_frame_srgb8() on arguments already checked. */
static void encode(const align_frame *f, int channels, const float bg[3],
                   unsigned char *out)
{
	srgb_table s;
	srgb_table_init(&s);
	size_t n = f->w * f->h;
	const float *p = f->rgba;
	for (size_t i = 0; i < n; i++, p += 4, out += channels) {
		double a = p[3];
		for (int k = 0; k < 3; k++) {
			/* PNG's alpha is straight: un-premultiply (nothing
			 * there, a = 0, is black).  PPM has none: composite. */
			double c = channels == 4 ? (a > 0 ? p[k] / a : 0)
			                         : p[k] + (1 - a) * bg[k];
			out[k] = srgb_byte(&s, c);
		}
		if (channels == 4)
			out[3] = to_byte(p[3]);
	}
}

int align_frame_srgb8(const align_frame *f, int channels,
                      const float background[3], unsigned char *out,
                      align_error *err)
{
	if (!out)
		return align__fail(err, ALIGN_EINVAL, "NULL output");
	if (channels != 3 && channels != 4)
		return align__fail(err, ALIGN_EINVAL, "channels must be 3 or 4, "
		                   "not %d", channels);
	const float *bg;
	int rc = check(f, background, &bg, err);
	if (rc < 0)
		return rc;
	encode(f, channels, bg, out);
	return 0;
}

int align_frame_write_ppm(const align_frame *f, FILE *out,
                          const float background[3], align_error *err)
{
	if (!out)
		return align__fail(err, ALIGN_EINVAL, "NULL stream");
	const float *bg;
	int rc = check(f, background, &bg, err);
	if (rc < 0)
		return rc;
	size_t n = f->w * f->h * 3;
	unsigned char *px = malloc(n);
	if (!px)
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	encode(f, 3, bg, px);
	/* Flush so a consumer at the other end of a pipe gets the whole frame
	 * now, and so a closed pipe is reported here. */
	if (fprintf(out, "P6\n%zu %zu\n255\n", f->w, f->h) < 0 ||
	    fwrite(px, 1, n, out) != n || fflush(out) != 0) {
		char eb[128];
		int e = errno;
		free(px);
		return align__fail(err, ALIGN_EIO, "writing the PPM frame: %s",
		                   align__syserr(e, eb, sizeof eb));
	}
	free(px);
	return 0;
}
