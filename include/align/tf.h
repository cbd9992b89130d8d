/*
 * libalign transfer functions: piecewise-linear RGBA over the scalar
 * value.  Part of <align.h>; include that, not this file.
 */
#ifndef ALIGN_TF_H
#define ALIGN_TF_H

#include <stddef.h>

/* ------------------------------------------------------------------------
 * Transfer functions
 *
 * Piecewise-linear RGBA over the scalar value, given by points sorted by
 * value.  Colour is not premultiplied; alpha, in [0, 1], is the opacity of
 * one opacity unit (default one world unit) of material, as VTK, ParaView
 * and VolPack mean it: the renderer composites a step of length ds with
 * 1 - (1 - alpha)^ds, so 1 is opaque at once.  Two points at the same value
 * make a zero-width step.  Colour and opacity are held as floats (so is
 * the wire's copy, which keeps --local and the ring bit-identical): an
 * opacity within 2^-25 of 1 is 1, opaque at once, and one below 2^-126
 * loses precision as a subnormal float (below 2^-150, is 0).
 *
 * Text format: one point per line, "value r g b a", separated by blanks;
 * '#' starts a comment that runs to the end of the line; blank lines are
 * ignored; LF or CRLF line ends.  Numbers are decimal, read as in the C
 * locale whatever the program's locale.
 */
typedef struct align_tf align_tf;

/* Most points a transfer function may have. */
#define ALIGN_TF_MAX_POINTS 65536
/* Opacity at the top of align_tf_ramp(). */
#define ALIGN_TF_RAMP_ALPHA 0.1
/* Largest transfer-function file align_tf_read() accepts: 64 MiB. */
#define ALIGN_TF_MAX_FILE ((size_t)64 << 20)

/*
 * Parse len bytes of text (need not be NUL-terminated) into a new transfer
 * function (*out, owned by the caller, freed with align_tf_destroy()).
 * Rules, each failure naming the line ("line 3: ...") in err:
 *   fewer or more than 5 numbers on a line              ALIGN_EFORMAT
 *   a field that is not a decimal number, a NUL byte    ALIGN_EFORMAT
 *   any field NaN or infinite (also "1e999")            ALIGN_ERANGE
 *   r, g or b outside [0, 1]                            ALIGN_ERANGE
 *   a (opacity) outside [0, 1]                          ALIGN_ERANGE
 *   a value less than the previous point's              ALIGN_EFORMAT
 *   more than ALIGN_TF_MAX_POINTS points                ALIGN_ELIMIT
 * and no points at all is ALIGN_EFORMAT.  Also ALIGN_EINVAL (out NULL, or
 * text NULL with len > 0) and ALIGN_ENOMEM.  On error *out is untouched.
 */
ALIGN_EXTERN int align_tf_parse(const char *text, size_t len, align_tf **out,
                                align_error *err);

/*
 * align_tf_parse() on the contents of the file at path.  More errors:
 * ALIGN_EIO (cannot open or read it; err names the file),
 * ALIGN_EUNSUPPORTED (not a regular file: a FIFO or a device is refused
 * without waiting on it), ALIGN_ELIMIT (larger than ALIGN_TF_MAX_FILE).
 * Parse errors are prefixed
 * with the path ("tf.txt: line 3: ...").
 */
ALIGN_EXTERN int align_tf_read(const char *path, align_tf **out,
                               align_error *err);

/*
 * The default transfer function: a grey ramp from vmin, (0, 0, 0, 0), to
 * vmax, (1, 1, 1, ALIGN_TF_RAMP_ALPHA).  With vmin == vmax it is a step:
 * transparent below vmin, the top colour from vmin on.  Errors: ALIGN_EINVAL
 * (out NULL), ALIGN_ERANGE (vmin or vmax not finite, or vmin > vmax),
 * ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_tf_ramp(align_tf **out, double vmin, double vmax);

/*
 * A transfer function from n points given by value (values[i], non-
 * decreasing) and colour and opacity (rgba[i]), checked by the rules of
 * align_tf_parse() with err naming the point ("point 3: ...").  Built from
 * the points align_tf_point() returns, it is the same function, bit for
 * bit: this is how a transfer function crosses a wire.  ALIGN_EINVAL (NULL),
 * ALIGN_EFORMAT (n = 0, values decreasing), ALIGN_ERANGE, ALIGN_ELIMIT
 * (n > ALIGN_TF_MAX_POINTS), ALIGN_ENOMEM.  On error *out is untouched.
 */
ALIGN_EXTERN int align_tf_from_points(align_tf **out, size_t n,
                                      const double *values,
                                      const float (*rgba)[4],
                                      align_error *err);

/* Free a transfer function; NULL does nothing. */
ALIGN_EXTERN void align_tf_destroy(align_tf *tf);

/*
 * The colour (not premultiplied) and opacity at value, into
 * rgba.  Between two points: linear interpolation.  Below the first point
 * or above the last: that end point.  At a zero-width step, value == step
 * takes the later point (so does any value above it).  A NaN value (or a
 * NULL tf) gives all zero (transparent).  rgba must not be NULL.
 */
ALIGN_EXTERN void align_tf_eval(const align_tf *tf, double value,
                                float rgba[4]);

/* Number of points (at least 1; 0 for a NULL tf). */
ALIGN_EXTERN size_t align_tf_points(const align_tf *tf);

/*
 * Point i, in value order: its value and its rgba (either output may be
 * NULL).  ALIGN_EINVAL if tf is NULL or i >= align_tf_points(tf).
 */
ALIGN_EXTERN int align_tf_point(const align_tf *tf, size_t i, double *value,
                                float rgba[4]);

/*
 * Largest opacity anywhere (the largest of the points'; 0
 * for a NULL tf): a bound for early ray termination and step choice.
 */
ALIGN_EXTERN double align_tf_max_alpha(const align_tf *tf);

/*
 * Empty-space skipping: 1 if the opacity is exactly zero at every value of
 * the closed interval [lo, hi] (lo > hi is taken as [hi, lo]), else 0.  A
 * step whose later point sits at lo only counts from lo on, as in
 * align_tf_eval().  NaN bounds or a NULL tf give 0.  O(log points).
 */
ALIGN_EXTERN int align_tf_empty(const align_tf *tf, double lo, double hi);

#endif
