/* Reading files the library takes (rawio.c): regular files only, byte
 * sources, gzip, raw data.  align__ names, never installed. */
#ifndef ALIGN_RAWIO_INT_H
#define ALIGN_RAWIO_INT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <zlib.h>
#include "core_int.h"

/* ---- byte sources, gzip, raw data (rawio.c) ---- */

/*
 * fopen(path, "rb") of a regular file only: a FIFO, a device or a
 * directory is refused (ALIGN_EUNSUPPORTED, naming what it is) without
 * blocking or reading from it, so that /dev/zero cannot fill memory and a
 * FIFO without a writer cannot hang the caller.  NULL with *rc and *err
 * set on failure; what names the file in messages.
 */
FILE *align__fopen_regular(const char *path, const char *what, int *rc,
                           align_error *err);

/* Where voxel data come from: a memory buffer or an open file. */
typedef struct align__src {
	FILE *f;                  /* file source, or NULL for memory */
	const unsigned char *mem; /* memory source: mem[pos..len) is left */
	size_t len, pos;
	uint64_t left;            /* bytes left, when known */
	int known;                /* left is exact (memory, regular file) */
	const char *what;         /* names the data in messages: "data" */
} align__src;

void align__src_mem(align__src *s, const void *buf, size_t len,
                    const char *what);
/* File source from f's current position (f stays the caller's). */
void align__src_file(align__src *s, FILE *f, const char *what);
/* Up to n bytes into dst; *got says how many (fewer only at the end). */
int align__src_read(align__src *s, void *dst, size_t n, size_t *got,
                    align_error *err);
/* Skip n bytes / n lines; ETRUNCATED if the data end first. */
int align__src_skip(align__src *s, uint64_t n, align_error *err);
int align__src_skip_lines(align__src *s, uint64_t n, align_error *err);
/* Move to where exactly n bytes are left (NRRD byte skip -1). */
int align__src_tail(align__src *s, size_t n, align_error *err);
/* The rest of s: in place for memory, else read into a buffer returned in
 * *owned (free it; NULL for memory). */
int align__src_all(align__src *s, const unsigned char **data, size_t *len,
                   void **owned, align_error *err);
/*
 * Inflate a gzip or zlib stream (members may follow each other) from s:
 * skip decompressed bytes are dropped, the next need fill dst.  Never
 * produces more than one byte past skip + need; more data is EFORMAT.
 */
int align__inflate(align__src *s, void *dst, size_t need, uint64_t skip,
                   align_error *err);
/* The same a piece at a time: open (skip, need as above), read n bytes
 * after another (the skip is dropped first), finish (the stream must end
 * there), close. */
typedef struct align__gz {
	z_stream zs;
	unsigned char *in;        /* input from a file source; NULL for memory */
	uint64_t made, skip;      /* bytes inflated so far, skip included */
	size_t need;
	int ended, open;          /* a member ended; zs is initialised */
} align__gz;
int align__gz_open(align__gz *g, align__src *s, uint64_t skip, size_t need,
                   align_error *err);
int align__gz_read(align__gz *g, align__src *s, void *dst, size_t n, align_error *err);
int align__gz_finish(align__gz *g, align__src *s, align_error *err);
void align__gz_close(align__gz *g);
/* Whether s can hold a stream of skip + need bytes at deflate's largest
 * ratio: 0, or ETRUNCATED / EOVERFLOW.  Call it before allocating need. */
int align__inflate_fits(const align__src *s, size_t need, uint64_t skip,
                        align_error *err);
/* v's voxels, little-endian, raw or gzip, to f (named path in messages). */
int align__write_data(FILE *f, const align_volume *v, int gzip,
                      const char *path, align_error *err);


/* The system's text for errno value e, thread-safely, in buf (returned). */
const char *align__syserr(int e, char *buf, size_t n);

#endif
