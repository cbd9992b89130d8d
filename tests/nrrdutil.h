/* Building NRRD files in memory for the NRRD tests. */
#ifndef ALIGN_NRRDUTIL_H
#define ALIGN_NRRDUTIL_H

#include <zlib.h>
#include "testutil.h"

/* header text + len bytes of data, in a malloc'ed buffer. */
static inline unsigned char *cat(const char *hdr, const void *data, size_t len,
                          size_t *total)
{
	size_t h = strlen(hdr);
	unsigned char *b = malloc(h + len + 1);
	assert_non_null(b);
	memcpy(b, hdr, h);
	if (len)
		memcpy(b + h, data, len);
	*total = h + len;
	return b;
}

/* Compress with gzip (wbits 31) or zlib (15) wrapping; malloc'ed. */
static inline unsigned char *zip(const void *in, size_t len, int wbits, size_t *out_len)
{
	z_stream zs;
	memset(&zs, 0, sizeof zs);
	assert_int_equal(deflateInit2(&zs, 9, Z_DEFLATED, wbits, 8,
	                              Z_DEFAULT_STRATEGY), Z_OK);
	size_t cap = deflateBound(&zs, len);
	unsigned char *out = malloc(cap);
	assert_non_null(out);
	zs.next_in = (unsigned char *)(uintptr_t)in;
	zs.avail_in = (uInt)len;
	zs.next_out = out;
	zs.avail_out = (uInt)cap;
	assert_int_equal(deflate(&zs, Z_FINISH), Z_STREAM_END);
	*out_len = cap - zs.avail_out;
	deflateEnd(&zs);
	return out;
}

/* Read buf from memory; expect code rc with key in the message. */
static inline void expect_mem_opts(const void *buf, size_t len, const char *dir,
                                   const align_nrrd_opts *opts, int rc,
                                   const char *key)
{
	align_volume *v = (align_volume *)&v, *const sentinel = v;
	align_error e;
	memset(&e, 0, sizeof e);
	int got = align_nrrd_read_mem_opts(buf, len, dir, opts, &v, &e);
	if (got != rc || !strstr(e.msg, key))
		fail_msg("expected %s with '%s', got %s: '%s' for:\n%.300s",
		         align_err_name(rc), key, align_err_name(got), e.msg,
		         (const char *)buf);
	assert_int_equal(e.code, rc);
	assert_ptr_equal(v, sentinel);
}

static inline void expect_mem(const void *buf, size_t len, const char *dir, int rc,
                              const char *key)
{
	expect_mem_opts(buf, len, dir, NULL, rc, key);
}

/* Random bits, NaN payloads and all: the round trip must keep them. */
static inline void fill_random(align_volume *v, uint64_t seed)
{
	unsigned char *p = v->data;
	for (size_t i = 0; i < align_volume_bytes(v); i++)
		p[i] = (unsigned char)(tu_rand(&seed) >> 56);
}

static inline void assert_same(const align_volume *a, const align_volume *b)
{
	assert_int_equal(a->nx, b->nx);
	assert_int_equal(a->ny, b->ny);
	assert_int_equal(a->nz, b->nz);
	assert_int_equal(a->type, b->type);
	assert_memory_equal(&a->sx, &b->sx, sizeof a->sx);
	assert_memory_equal(&a->sy, &b->sy, sizeof a->sy);
	assert_memory_equal(&a->sz, &b->sz, sizeof a->sz);
	assert_memory_equal(&a->ox, &b->ox, sizeof a->ox);
	assert_memory_equal(&a->oy, &b->oy, sizeof a->oy);
	assert_memory_equal(&a->oz, &b->oz, sizeof a->oz);
	assert_memory_equal(a->data, b->data, align_volume_bytes(a));
}

#endif
