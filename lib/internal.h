/* Internals shared between libalign's files: align__ names, never installed. */
#ifndef ALIGN_INTERNAL_H
#define ALIGN_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include "align.h"

#if defined(__GNUC__)
#define ALIGN__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ALIGN__PRINTF(a, b)
#endif

/* Fill *err (when not NULL) with code and a formatted message; return code. */
int align__fail(align_error *err, int code, const char *fmt, ...) ALIGN__PRINTF(3, 4);

/* a*b into *out; 0 or ALIGN_EOVERFLOW. */
static inline int align__mul(size_t a, size_t b, size_t *out)
{
	if (a != 0 && b > SIZE_MAX / a)
		return ALIGN_EOVERFLOW;
	*out = a * b;
	return 0;
}

/* The system's text for errno value e, thread-safely, in buf (returned). */
const char *align__syserr(int e, char *buf, size_t n);

/* ---- text parsing (lib/parse.c), shared by transfer functions and angles */

/* Blank for the text formats: space, tab, CR, LF, VT, FF (locale-free). */
static inline int align__blank(int c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' ||
	       c == '\f';
}

/*
 * Read one decimal number starting exactly at s (blanks are not skipped),
 * as strtod() does in the C locale whatever the program's locale; *end is
 * set past it.  The value may be inf or NaN ("inf", "nan", "1e999"): the
 * caller decides.  Hexadecimal is refused.  0, ALIGN_EFORMAT (no number at
 * s) or ALIGN_ENOMEM (no C locale object).
 */
int align__parse_number(const char *s, const char **end, double *out);

/* ---- frames (lib/frame.c), shared with lib/exr.c */

/*
 * Check that f is a usable frame whose every value v has |v| <= limit
 * (HUGE_VALF: finite only; NaN always fails).  0, ALIGN_EINVAL,
 * ALIGN_EDIMS, or ALIGN_ERANGE naming the first bad pixel and channel.
 */
int align__frame_check(const align_frame *f, float limit, align_error *err);

#endif
