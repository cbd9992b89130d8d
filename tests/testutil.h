/* What every cmocka test includes (cmocka 1.1 wants these headers first). */
#ifndef ALIGN_TESTUTIL_H
#define ALIGN_TESTUTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "align.h"

/* Assert a libalign call succeeded, printing the error's text if not. */
#define AOK(call)                                                          \
	do {                                                               \
		int rc_ = (call);                                          \
		if (rc_ != 0)                                              \
			fail_msg("%s -> %s (%s)", #call, align_err_name(rc_), \
			         align_strerror(rc_));                     \
	} while (0)

/* Small deterministic generator for tests (xorshift64*). */
static inline uint64_t tu_rand(uint64_t *s)
{
	*s ^= *s >> 12;
	*s ^= *s << 25;
	*s ^= *s >> 27;
	return *s * 2685821657736338717ULL;
}

/* Uniform double in [0, 1). */
static inline double tu_unit(uint64_t *s)
{
	return (double)(tu_rand(s) >> 11) * (1.0 / 9007199254740992.0);
}

/* A whole file's bytes (malloc'd), and how many. */
static inline unsigned char *tu_slurp(const char *p, size_t *n)
{
	FILE *f = fopen(p, "rb");
	if (!f)
		fail_msg("%s: cannot open it", p);
	fseek(f, 0, SEEK_END);
	*n = (size_t)ftell(f);
	rewind(f);
	unsigned char *b = malloc(*n ? *n : 1);
	assert_non_null(b);
	assert_int_equal(fread(b, 1, *n, f), *n);
	fclose(f);
	return b;
}

#endif
