/* Locale-independent numbers in text, read and written (internal.h). */
#include <locale.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include "internal.h"

/*
 * strtod() and printf's %g follow LC_NUMERIC, so a program that called
 * setlocale() for a language with a decimal comma would read "0.5" as 0
 * and write "0,5".  The library must not touch the process-wide locale (no
 * global state), so it switches only this thread to the C locale for the
 * call with uselocale(); glibc hands out its static C locale object for
 * newlocale(..., "C", 0), so this costs no allocation.  Returns the
 * thread's locale to restore with leave_c(), or (locale_t)0 when there is
 * no C locale object (then nothing changed).
 */
static locale_t enter_c(locale_t *c)
{
	*c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
	return *c == (locale_t)0 ? (locale_t)0 : uselocale(*c);
}

static void leave_c(locale_t c, locale_t old)
{
	uselocale(old);
	freelocale(c);
}

int align__parse_number(const char *s, const char **end, double *out)
{
	locale_t c, old = enter_c(&c);
	if (old == (locale_t)0)
		return ALIGN_ENOMEM;
	char *e;
	double v = strtod(s, &e);
	leave_c(c, old);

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

int align__vsnprintf(char *buf, size_t n, const char *fmt, va_list ap)
{
	locale_t c, old = enter_c(&c);
	/* Without a C locale object, the program's own is all there is: a
	 * message with a decimal comma beats none. */
	int r = vsnprintf(buf, n, fmt, ap);
	if (old != (locale_t)0)
		leave_c(c, old);
	return r;
}

int align__snprintf(char *buf, size_t n, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	int r = align__vsnprintf(buf, n, fmt, ap);
	va_end(ap);
	return r;
}
