/*
 * Byte sources, bounded gzip inflation, voxel data output and raw files
 * (align/volume.h, "Raw files"; the NRRD reader and writer build on this).
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include <zlib.h>
#include "internal.h"

#define CHUNK ((size_t)1 << 16)
/* Deflate emits at most 258 bytes per 2 bits of input: a hard bound that
 * rejects absurd sizes before allocating for them. */
#define DEFLATE_MAX_RATIO 1032u

static const char *file_kind(mode_t m)
{
	return S_ISFIFO(m) ? "a FIFO" : S_ISCHR(m) ? "a character device" : S_ISBLK(m) ? "a block device"
	     : S_ISDIR(m) ? "a directory" : S_ISSOCK(m) ? "a socket" : "not a regular file";
}

FILE *align__fopen_regular(const char *path, const char *what, int *rc,
                           align_error *err)
{
	char b[128];
	struct stat st;
	/* O_NONBLOCK: opening a FIFO without a writer must not wait. */
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	FILE *f = NULL;
	if (fd < 0 || fstat(fd, &st) != 0) {
		*rc = align__fail(err, ALIGN_EIO, "cannot open %s '%.160s': %s", what, path,
		                  align__syserr(errno, b, sizeof b));
	} else if (!S_ISREG(st.st_mode)) {
		*rc = align__fail(err, ALIGN_EUNSUPPORTED, "%s '%.160s' is %s, not a regular file",
		                  what, path, file_kind(st.st_mode));
	} else if (fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) & ~O_NONBLOCK) != 0 ||
	           !(f = fdopen(fd, "rb"))) {
		*rc = align__fail(err, ALIGN_EIO, "cannot open %s '%.160s': %s", what, path,
		                  align__syserr(errno, b, sizeof b));
	}
	if (!f && fd >= 0)
		close(fd);
	return f;
}

void align__src_mem(align__src *s, const void *buf, size_t len,
                    const char *what)
{
	memset(s, 0, sizeof *s);
	s->mem = buf;
	s->len = len;
	s->left = len;
	s->known = 1;
	s->what = what;
}

void align__src_file(align__src *s, FILE *f, const char *what)
{
	struct stat st;
	off_t at = ftello(f);

	memset(s, 0, sizeof *s);
	s->f = f;
	s->what = what;
	if (at >= 0 && fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode)) {
		s->known = 1;
		s->left = st.st_size > at ? (uint64_t)(st.st_size - at) : 0;
	}
}

static int src_ioerr(align__src *s, align_error *err)
{
	char b[128];
	return align__fail(err, ALIGN_EIO, "%s: read failed: %s", s->what,
	                   align__syserr(errno, b, sizeof b));
}

int align__src_read(align__src *s, void *dst, size_t n, size_t *got,
                    align_error *err)
{
	size_t k;

	if (!s->f) {
		k = s->len - s->pos < n ? s->len - s->pos : n;
		memcpy(dst, s->mem + s->pos, k);
		s->pos += k;
	} else {
		k = fread(dst, 1, n, s->f);
		if (k < n && ferror(s->f))
			return src_ioerr(s, err);
	}
	if (s->known)
		s->left = s->left > k ? s->left - k : 0;
	*got = k;
	return 0;
}

int align__src_skip(align__src *s, uint64_t n, align_error *err)
{
	unsigned char buf[4096];

	if (s->known && s->left < n)
		return align__fail(err, ALIGN_ETRUNCATED,
		                   "%s: byte skip %llu passes the end (%llu bytes left)",
		                   s->what, (unsigned long long)n,
		                   (unsigned long long)s->left);
	if (!s->f) {
		s->pos += (size_t)n;
		s->left -= n;
		return 0;
	}
	if (s->known && n <= (uint64_t)LLONG_MAX && fseeko(s->f, (off_t)n, SEEK_CUR) == 0) {
		s->left -= n;
		return 0;
	}
	while (n > 0) { /* not seekable: read and drop */
		size_t got, want = n < sizeof buf ? (size_t)n : sizeof buf;
		int rc = align__src_read(s, buf, want, &got, err);
		if (rc)
			return rc;
		if (got == 0)
			return align__fail(err, ALIGN_ETRUNCATED,
			                   "%s: byte skip passes the end", s->what);
		n -= got;
	}
	return 0;
}

int align__src_skip_lines(align__src *s, uint64_t n, align_error *err)
{
	uint64_t done = 0;

	while (done < n) {
		unsigned char c;
		size_t got;
		int rc = align__src_read(s, &c, 1, &got, err);
		if (rc)
			return rc;
		if (got == 0)
			return align__fail(err, ALIGN_ETRUNCATED,
			                   "%s: line skip %llu passes the end after %llu lines",
			                   s->what, (unsigned long long)n,
			                   (unsigned long long)done);
		done += c == '\n';
	}
	return 0;
}

int align__src_tail(align__src *s, size_t n, align_error *err)
{
	if (!s->known)
		return align__fail(err, ALIGN_EUNSUPPORTED,
		                   "%s: byte skip -1 needs a regular file", s->what);
	if (s->left < n)
		return align__fail(err, ALIGN_ETRUNCATED,
		                   "%s: expected %zu bytes, got %llu", s->what, n,
		                   (unsigned long long)s->left);
	return align__src_skip(s, s->left - n, err);
}

int align__src_all(align__src *s, const unsigned char **data, size_t *len,
                   void **owned, align_error *err)
{
	unsigned char *buf = NULL;
	size_t n = 0, cap = 0, got;
	int rc;

	*owned = NULL;
	if (!s->f) { /* memory: no copy */
		*data = s->mem + s->pos;
		*len = s->len - s->pos;
		s->pos = s->len;
		s->left = 0;
		return 0;
	}
	if (s->known && s->left > SIZE_MAX - 1)
		return align__fail(err, ALIGN_EOVERFLOW, "%s: too large for memory", s->what);
	do {
		if (n == cap) {
			size_t want = s->known && cap == 0 ? (size_t)s->left + 1 : cap ? 2 * cap : CHUNK;
			unsigned char *t = want > cap ? realloc(buf, want) : NULL;
			if (!t) {
				free(buf);
				return align__fail(err, ALIGN_ENOMEM, "%s: out of memory", s->what);
			}
			buf = t;
			cap = want;
		}
		if ((rc = align__src_read(s, buf + n, cap - n, &got, err)) != 0) {
			free(buf);
			return rc;
		}
		n += got;
	} while (got > 0);
	*data = buf;
	*len = n;
	*owned = buf;
	return 0;
}

static int zfail(align__src *s, z_stream *zs, int zrc, align_error *err)
{
	const char *m = zs->msg ? zs->msg : "invalid stream";
	if (zrc == Z_MEM_ERROR)
		return align__fail(err, ALIGN_ENOMEM, "%s: out of memory in zlib",
		                   s->what);
	if (strstr(m, "check"))
		if (strstr(m, "incorrect data") || strstr(m, "incorrect length"))
			return align__fail(err, ALIGN_ECHECKSUM,
			                   "%s: gzip stream: %s", s->what, m);
	return align__fail(err, ALIGN_EFORMAT, "%s: corrupt gzip stream: %s",
	                   s->what, m);
}

/* Give zs more input; 0 with zs->avail_in == 0 at the end of the data. */
static int refill(align__src *s, z_stream *zs, unsigned char *buf,
                  align_error *err)
{
	size_t got;
	int rc;

	if (!s->f) {
		size_t k = s->len - s->pos;
		if (k > UINT_MAX)
			k = UINT_MAX;
		zs->next_in = (unsigned char *)(uintptr_t)(s->mem + s->pos);
		zs->avail_in = (uInt)k;
		s->pos += k;
		s->left -= k;
		return 0;
	}
	rc = align__src_read(s, buf, CHUNK, &got, err);
	zs->next_in = buf;
	zs->avail_in = (uInt)got;
	return rc;
}

int align__inflate_fits(const align__src *s, size_t need, uint64_t skip,
                        align_error *err)
{
	uint64_t total = skip + need;

	if (total < skip)
		return align__fail(err, ALIGN_EOVERFLOW, "%s: byte skip overflows",
		                   s->what);
	if (s->known && s->left < UINT64_MAX / DEFLATE_MAX_RATIO - 1 &&
	    total > (s->left + 1) * DEFLATE_MAX_RATIO)
		return align__fail(err, ALIGN_ETRUNCATED,
		                   "%s: expected %zu bytes, but %llu bytes of gzip "
		                   "cannot hold them", s->what, need,
		                   (unsigned long long)s->left);
	return 0;
}

int align__gz_open(align__gz *g, align__src *s, uint64_t skip, size_t need,
                   align_error *err)
{
	memset(g, 0, sizeof *g);
	g->need = need;
	g->skip = skip;
	if (s->f && !(g->in = malloc(CHUNK)))
		return align__fail(err, ALIGN_ENOMEM, "%s: out of memory", s->what);
	if (inflateInit2(&g->zs, 15 + 32) != Z_OK) { /* 15 + 32: gzip or zlib */
		free(g->in);
		g->in = NULL;
		return align__fail(err, ALIGN_ENOMEM, "%s: zlib init failed", s->what);
	}
	g->open = 1;
	return 0;
}

void align__gz_close(align__gz *g)
{
	if (g->open)
		inflateEnd(&g->zs);
	free(g->in);
	memset(g, 0, sizeof *g);
}

/* Up to room bytes into out, across members: one inflate call.  At the
 * end of the data a member still open is ETRUNCATED; after the need was
 * met, ended says the last member finished. */
static int gz_step(align__gz *g, align__src *s, unsigned char *out, uInt room,
                   align_error *err)
{
	z_stream *zs = &g->zs;
	int rc;
	if (zs->avail_in == 0) {
		if ((rc = refill(s, zs, g->in, err)) != 0)
			return rc;
		if (zs->avail_in == 0) {
			uint64_t got = g->made > g->skip ? g->made - g->skip : 0;
			if (g->made < g->skip + g->need)
				return align__fail(err, ALIGN_ETRUNCATED,
				                   "%s: gzip stream ends after %llu of %zu bytes",
				                   s->what, (unsigned long long)got, g->need);
			return align__fail(err, ALIGN_ETRUNCATED,
			                   "%s: gzip stream is truncated (no end marker)", s->what);
		}
	}
	if (g->ended) { /* a member ended short of the need: the next one */
		if (inflateReset(zs) != Z_OK)
			return zfail(s, zs, Z_STREAM_ERROR, err);
		g->ended = 0;
	}
	zs->next_out = out;
	zs->avail_out = room;
	int zrc = inflate(zs, Z_NO_FLUSH);
	g->made += room - zs->avail_out;
	if (g->made > g->skip + g->need)
		return align__fail(err, ALIGN_EFORMAT,
		                   "%s: gzip stream holds more data than sizes say "
		                   "(%zu bytes)", s->what, g->need);
	if (zrc == Z_STREAM_END)
		g->ended = 1;
	else if (zrc != Z_OK && !(zrc == Z_BUF_ERROR && zs->avail_in == 0))
		return zfail(s, zs, zrc, err);
	return 0;
}

int align__gz_read(align__gz *g, align__src *s, void *dst, size_t n, align_error *err)
{
	unsigned char scratch[4096];
	int rc = 0;
	/* The skip first, dropped; then n bytes into dst. */
	while (!rc && g->made < g->skip) {
		uint64_t k = g->skip - g->made;
		rc = gz_step(g, s, scratch, (uInt)(k < sizeof scratch ? k : sizeof scratch), err);
	}
	uint64_t end = g->made + n;
	while (!rc && g->made < end) {
		size_t k = (size_t)(end - g->made);
		unsigned char *at = (unsigned char *)dst + (n - k);
		rc = gz_step(g, s, at, k > UINT_MAX ? UINT_MAX : (uInt)k, err);
	}
	return rc;
}

/* A member begins whose first byte (0x1f) the read before held: inflate
 * from a fresh start takes it, then goes on with the input in hand. */
static int carry_magic(align__gz *g, align__src *s, align_error *err)
{
	z_stream *zs = &g->zs;
	static const unsigned char first = 0x1f;
	unsigned char one;
	Bytef *in = zs->next_in;
	uInt have = zs->avail_in;
	if (inflateReset(zs) != Z_OK)
		return zfail(s, zs, Z_STREAM_ERROR, err);
	g->ended = 0;
	zs->next_in = (Bytef *)(uintptr_t)&first;
	zs->avail_in = 1;
	zs->next_out = &one;
	zs->avail_out = 1;
	int zrc = inflate(zs, Z_NO_FLUSH);
	if (zrc != Z_OK || zs->avail_in != 0)
		return zfail(s, zs, zrc == Z_OK ? Z_DATA_ERROR : zrc, err);
	zs->next_in = in;
	zs->avail_in = have;
	return 0;
}

int align__gz_finish(align__gz *g, align__src *s, align_error *err)
{
	unsigned char one;
	int rc = 0;
	/* Ask for one byte more until the member ends: any is too many. */
	while (!rc && !g->ended)
		rc = gz_step(g, s, &one, 1, err);
	/* A further member is more of the stream: it may add nothing.  Other
	 * bytes after the stream are not the data's (align/volume.h). */
	z_stream *zs = &g->zs;
	for (;;) {
		if (!rc && zs->avail_in == 0)
			rc = refill(s, zs, g->in, err);
		if (rc || zs->avail_in == 0 || zs->next_in[0] != 0x1f)
			break;
		if (zs->avail_in == 1) { /* the magic split across two reads */
			zs->avail_in = 0;
			if ((rc = refill(s, zs, g->in, err)) != 0 || zs->avail_in == 0 ||
			    zs->next_in[0] != 0x8b || (rc = carry_magic(g, s, err)) != 0)
				break;
		} else if (zs->next_in[1] != 0x8b) {
			break;
		}
		do
			rc = gz_step(g, s, &one, 1, err);
		while (!rc && !g->ended);
	}
	return rc;
}

int align__inflate(align__src *s, void *dst, size_t need, uint64_t skip,
                   align_error *err)
{
	align__gz g;
	int rc = align__inflate_fits(s, need, skip, err);
	if (rc || (rc = align__gz_open(&g, s, skip, need, err)) != 0)
		return rc;
	if ((rc = align__gz_read(&g, s, dst, need, err)) == 0)
		rc = align__gz_finish(&g, s, err);
	align__gz_close(&g);
	return rc;
}

static int write_failed(const char *path, align_error *err)
{
	char b[128];
	return align__fail(err, ALIGN_EIO, "cannot write '%s': %s", path,
	                   align__syserr(errno, b, sizeof b));
}

/* Deflate zs's input (and finish the stream when last) into f. */
static int deflate_out(z_stream *zs, int last, unsigned char *zout, FILE *f,
                       const char *path, align_error *err)
{
	int flush = last ? Z_FINISH : Z_NO_FLUSH, zrc;
	do {
		zs->next_out = zout;
		zs->avail_out = (uInt)CHUNK;
		zrc = deflate(zs, flush);
		if (zrc == Z_STREAM_ERROR)
			return align__fail(err, ALIGN_EIO, "'%s': zlib deflate failed",
			                   path);
		size_t have = CHUNK - zs->avail_out;
		if (have && fwrite(zout, 1, have, f) != have)
			return write_failed(path, err);
	} while (zs->avail_out == 0 || (last && zrc != Z_STREAM_END));
	return 0;
}

int align__write_data(FILE *f, const align_volume *v, int gzip,
                      const char *path, align_error *err)
{
	size_t es = align_type_size(v->type), total = align_volume_bytes(v);
	int swap = align__host_big_endian() && es > 1;
	const unsigned char *p = v->data;
	unsigned char *tmp = NULL, *zout = NULL;
	z_stream zs;
	int rc = 0;

	if ((swap && !(tmp = malloc(CHUNK))) || (gzip && !(zout = malloc(CHUNK)))) {
		free(tmp);
		return align__fail(err, ALIGN_ENOMEM, "'%s': out of memory", path);
	}
	memset(&zs, 0, sizeof zs);
	/* 15 + 16: a gzip (not zlib) wrapper, what "encoding: gzip" names. */
	if (gzip && deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16,
	                         8, Z_DEFAULT_STRATEGY) != Z_OK) {
		free(tmp);
		free(zout);
		return align__fail(err, ALIGN_ENOMEM, "'%s': zlib init failed", path);
	}
	for (size_t off = 0; !rc && off < total;) { /* total > 0 */
		size_t k = total - off < CHUNK ? total - off : CHUNK;
		const unsigned char *chunk = p + off;
		if (swap && k > 0) { /* CHUNK is a multiple of every voxel size */
			memcpy(tmp, chunk, k);
			align__swap_bytes(tmp, k / es, es);
			chunk = tmp;
		}
		off += k;
		if (!gzip) {
			if (fwrite(chunk, 1, k, f) != k)
				rc = write_failed(path, err);
			continue;
		}
		zs.next_in = (unsigned char *)(uintptr_t)chunk;
		zs.avail_in = (uInt)k;
		rc = deflate_out(&zs, off == total, zout, f, path, err);
	}
	if (gzip)
		deflateEnd(&zs);
	free(tmp);
	free(zout);
	return rc;
}

int align_raw_read(const char *path, size_t nx, size_t ny, size_t nz,
                   int type, int big_endian, align_volume **out,
                   align_error *err)
{
	size_t need, got;
	align_volume *v = NULL;
	align__src s;
	FILE *f;
	int rc;

	if (!path || !out)
		return align__fail(err, ALIGN_EINVAL, "raw: NULL %s",
		                   path ? "output" : "path");
	if ((rc = align__volume_size(nx, ny, nz, type, &need, err)) != 0)
		return rc;
	if (!(f = align__fopen_regular(path, "raw volume", &rc, err)))
		return rc;
	align__src_file(&s, f, path);
	if (s.known && s.left != need) {
		rc = align__fail(err, s.left < need ? ALIGN_ETRUNCATED : ALIGN_EFORMAT,
		                 "'%s': file has %llu bytes, %zu x %zu x %zu %s needs %zu",
		                 path, (unsigned long long)s.left, nx, ny, nz,
		                 align_type_name(type), need);
		goto out;
	}
	if ((rc = align__volume_new(&v, nx, ny, nz, type, err)) != 0)
		goto out;
	if ((rc = align__src_read(&s, v->data, need, &got, err)) != 0)
		goto out;
	if (got < need) {
		rc = align__fail(err, ALIGN_ETRUNCATED, "'%s': expected %zu bytes, got %zu",
		                 path, need, got);
		goto out;
	}
	if (fgetc(f) != EOF) {
		rc = align__fail(err, ALIGN_EFORMAT, "'%s': longer than %zu bytes",
		                 path, need);
		goto out;
	}
	if ((big_endian != 0) != align__host_big_endian())
		align__swap_bytes(v->data, need / align_type_size(type),
		                  align_type_size(type));
	*out = v;
	v = NULL;
out:
	align_volume_destroy(v);
	fclose(f);
	return rc;
}
