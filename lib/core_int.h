/* What every file of libalign shares: failing with a message, checked
 * products.  align__ names, never installed. */
#ifndef ALIGN_CORE_INT_H
#define ALIGN_CORE_INT_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include "align.h"

#if defined(__GNUC__)
#define ALIGN__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ALIGN__PRINTF(a, b)
#endif

/* The message fmt makes into msg (cap bytes), in the C locale; one too
 * long keeps its start and its end, where the reason is, around "...". */
void align__vfit(char *msg, size_t cap, const char *fmt, va_list ap) ALIGN__PRINTF(3, 0);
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

#endif
