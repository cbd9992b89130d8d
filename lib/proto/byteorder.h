/*
 * Fixed-width fields at any (unaligned) address, in the byte order their
 * name says: be (big-endian, network order: the wire protocol, alignd's
 * state file) or le (little-endian: slab files).  Internal; one set for
 * the library, the protocol archive and alignd.
 */
#ifndef ALIGN_BYTEORDER_H
#define ALIGN_BYTEORDER_H

#include <endian.h>
#include <stdint.h>
#include <string.h>

/* NAME_put(p, v) and NAME_get(p) for a TYPE stored as TO (host to the
 * order) says and read back by FROM. */
#define ALIGN__BYTEORDER(name, type, to, from) \
	static inline void name##_put(unsigned char *p, type v) \
	{ \
		v = to(v); \
		memcpy(p, &v, sizeof v); \
	} \
	static inline type name##_get(const unsigned char *p) \
	{ \
		type v; \
		memcpy(&v, p, sizeof v); \
		return from(v); \
	}
ALIGN__BYTEORDER(be16, uint16_t, htobe16, be16toh)
ALIGN__BYTEORDER(be32, uint32_t, htobe32, be32toh)
ALIGN__BYTEORDER(be64, uint64_t, htobe64, be64toh)
ALIGN__BYTEORDER(le32, uint32_t, htole32, le32toh)
ALIGN__BYTEORDER(le64, uint64_t, htole64, le64toh)
#undef ALIGN__BYTEORDER

/* A double as its IEEE-754 bits, big-endian: exact, NaN payloads too. */
static inline void bed_put(unsigned char *p, double d)
{
	uint64_t v;
	memcpy(&v, &d, sizeof v);
	be64_put(p, v);
}

static inline double bed_get(const unsigned char *p)
{
	uint64_t v = be64_get(p);
	double d;
	memcpy(&d, &v, sizeof d);
	return d;
}

#endif
