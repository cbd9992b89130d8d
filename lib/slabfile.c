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
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>
#include "internal.h"
#include "proto/byteorder.h"

#define HDR 80
static const char magic[8] = {'A', 'L', 'N', 'S', 'L', 'A', 'B', '\n'};

/* CRC-32 of any length (zlib takes uInt at a time). */
static uint32_t crc(const unsigned char *p, size_t n)
{
	uLong c = crc32(0L, Z_NULL, 0);
	while (n) {
		uInt k = n > (1u << 30) ? 1u << 30 : (uInt)n;
		c = crc32(c, p, k);
		p += k, n -= k;
	}
	return (uint32_t)c;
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

int align_slab_save(const align_slab *s, const char *path, align_error *err)
{
	if (!s || !path)
		return align__fail(err, ALIGN_EINVAL, "slab save: no slab or path");
	if (align_slab_sector(s) != 0 || align__slab_busy(s))
		return align__fail(err, ALIGN_ESTATE, "slab save: not in the initial state");
	const int32_t *P = align_slab_pattern(s);
	for (size_t k = 0; k < align_layout_side(align_slab_layout(s)); k++)
		if (P[k])
			return align__fail(err, ALIGN_ESTATE, "slab save: not in the initial state");
	size_t len;
	const unsigned char *data = align__slab_data(s, &len);
	unsigned char h[HDR];
	header(s, len, crc(data, len), h);
	char tmp[4096], eb[128];
	if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
		return align__fail(err, ALIGN_EINVAL, "slab save: path too long");
	FILE *f = fopen(tmp, "wb");
	if (!f)
		return align__fail(err, ALIGN_EIO, "%s: %s", tmp, align__syserr(errno, eb, sizeof eb));
	int ok = fwrite(h, 1, HDR, f) == HDR && fwrite(data, 1, len, f) == len;
	/* On the disk before it takes the name: a crash leaves old or new. */
	ok = fflush(f) == 0 && fsync(fileno(f)) == 0 && ok;
	int e = errno;
	ok = fclose(f) == 0 && ok;
	if (!ok || rename(tmp, path) != 0) {
		e = ok ? errno : e;
		remove(tmp);
		return align__fail(err, ALIGN_EIO, "%s: %s", path, align__syserr(e, eb, sizeof eb));
	}
	return 0;
}

int align_slab_restore(align_slab *s, const char *path, align_error *err)
{
	if (!s || !path)
		return align__fail(err, ALIGN_EINVAL, "slab restore: no slab or path");
	char eb[128];
	FILE *f = fopen(path, "rb");
	if (!f)
		return align__fail(err, ALIGN_EIO, "%s: %s", path, align__syserr(errno, eb, sizeof eb));
	unsigned char h[HDR], want[HDR];
	size_t len, got = fread(h, 1, HDR, f);
	int rc = 0;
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
