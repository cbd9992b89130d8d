/* Locale-independent number reading for the text formats (internal.h). */
#include <locale.h>
#include <stdlib.h>
#include "internal.h"

/*
 * strtod() follows LC_NUMERIC, so a program that called setlocale() for a
 * language with a decimal comma would read "0.5" as 0.  The library must
 * not touch the process-wide locale (no global state), so it switches only
 * this thread to the C locale for the call with uselocale(); glibc hands
 * out its static C locale object for newlocale(..., "C", 0), so this costs
 * no allocation.
 */
int align__parse_number(const char *s, const char **end, double *out)
{
	locale_t c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
	if (c == (locale_t)0)
		return ALIGN_ENOMEM;
	locale_t old = uselocale(c);
	char *e;
	double v = strtod(s, &e);
	uselocale(old);
	freelocale(c);

	if (e == s || align__blank((unsigned char)s[0]))
		return ALIGN_EFORMAT;
	/* strtod also takes C99 hexadecimal ("0x1p4"); the formats are decimal. */
	for (const char *p = s; p < e; p++)
		if (*p == 'x' || *p == 'X')
			return ALIGN_EFORMAT;
	*end = e;
	*out = v;
	return 0;
}
