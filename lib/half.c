/*
 * Half floats (frame_int.h): the one rounding of float to half, for --half
 * EXR files and the half frames of the wire.  A file of its own, stateless
 * and free of the rest of the library, so that libalign_mpi can hold a
 * copy beside the wire codec (as it does lib/fail.c).
 */
#include <string.h>
#include "internal.h"

/*
 * Float to half by the bits.  A normal half keeps the float's top 10
 * mantissa bits, the 13 below deciding the rounding; the carry of a round
 * up runs into the exponent, as it should (up to infinity).  Below 2^-14
 * the half is a multiple of 2^-24: the float's mantissa (its leading bit
 * made explicit) shifted down, rounded on what fell off.
 */
uint16_t align__half_from_float(float v)
{
	uint32_t x;
	memcpy(&x, &v, sizeof x);
	uint16_t sign = (uint16_t)(x >> 16 & 0x8000);
	uint32_t a = x & 0x7fffffffu;
	if (a > 0x7f800000u) /* NaN: quiet, the top of its payload kept */
		return (uint16_t)(sign | 0x7e00 | (a >> 13 & 0x3ff));
	if (a >= 0x477ff000u) /* 65520 and up round to infinity */
		return (uint16_t)(sign | 0x7c00);
	uint32_t shift, m;
	if (a >= 0x38800000u) { /* 2^-14 and up: a normal half */
		shift = 13;
		m = a - 0x38000000u; /* the exponent rebiased, 127 to 15 */
	} else {
		uint32_t e = a >> 23;
		if (e < 102) /* below 2^-25: zero */
			return sign;
		shift = 126 - e;
		m = (a & 0x7fffffu) | 0x800000u;
	}
	uint32_t h = m >> shift, rest = m & ((1u << shift) - 1), tie = 1u << (shift - 1);
	h += rest > tie || (rest == tie && (h & 1));
	return (uint16_t)(sign | h);
}

/* The half with bits h as a float: exact, every half is a float. */
float align__half_to_float(unsigned h)
{
	unsigned e = (h >> 10) & 31, m = h & 1023;
	uint32_t bits = (uint32_t)(h >> 15 & 1) << 31;
	float v;
	if (e == 0) {
		v = (float)m * 0x1p-24f;  /* zero or subnormal */
		return bits ? -v : v;
	}
	bits |= e == 31 ? 0x7f800000u | (uint32_t)m << 13 :
	                  (uint32_t)(e + 112) << 23 | (uint32_t)m << 13;
	memcpy(&v, &bits, sizeof v);
	return v;
}
