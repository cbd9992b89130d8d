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

static inline void be32_put(unsigned char *p, uint32_t v)
{
	v = htobe32(v);
	memcpy(p, &v, sizeof v);
}

static inline uint32_t be32_get(const unsigned char *p)
{
	uint32_t v;
	memcpy(&v, p, sizeof v);
	return be32toh(v);
}

static inline void be64_put(unsigned char *p, uint64_t v)
{
	v = htobe64(v);
	memcpy(p, &v, sizeof v);
}

static inline uint64_t be64_get(const unsigned char *p)
{
	uint64_t v;
	memcpy(&v, p, sizeof v);
	return be64toh(v);
}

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

static inline void le32_put(unsigned char *p, uint32_t v)
{
	v = htole32(v);
	memcpy(p, &v, sizeof v);
}

static inline uint32_t le32_get(const unsigned char *p)
{
	uint32_t v;
	memcpy(&v, p, sizeof v);
	return le32toh(v);
}

static inline void le64_put(unsigned char *p, uint64_t v)
{
	v = htole64(v);
	memcpy(p, &v, sizeof v);
}

static inline uint64_t le64_get(const unsigned char *p)
{
	uint64_t v;
	memcpy(&v, p, sizeof v);
	return le64toh(v);
}

#endif
