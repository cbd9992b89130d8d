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
/* ---- volumes (volume.c) ---- */

/* align_volume_create() that also explains a failure in *err. */
int align__volume_new(align_volume **out, size_t nx, size_t ny, size_t nz,
                      int type, align_error *err);
/* 1 on a big-endian host, 0 on a little-endian one. */
int align__host_big_endian(void);
/* Reverse the bytes of each of count items of size bytes (size 1: no-op). */
void align__swap_bytes(void *data, size_t count, size_t size);
/* strerror(errnum) into buf, thread-safely; returns buf. */
const char *align__errtext(int errnum, char *buf, size_t len);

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

/* ---- volumes (volume.c) ---- */

/* align_volume_create() that also explains a failure in *err. */
int align__volume_new(align_volume **out, size_t nx, size_t ny, size_t nz,
                      int type, align_error *err);
/* 1 on a big-endian host, 0 on a little-endian one. */
int align__host_big_endian(void);
/* Reverse the bytes of each of count items of size bytes (size 1: no-op). */
void align__swap_bytes(void *data, size_t count, size_t size);
/* strerror(errnum) into buf, thread-safely; returns buf. */
const char *align__errtext(int errnum, char *buf, size_t len);

#endif
