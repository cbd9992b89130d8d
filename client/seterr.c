/* align_error for the client's pieces (seterr.h). */
#include <stdarg.h>
#include <stdio.h>
#include "../lib/core_int.h" /* align__vfit */
#include "seterr.h"

int set_err(align_error *err, int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	err->code = code;
	align__vfit(err->msg, sizeof err->msg, fmt, ap);
	va_end(ap);
	return code;
}
