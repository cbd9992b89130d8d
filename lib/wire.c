/*
 * The wire protocol (align/wire.h): framing, compression and the decoder
 * (the typed payloads are in wire_msg.c).  Everything a peer sends is length-checked before it
 * is read; nothing here trusts a length it has not compared with a limit.
 */
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include "wire_int.h"

/* ------------------------------------------------------------------------
 * Framing
 */
static void put_header(unsigned char *h, unsigned type, unsigned flags, uint32_t id,
                       size_t len)
{
	put32(h, ALIGN_WIRE_MAGIC);
	h[4] = ALIGN_WIRE_VERSION;
	h[5] = (unsigned char)type;
	h[6] = (unsigned char)(flags >> 8);
	h[7] = (unsigned char)flags;
	put32(h + 8, id);
	put32(h + 12, (uint32_t)len);
	put32(h + 16, 0);
	uLong crc = crc32(0L, h, ALIGN_WIRE_HEADER);
	/* zlib's crc32 takes uInt lengths: feed big payloads in pieces. */
	const unsigned char *p = h + ALIGN_WIRE_HEADER;
	for (size_t left = len; left;) {
		uInt n = left > (1u << 30) ? (1u << 30) : (uInt)left;
		crc = crc32(crc, p, n);
		p += n;
		left -= n;
	}
	put32(h + 16, (uint32_t)crc);
}

/* Replace frame *buf (payload of len bytes) by its deflated form when that
 * is smaller; on any failure the plain frame stands. */
static void try_deflate(unsigned char **buf, size_t *len)
{
	if (*len > 0xffffffffu || *len > (size_t)ULONG_MAX)
		return;
	uLong bound = compressBound((uLong)*len);
	if (bound >= *len)
		bound = (uLong)*len; /* a bigger result is useless anyway */
	unsigned char *z = malloc(ALIGN_WIRE_HEADER + 4 + (size_t)bound);
	if (!z)
		return;
	uLongf zlen = bound;
	int rc = compress2(z + ALIGN_WIRE_HEADER + 4, &zlen, *buf + ALIGN_WIRE_HEADER,
	                   (uLong)*len, 1);
	if (rc != Z_OK || zlen + 4 >= *len) {
		free(z);
		return;
	}
	put32(z + ALIGN_WIRE_HEADER, (uint32_t)*len);
	free(*buf);
	*buf = z;
	*len = zlen + 4;
}

int align_msg_encode(const align_msg *m, size_t zmin, unsigned char **out, size_t *len)
{
	if (!out || !len)
		return ALIGN_EINVAL;
	*out = NULL;
	*len = 0;
	if (!m)
		return ALIGN_EINVAL;
	unsigned char fixed[ALIGN__WIRE_FIXED_MAX];
	size_t flen;
	const void *bulk;
	size_t blen;
	int rc = align__wire_fixed(m, fixed, &flen, &bulk, &blen);
	if (rc)
		return rc;
	if (blen > ALIGN_WIRE_MAX - flen)
		return ALIGN_ELIMIT;
	size_t plen = flen + blen;
	unsigned char *buf = malloc(ALIGN_WIRE_HEADER + plen);
	if (!buf)
		return ALIGN_ENOMEM;
	memcpy(buf + ALIGN_WIRE_HEADER, fixed, flen);
	if (blen)
		memcpy(buf + ALIGN_WIRE_HEADER + flen, bulk, blen);
	unsigned flags = 0;
	if (zmin && plen >= zmin) {
		size_t before = plen;
		try_deflate(&buf, &plen);
		if (plen != before)
			flags |= ALIGN_WIRE_F_DEFLATE;
	}
	put_header(buf, m->type, flags, m->id, plen);
	*out = buf;
	*len = ALIGN_WIRE_HEADER + plen;
	return 0;
}

/* ------------------------------------------------------------------------
 * The incremental decoder
 */
struct align_wire_decoder {
	size_t max;
	unsigned char hdr[ALIGN_WIRE_HEADER];
	size_t hlen;           /* header bytes held */
	unsigned char *buf;    /* wire payload of the current message */
	size_t cap, have, need;
	unsigned char *raw;    /* inflated payload */
	size_t rawcap;
	int err;
	char msg[128];
};

int align_wire_decoder_create(align_wire_decoder **out, size_t max_payload)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (max_payload == 0 || max_payload > ALIGN_WIRE_MAX)
		return ALIGN_EINVAL;
	align_wire_decoder *d = calloc(1, sizeof *d);
	if (!d)
		return ALIGN_ENOMEM;
	d->max = max_payload;
	*out = d;
	return 0;
}

void align_wire_decoder_destroy(align_wire_decoder *d)
{
	if (!d)
		return;
	free(d->buf);
	free(d->raw);
	free(d);
}

static int fail(align_wire_decoder *d, int code, const char *fmt, ...) ALIGN__PRINTF(3, 4);
static int fail(align_wire_decoder *d, int code, const char *fmt, ...)
{
	va_list ap;
	d->err = code;
	va_start(ap, fmt);
	vsnprintf(d->msg, sizeof d->msg, fmt, ap);
	va_end(ap);
	return code;
}

static int check_header(align_wire_decoder *d)
{
	const unsigned char *h = d->hdr;
	uint32_t magic = get32(h);
	if (magic != ALIGN_WIRE_MAGIC)
		return fail(d, ALIGN_EPROTO, "bad magic 0x%08lx (want 0x%08lx)",
		            (unsigned long)magic, (unsigned long)ALIGN_WIRE_MAGIC);
	if (h[4] != ALIGN_WIRE_VERSION)
		return fail(d, ALIGN_EUNSUPPORTED, "protocol version %u (this is version %u)",
		            h[4], ALIGN_WIRE_VERSION);
	unsigned flags = (unsigned)h[6] << 8 | h[7];
	if (flags & ~ALIGN_WIRE_F_DEFLATE)
		return fail(d, ALIGN_EUNSUPPORTED, "unknown flags 0x%04lx", (unsigned long)flags);
	size_t len = get32(h + 12);
	/* A deflated payload carries 4 more bytes and must be smaller than
	 * what it inflates to, so the same limit bounds both. */
	if (len > d->max)
		return fail(d, ALIGN_ELIMIT, "payload of %lu bytes exceeds the limit of %lu",
		            (unsigned long)len, (unsigned long)d->max);
	if ((flags & ALIGN_WIRE_F_DEFLATE) && len < 4)
		return fail(d, ALIGN_EFORMAT, "deflated payload of only %lu bytes", (unsigned long)len);
	d->need = len;
	d->have = 0;
	return 0;
}

/* The message is all here: check it and fill f. */
static int complete(align_wire_decoder *d, align_wire_frame *f)
{
	unsigned char h[ALIGN_WIRE_HEADER];
	memcpy(h, d->hdr, sizeof h);
	uint32_t want = get32(h + 16);
	memset(h + 16, 0, 4);
	uLong crc = crc32(0L, h, sizeof h);
	if (d->need)
		crc = crc32(crc, d->buf, (uInt)d->need); /* need <= 2^30 */
	if ((uint32_t)crc != want)
		return fail(d, ALIGN_ECHECKSUM, "checksum 0x%08lx, header says 0x%08lx",
		            (unsigned long)(uint32_t)crc, (unsigned long)want);
	f->type = h[5];
	f->flags = (unsigned)h[6] << 8 | h[7];
	f->id = get32(h + 8);
	f->wire_len = ALIGN_WIRE_HEADER + d->need;
	f->payload = d->buf;
	f->len = d->need;
	if (f->flags & ALIGN_WIRE_F_DEFLATE) {
		size_t raw = get32(d->buf);
		if (raw > d->max)
			return fail(d, ALIGN_ELIMIT, "inflated payload of %lu bytes exceeds %lu",
			            (unsigned long)raw, (unsigned long)d->max);
		/* Deflate cannot expand more than 1032:1 (258 bytes per 2 bits):
		 * a claim beyond that is false, refuse it before allocating. */
		if (raw / 1032 > d->need - 4)
			return fail(d, ALIGN_EFORMAT, "%lu deflated bytes cannot inflate to %lu",
			            (unsigned long)(d->need - 4), (unsigned long)raw);
		if (raw > d->rawcap) {
			unsigned char *b = realloc(d->raw, raw ? raw : 1);
			if (!b)
				return fail(d, ALIGN_ENOMEM, "no memory for %lu bytes", (unsigned long)raw);
			d->raw = b;
			d->rawcap = raw;
		}
		uLongf got = (uLongf)raw;
		int zr = uncompress(d->raw, &got, d->buf + 4, (uLong)(d->need - 4));
		if (zr != Z_OK || got != raw)
			return fail(d, ALIGN_EFORMAT, "deflated payload does not inflate to %lu bytes",
			            (unsigned long)raw);
		f->payload = d->raw;
		f->len = raw;
	}
	d->hlen = 0;
	d->have = d->need = 0;
	return 1;
}

int align_wire_feed(align_wire_decoder *d, const void *data, size_t len, size_t *used,
                    align_wire_frame *f)
{
	if (used)
		*used = 0;
	if (!d || !used || !f || (len && !data))
		return ALIGN_EINVAL;
	if (d->err)
		return d->err;
	const unsigned char *p = data;
	size_t off = 0;
	if (d->hlen < ALIGN_WIRE_HEADER) {
		size_t n = ALIGN_WIRE_HEADER - d->hlen;
		if (n > len - off)
			n = len - off;
		memcpy(d->hdr + d->hlen, p + off, n);
		d->hlen += n;
		off += n;
		/* Reject a bad magic as soon as its four bytes are in. */
		if (d->hlen >= 4 && d->hlen - n < 4 && get32(d->hdr) != ALIGN_WIRE_MAGIC) {
			*used = off;
			return fail(d, ALIGN_EPROTO, "bad magic 0x%08lx (want 0x%08lx)",
			            (unsigned long)get32(d->hdr),
			            (unsigned long)ALIGN_WIRE_MAGIC);
		}
		if (d->hlen < ALIGN_WIRE_HEADER) {
			*used = off;
			return 0;
		}
		int rc = check_header(d);
		if (rc) {
			*used = off;
			return rc;
		}
	}
	size_t n = d->need - d->have;
	if (n > len - off)
		n = len - off;
	if (n > d->cap - d->have) {
		/* Grow with the bytes that arrive, not with the length the header
		 * claims: a peer that announces a big message and stalls holds
		 * only as much of our memory as it has sent. */
		size_t cap = d->cap ? d->cap : 4096;
		while (cap < d->have + n)
			cap *= 2; /* need <= 2^30: no overflow */
		if (cap > d->need)
			cap = d->need;
		unsigned char *b = realloc(d->buf, cap);
		if (!b) {
			*used = off;
			return fail(d, ALIGN_ENOMEM, "no memory for %lu bytes", (unsigned long)cap);
		}
		d->buf = b;
		d->cap = cap;
	}
	if (n)
		memcpy(d->buf + d->have, p + off, n);
	d->have += n;
	off += n;
	*used = off;
	if (d->have < d->need)
		return 0;
	return complete(d, f);
}

int align_wire_finish(const align_wire_decoder *d)
{
	if (!d)
		return ALIGN_EINVAL;
	if (d->err)
		return d->err;
	return d->hlen ? ALIGN_ETRUNCATED : 0;
}

const char *align_wire_error(const align_wire_decoder *d)
{
	if (!d)
		return "";
	if (d->hlen && !d->err)
		return "stream ends inside a message";
	return d->msg;
}
