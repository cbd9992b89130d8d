/* Frames: RGBA float images, PPM output (align/frame.h). */
#include <errno.h>
#include <math.h>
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

static unsigned char to_byte(float c)
{
	/* Clamped first (NaN to 0): the conversion then always fits. */
	c = c > 0 ? c : 0;
	c = c < 1 ? c : 1;
	return (unsigned char)(int)(c * 255.0f + 0.5f);
}

int align_frame_write_ppm(const align_frame *f, FILE *out,
                          const float background[3], align_error *err)
{
	static const float black[3] = {0, 0, 0};
	if (!out)
		return align__fail(err, ALIGN_EINVAL, "NULL stream");
	int rc = align__frame_check(f, HUGE_VALF, err);
	if (rc < 0)
		return rc;
	const float *bg = background ? background : black;
	for (int k = 0; k < 3; k++)
		if (!(bg[k] >= 0 && bg[k] <= 1))
			return align__fail(err, ALIGN_ERANGE,
			                   "background component %d (%g) is outside "
			                   "[0, 1]", k, (double)bg[k]);

	unsigned char *row = malloc(f->w * 3);
	if (!row)
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	if (fprintf(out, "P6\n%zu %zu\n255\n", f->w, f->h) < 0)
		goto ioerr;
	for (size_t j = 0; j < f->h; j++) {
		const float *p = f->rgba + j * f->w * 4;
		for (size_t i = 0; i < f->w; i++, p += 4)
			for (int k = 0; k < 3; k++)
				row[3 * i + k] = to_byte(p[k] + (1 - p[3]) * bg[k]);
		if (fwrite(row, 3, f->w, out) != f->w)
			goto ioerr;
	}
	/* Flush so a consumer at the other end of a pipe gets the whole frame
	 * now, and so a closed pipe is reported here. */
	if (fflush(out) != 0)
		goto ioerr;
	free(row);
	return 0;
ioerr:;
	char eb[128];
	int e = errno;
	free(row);
	return align__fail(err, ALIGN_EIO, "writing the PPM frame: %s",
	                   align__syserr(e, eb, sizeof eb));
}
