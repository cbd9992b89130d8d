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

#endif
