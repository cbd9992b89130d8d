/*
 * libalign frames: RGBA images, OpenEXR, PNG-ready sRGB and PPM.  Part of
 * <align.h>; include that, not this file.
 */
#ifndef ALIGN_FRAME_H
#define ALIGN_FRAME_H

#include <stddef.h>
#include <stdio.h>

/* ------------------------------------------------------------------------
 * Frames
 *
 * A frame is W x H pixels of associated (premultiplied) RGBA in float:
 * pixel (i, j), column i from the left and row j from the top, is
 * rgba[4 * (j * w + i) + 0..3].  The struct is public so that a renderer
 * can fill rgba directly; the functions that take a const frame also accept
 * one the caller built around its own buffer.
 */
typedef struct align_frame {
	size_t w, h;  /* 1..ALIGN_FRAME_MAX_SIDE each */
	float *rgba;  /* w*h*4 floats, owned by the frame when made by _create */
} align_frame;

/* Largest width or height of a frame: 32768. */
#define ALIGN_FRAME_MAX_SIDE ((size_t)1 << 15)

/*
 * New w x h frame, every pixel transparent black (all zero), into *out; the
 * caller owns it and frees it with align_frame_destroy().  Errors:
 * ALIGN_EINVAL (out NULL), ALIGN_EDIMS (w or h is 0 or above
 * ALIGN_FRAME_MAX_SIDE), ALIGN_EOVERFLOW (the pixels do not fit in size_t),
 * ALIGN_ENOMEM.  On error *out is untouched.
 */
ALIGN_EXTERN int align_frame_create(align_frame **out, size_t w, size_t h);
/* Free a frame from align_frame_create() and its pixels; NULL does nothing. */
ALIGN_EXTERN void align_frame_destroy(align_frame *f);

/*
 * Write f to path as a single-part scanline OpenEXR file: channels R, G, B,
 * A (stored in EXR's sorted order A, B, G, R), each FLOAT (half = 0) or
 * HALF (half = 1, rounded to nearest); ZIP compression (blocks of 16
 * scanlines); data and display window (0, 0)-(w-1, h-1); increasing-Y line
 * order.  Row 0 of the frame is the top row (EXR's y = 0).
 *
 * The file is written to a new temporary file beside path (path plus
 * ".tmp-" and six characters, created with mode 0666 minus the umask) and
 * renamed over path once complete, so a reader sees either the old file or
 * the whole new frame, never part of one.  The temporary file is removed on
 * every failure.  Nothing is fsync()ed (a frame stream would pay for it on
 * every frame), so after a system crash, as opposed to a crash of the
 * program, the newest frames may be missing or empty.
 *
 * Errors: ALIGN_EINVAL (f, f->rgba or path NULL, path empty, half not 0 or
 * 1), ALIGN_EDIMS (f->w or f->h out of range), ALIGN_ERANGE (a value is NaN
 * or infinite, or, for half, beyond the largest half, 65504: err names the
 * first such pixel and channel; nothing is written), ALIGN_EIO (creating,
 * writing or renaming failed: err names the file and the system's reason),
 * ALIGN_ENOMEM.  err may be NULL.
 */
ALIGN_EXTERN int align_frame_write_exr(const align_frame *f, const char *path,
                                       int half, align_error *err);

/*
 * EXR compressions, by purpose: NONE and RLE cost next to nothing to write
 * (RLE only shrinks runs of equal values: the empty space around a
 * volume); ZIPS and ZIP (zlib over 1 or 16 scanlines) shrink float frames
 * most for archiving; PIZ (wavelet) suits noisy images.
 */
enum {
	ALIGN_EXR_NONE = 0,
	ALIGN_EXR_RLE = 1,
	ALIGN_EXR_ZIPS = 2,
	ALIGN_EXR_ZIP = 3,
	ALIGN_EXR_PIZ = 4
};
/*
 * align_frame_write_exr() with the given compression (ALIGN_EXR_*; the
 * former writes ZIP).  ALIGN_EINVAL for an unknown compression, the rest
 * as align_frame_write_exr().
 */
ALIGN_EXTERN int align_frame_write_exr_as(const align_frame *f, const char *path,
                                          int half, int compression,
                                          align_error *err);

/*
 * align_frame_write_exr_as() with string attributes in the header:
 * attrs is NULL or names and values in turn, ending with a NULL name
 * ({"alignQuality", "full", NULL}).  OpenEXR's convention for attributes
 * of one's own: a name of a prefix of one's own, in camel case, not one
 * of the standard attributes.  ALIGN_EINVAL for a name empty or over 31
 * bytes, a NULL value, or a name OpenEXR has for another type
 * ("channels"); the rest as align_frame_write_exr().
 */
ALIGN_EXTERN int align_frame_write_exr_attrs(const align_frame *f, const char *path,
                                             int half, int compression,
                                             const char *const *attrs,
                                             align_error *err);

/*
 * Read an OpenEXR file into a new frame (*out, owned by the caller).  The
 * first part must be a scanline image; its R, G and B channels must exist
 * and A may be missing (then alpha is 1).  Channels may be HALF or FLOAT
 * and are converted to float; other channels are ignored.  The frame is the
 * data window (any origin; its top row becomes row 0).  Values are taken as
 * they are, NaN included.
 *
 * Errors: ALIGN_EINVAL (NULL argument), ALIGN_EIO (the file cannot be
 * opened or read, or is not a regular file), ALIGN_EFORMAT (not an OpenEXR
 * file, a corrupt one, or a data window that is empty or wider or taller
 * than ALIGN_FRAME_MAX_SIDE -- ALIGN_EDIMS should OpenEXR let such a window
 * through), ALIGN_ETRUNCATED (the file ends early: inside its pixels, or
 * where its header reads on; a header cut inside an attribute reads as a
 * size past the end, ALIGN_EFORMAT), ALIGN_EUNSUPPORTED
 * (tiled or deep part, a missing R/G/B channel, a UINT or subsampled
 * colour channel), ALIGN_ENOMEM.  err names the file and the problem.  On
 * error *out is untouched.
 */
ALIGN_EXTERN int align_frame_read_exr(const char *path, align_frame **out,
                                      align_error *err);

/*
 * f as 8-bit sRGB, what the eight-bit outputs (PNG, PPM) hold: w * h
 * pixels of `channels` bytes each into out, rows top first.
 *   channels 4: straight (not premultiplied) RGBA, as PNG stores it: the
 *     colour is rgb / a (0 where a is 0), then encoded; alpha is
 *     floor(255 a + 1/2), clamped, not encoded (coverage is linear).
 *   channels 3: opaque, composited over the background in linear light:
 *     rgb + (1 - a) * background, then encoded.  background is linear like
 *     the frame (0.5 shows as 188); NULL is black; with 4 channels it is
 *     only checked.
 * The encoding, IEC 61966-2-1's transfer function: a linear value c is
 * clamped to [0, 1], S(c) = 12.92 c for c <= 0.0031308 and
 * 1.055 c^(1/2.4) - 0.055 above, and the byte is floor(255 S(c) + 1/2).
 *
 * Errors: ALIGN_EINVAL (f, f->rgba or out NULL, channels not 3 or 4),
 * ALIGN_EDIMS (f->w or f->h out of range), ALIGN_ERANGE (a pixel value is
 * NaN or infinite, or a background component is not within [0, 1]; out is
 * untouched).
 */
ALIGN_EXTERN int align_frame_srgb8(const align_frame *f, int channels,
                                   const float background[3],
                                   unsigned char *out, align_error *err);

/*
 * Write f as a binary PPM (P6, maxval 255) to out, e.g. a pipe into a video
 * encoder: the 3-channel bytes of align_frame_srgb8(), sRGB composited over
 * the opaque background (NULL: black), so that it looks right in any
 * viewer.  The stream is flushed before returning.
 *
 * Errors: ALIGN_EINVAL (f, f->rgba or out NULL), ALIGN_EDIMS (f->w or f->h
 * out of range), ALIGN_ERANGE (a pixel value is NaN or infinite, or a
 * background component is not within [0, 1]; nothing is written),
 * ALIGN_EIO (writing failed, e.g. the pipe closed), ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_frame_write_ppm(const align_frame *f, FILE *out,
                                       const float background[3],
                                       align_error *err);

/*
 * 1 if a and b have the same size and bit-identical pixels (so NaNs with
 * equal bits compare equal and -0 differs from +0), else 0.  NULL frames
 * compare unequal to everything.
 */
ALIGN_EXTERN int align_frame_equal(const align_frame *a, const align_frame *b);

#endif
