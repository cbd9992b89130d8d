/*
 * align__fail (internal.h), in a file of its own: libalign_mpi.so carries
 * a copy of it (and of parse.c, whose C-locale printing it uses) for the
 * wire codec, which libalign.so does not export.
 */
#include <stdarg.h>
#include <stdio.h>
#include "internal.h"

int align__fail(align_error *err, int code, const char *fmt, ...)
{
	if (err) {
		va_list ap;
		err->code = code;
		va_start(ap, fmt);
		align__vsnprintf(err->msg, sizeof err->msg, fmt, ap);
		va_end(ap);
	}
	return code;
}
