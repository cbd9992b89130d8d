/*
 * Slab files: a PU's cells in the initial state, on disk, so that a node
 * that restarts can take its slab back without the client uploading the
 * volume again.  A fixed header names the layout and the node and carries a
 * CRC-32 of the cells; a file is written beside its name and renamed into
 * place, so a crash never leaves half a slab under the real name.
 *
 * Header, 80 bytes, little-endian: magic "ALNSLAB\n", u32 version (1),
 * u32 node, u64 nx, ny, nz, voxel_bytes, u32 nodes, partition, pad, u32
 * reserved (0), u64 data bytes, u32 CRC-32 of the data, u32 CRC-32 of the
 * 72 bytes before it.
 */
#if defined(__linux__) && !defined(_GNU_SOURCE)
#define _GNU_SOURCE /* sync_file_range */
#endif
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>
#include "internal.h"
#include "proto/byteorder.h"

#define HDR 80
static const char magic[8] = {'A', 'L', 'N', 'S', 'L', 'A', 'B', '\n'};

/* CRC-32 c carried on over any length (zlib takes uInt at a time). */
static uLong crc_on(uLong c, const unsigned char *p, size_t n)
{
	while (n) {
		uInt k = n > (1u << 30) ? 1u << 30 : (uInt)n;
		c = crc32(c, p, k);
		p += k, n -= k;
	}
	return c;
}

static uint32_t crc(const unsigned char *p, size_t n)
{
	return (uint32_t)crc_on(crc32(0L, Z_NULL, 0), p, n);
}

static void header(const align_slab *s, size_t len, uint32_t dcrc, unsigned char h[HDR])
{
	const align_layout_desc *d = align_layout_desc_of(align_slab_layout(s));
	memset(h, 0, HDR);
	memcpy(h, magic, 8);
	le32_put(h + 8, 1);
	le32_put(h + 12, align_slab_node(s));
	le64_put(h + 16, d->nx);
	le64_put(h + 24, d->ny);
	le64_put(h + 32, d->nz);
	le64_put(h + 40, d->voxel_bytes);
	le32_put(h + 48, d->nodes);
	le32_put(h + 52, (uint32_t)d->partition);
	le32_put(h + 56, d->pad);
	le64_put(h + 64, len);
	le32_put(h + 72, dcrc);
	le32_put(h + 76, crc(h, 76));
}

/* Is the slab in the state its file keeps (sector 0, yaw 0, no step)? */
static int initial(const align_slab *s)
{
	const int32_t *P = align_slab_pattern(s);
	if (align_slab_sector(s) != 0 || align__slab_busy(s))
		return 0;
	for (size_t k = 0; k < align_layout_side(align_slab_layout(s)); k++)
		if (P[k])
			return 0;
	return 1;
}

/* A slab file being written: planes below done are in tmp, their CRC-32 is
 * c; the header comes last, then the sync and the rename. */
struct align_slab_file {
	const align_slab *s;
	int fd, made; /* made: tmp is ours to remove */
	size_t done;
	uLong c;
	char tmp[4096], path[4096];
};

static void drop(align_slab_file *f)
{
	if (f->fd >= 0)
		close(f->fd);
	if (f->made)
		remove(f->tmp);
	free(f);
}

static int sys_fail(align_slab_file *f, align_error *err, const char *name, int e)
{
	char eb[128];
	int rc = align__fail(err, ALIGN_EIO, "%s: %s", name, align__syserr(e, eb, sizeof eb));
	drop(f);
	return rc;
}

/* All of p at offset off, however the system splits it. */
static int put(int fd, const unsigned char *p, size_t n, off_t off)
{
	while (n) {
		ssize_t w = pwrite(fd, p, n, off);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			return w < 0 ? -1 : (errno = EIO, -1);
		p += w, n -= (size_t)w, off += w;
	}
	return 0;
}

int align_slab_save_begin(align_slab_file **out, const align_slab *s, const char *path,
                          align_error *err)
{
	if (!out)
		return align__fail(err, ALIGN_EINVAL, "slab save: nowhere to put the file");
	*out = NULL;
	if (!s || !path)
		return align__fail(err, ALIGN_EINVAL, "slab save: no slab or path");
	if (!initial(s))
		return align__fail(err, ALIGN_ESTATE, "slab save: not in the initial state");
	align_slab_file *f = calloc(1, sizeof *f);
	if (!f)
		return align__fail(err, ALIGN_ENOMEM, "slab save: out of memory");
	if (snprintf(f->tmp, sizeof f->tmp, "%s.tmp", path) >= (int)sizeof f->tmp) {
		free(f);
		return align__fail(err, ALIGN_EINVAL, "slab save: path too long");
	}
	snprintf(f->path, sizeof f->path, "%s", path);
	f->s = s;
	f->c = crc32(0L, Z_NULL, 0);
	f->fd = open(f->tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
	if (f->fd < 0)
		return sys_fail(f, err, f->tmp, errno);
	f->made = 1;
	*out = f;
	return 0;
}

int align_slab_save_planes(align_slab_file *f, size_t planes, align_error *err)
{
	if (!f)
		return align__fail(err, ALIGN_EINVAL, "slab save: no file");
	size_t len, side = align_layout_side(align_slab_layout(f->s));
	const unsigned char *data = align__slab_data(f->s, &len);
	size_t row = len / side;
	if (planes > side) {
		int rc = align__fail(err, ALIGN_EINVAL, "slab save: plane %zu of %zu", planes, side);
		drop(f);
		return rc;
	}
	if (planes <= f->done)
		return 0;
	const unsigned char *p = data + f->done * row;
	size_t n = (planes - f->done) * row;
	off_t off = (off_t)(HDR + f->done * row);
	if (put(f->fd, p, n, off))
		return sys_fail(f, err, f->tmp, errno);
#ifdef SYNC_FILE_RANGE_WRITE
	/* Start the writeback now, without waiting, so that the final sync
	 * finds little left; elsewhere the system's own writeback does it. */
	sync_file_range(f->fd, off, (off_t)n, SYNC_FILE_RANGE_WRITE);
#endif
	f->c = crc_on(f->c, p, n);
	f->done = planes;
	return 0;
}

int align_slab_save_end(align_slab_file *f, align_error *err)
{
	if (!f)
		return align__fail(err, ALIGN_EINVAL, "slab save: no file");
	if (!initial(f->s)) {
		int rc = align__fail(err, ALIGN_ESTATE, "slab save: not in the initial state");
		drop(f);
		return rc;
	}
	int rc = align_slab_save_planes(f, align_layout_side(align_slab_layout(f->s)), err);
	if (rc)
		return rc;
	size_t len;
	align__slab_data(f->s, &len);
	unsigned char h[HDR];
	header(f->s, len, (uint32_t)f->c, h);
	/* On the disk before it takes the name: a crash leaves old or new. */
	if (put(f->fd, h, HDR, 0) || fdatasync(f->fd) != 0)
		return sys_fail(f, err, f->tmp, errno);
	if (close(f->fd) != 0) {
		f->fd = -1;
		return sys_fail(f, err, f->tmp, errno);
	}
	f->fd = -1;
	if (rename(f->tmp, f->path) != 0)
		return sys_fail(f, err, f->path, errno);
	free(f);
	return 0;
}

void align_slab_save_cancel(align_slab_file *f)
{
	if (f)
		drop(f);
}

int align_slab_save(const align_slab *s, const char *path, align_error *err)
{
	align_slab_file *f;
	int rc = align_slab_save_begin(&f, s, path, err);
	return rc ? rc : align_slab_save_end(f, err);
}

int align_slab_restore(align_slab *s, const char *path, align_error *err)
{
	if (!s || !path)
		return align__fail(err, ALIGN_EINVAL, "slab restore: no slab or path");
	int rc = 0;
	/* A FIFO or a device in its place is refused, never waited on. */
	FILE *f = align__fopen_regular(path, "slab file", &rc, err);
	if (!f)
		return rc;
	unsigned char h[HDR], want[HDR];
	size_t len, got = fread(h, 1, HDR, f);
	align__slab_data(s, &len);
	header(s, len, 0, want);
	if (got < 8 || memcmp(h, magic, 8)) {
		rc = align__fail(err, ALIGN_EFORMAT, "%s: not a slab file", path);
	} else if (got < HDR) {
		rc = align__fail(err, ALIGN_ETRUNCATED, "%s: header ends after %zu bytes", path, got);
	} else if (le32_get(h + 76) != crc(h, 76)) {
		rc = align__fail(err, ALIGN_ECHECKSUM, "%s: header checksum mismatch", path);
	} else if (le32_get(h + 8) != 1) {
		rc = align__fail(err, ALIGN_EUNSUPPORTED, "%s: slab file version %u", path,
		                 (unsigned)le32_get(h + 8));
	} else if (memcmp(h + 12, want + 12, 60)) {
		rc = align__fail(err, ALIGN_EMISMATCH,
		                 "%s: slab of node %u of a %llux%llux%llu volume on %u nodes, "
		                 "not this node's (%u)", path, (unsigned)le32_get(h + 12),
		                 (unsigned long long)le64_get(h + 16), (unsigned long long)le64_get(h + 24),
		                 (unsigned long long)le64_get(h + 32), (unsigned)le32_get(h + 48),
		                 align_slab_node(s));
	}
	unsigned char *buf = rc ? NULL : malloc(len ? len : 1);
	if (!rc && !buf)
		rc = align__fail(err, ALIGN_ENOMEM, "%s: no memory for %zu bytes", path, len);
	if (!rc) {
		size_t n = fread(buf, 1, len, f);
		int extra = fgetc(f) != EOF;
		if (n < len)
			rc = align__fail(err, ALIGN_ETRUNCATED, "%s: %zu of %zu data bytes", path, n, len);
		else if (extra)
			rc = align__fail(err, ALIGN_EFORMAT, "%s: data past the slab", path);
		else if (crc(buf, len) != le32_get(h + 72))
			rc = align__fail(err, ALIGN_ECHECKSUM, "%s: data checksum mismatch", path);
	}
	fclose(f);
	if (!rc) /* only now does the slab change */
		rc = align__slab_set_data(s, buf, len);
	free(buf);
	return rc;
}
