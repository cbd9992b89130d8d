/* Numbers in text, the same in every locale (parse.c).  align__ names,
 * never installed. */
#ifndef ALIGN_PARSE_INT_H
#define ALIGN_PARSE_INT_H

#include <stdarg.h>
#include <stddef.h>
#include "core_int.h"

/* ---- numbers in text (lib/parse.c): every format the library reads or
 * writes (NRRD, transfer functions, angles) and every message it forms
 * means "0.5" by 0.5 whatever LC_NUMERIC the program set. */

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
/* vsnprintf() and snprintf() in the C locale: a decimal point, always. */
int align__vsnprintf(char *buf, size_t n, const char *fmt, va_list ap) ALIGN__PRINTF(3, 0);
int align__snprintf(char *buf, size_t n, const char *fmt, ...) ALIGN__PRINTF(3, 4);

#endif
