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
 * The payload sum
 *
 * CRC-32 over every payload was a third of a ring shift's time.  Payloads
 * get a 64-bit sum of our own instead: eight lanes over 8-byte
 * little-endian words, each step h = (h ^ w) * K, h ^= h >> 29.  Both
 * halves of a step are bijections, so a change within one word always
 * changes its lane, and the xor-shift carries high bits down so that
 * changes in two words do not cancel as they would under a bare multiply.
 * The lanes are independent, which lets the loop run at memory speed.  The
 * header keeps a CRC-32: of itself and of this sum.
 */
#define SUM_K 0x9e3779b97f4a7c15ull /* odd: multiplying by it is a bijection */

static inline uint64_t load_le64(const unsigned char *p)
{
	uint64_t v;
	memcpy(&v, p, sizeof v);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
	v = __builtin_bswap64(v);
#endif
	return v;
}

static inline uint64_t sum_step(uint64_t h, uint64_t w)
{
	h = (h ^ w) * SUM_K;
	return h ^ (h >> 29);
}

/* Lanes in named locals: the compiler keeps them in registers (an array
 * gets vectorized with 64-bit multiplies emulated, at half the speed). */
static void sum_blocks(uint64_t *lanes, const unsigned char *p, size_t blocks)
{
	uint64_t h0 = lanes[0], h1 = lanes[1], h2 = lanes[2], h3 = lanes[3];
	uint64_t h4 = lanes[4], h5 = lanes[5], h6 = lanes[6], h7 = lanes[7];
	for (size_t b = 0; b < blocks; b++, p += SUM_BLOCK) {
		h0 = sum_step(h0, load_le64(p));
		h1 = sum_step(h1, load_le64(p + 8));
		h2 = sum_step(h2, load_le64(p + 16));
		h3 = sum_step(h3, load_le64(p + 24));
		h4 = sum_step(h4, load_le64(p + 32));
		h5 = sum_step(h5, load_le64(p + 40));
		h6 = sum_step(h6, load_le64(p + 48));
		h7 = sum_step(h7, load_le64(p + 56));
	}
	lanes[0] = h0, lanes[1] = h1, lanes[2] = h2, lanes[3] = h3;
	lanes[4] = h4, lanes[5] = h5, lanes[6] = h6, lanes[7] = h7;
}

void align__sum_init(align__sum *s)
{
	for (int i = 0; i < SUM_LANES; i++)
		s->h[i] = SUM_K * (uint64_t)(2 * i + 1);
	s->len = 0;
	s->nt = 0;
}

void align__sum_add(align__sum *s, const void *data, size_t n)
{
	const unsigned char *p = data;
	s->len += n;
	if (s->nt) {
		size_t k = SUM_BLOCK - s->nt < n ? SUM_BLOCK - s->nt : n;
		memcpy(s->tail + s->nt, p, k);
		s->nt += k;
		p += k;
		n -= k;
		if (s->nt < SUM_BLOCK)
			return;
		sum_blocks(s->h, s->tail, 1);
		s->nt = 0;
	}
	sum_blocks(s->h, p, n / SUM_BLOCK);
	s->nt = n % SUM_BLOCK;
	memcpy(s->tail, p + n - s->nt, s->nt);
}

/* The length goes in last, so zero padding of the tail is unambiguous. */
uint64_t align__sum_end(align__sum *s)
{
	if (s->nt) {
		memset(s->tail + s->nt, 0, SUM_BLOCK - s->nt);
		sum_blocks(s->h, s->tail, 1);
		s->nt = 0;
	}
	uint64_t f = SUM_K;
	for (int i = 0; i < SUM_LANES; i++)
		f = sum_step(f, s->h[i]);
	return sum_step(f, s->len);
}

/* The header's check field: CRC-32 of the header with the field zero,
 * then of the payload's sum (big-endian). */
static uint32_t header_check(const unsigned char *h, uint64_t sum)
{
	unsigned char t[ALIGN_WIRE_HEADER + 8];
	memcpy(t, h, ALIGN_WIRE_HEADER);
	memset(t + 16, 0, 4);
	be64_put(t + ALIGN_WIRE_HEADER, sum);
	return (uint32_t)crc32(0L, t, sizeof t);
}

void align_wire_seal(unsigned char *msg, size_t len)
{
	if (!msg || len < ALIGN_WIRE_HEADER)
		return;
	align__sum s;
	align__sum_init(&s);
	align__sum_add(&s, msg + ALIGN_WIRE_HEADER, len - ALIGN_WIRE_HEADER);
	be32_put(msg + 16, header_check(msg, align__sum_end(&s)));
}

/* ------------------------------------------------------------------------
 * Framing
 */
static void put_header(unsigned char *h, unsigned type, unsigned flags, uint32_t id,
                       size_t len)
{
	be32_put(h, ALIGN_WIRE_MAGIC);
	h[4] = ALIGN_WIRE_VERSION;
	h[5] = (unsigned char)type;
	h[6] = (unsigned char)(flags >> 8);
	h[7] = (unsigned char)flags;
	be32_put(h + 8, id);
	be32_put(h + 12, (uint32_t)len);
	be32_put(h + 16, 0); /* sealed once the payload is in */
}

/* Does a sample from the middle of p deflate to less than 7/8?  A big
 * payload that does not is sent as it is, at a small fraction of the cost
 * of deflating all of it in vain. */
#define ZSAMPLE ((size_t)16 << 10)
static int sample_pays(const unsigned char *p, size_t len)
{
	unsigned char z[ZSAMPLE + ZSAMPLE / 8 + 64]; /* above compressBound(ZSAMPLE) */
	uLongf zlen = sizeof z;
	if (len < 4 * ZSAMPLE)
		return 1;
	if (compress2(z, &zlen, p + len / 2 - ZSAMPLE / 2, (uLong)ZSAMPLE, 1) != Z_OK)
		return 0;
	return zlen < ZSAMPLE / 8 * 7;
}

/* Replace frame *buf (payload of len bytes) by its deflated form when that
 * is smaller; on any failure the plain frame stands. */
static void try_deflate(unsigned char **buf, size_t *len)
{
	if (*len > 0xffffffffu || *len > (size_t)ULONG_MAX ||
	    !sample_pays(*buf + ALIGN_WIRE_HEADER, *len))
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
	be32_put(z + ALIGN_WIRE_HEADER, (uint32_t)*len);
	free(*buf);
	*buf = z;
	*len = zlen + 4;
}

/* A new buffer holding m's header (unsealed) and fixed part, with room
 * for its bulk; *bulk and *blen say where m's own bulk is. */
static int encode_begin(const align_msg *m, unsigned char **out, size_t *flen,
                        const void **bulk, size_t *blen)
{
	unsigned char fixed[ALIGN__WIRE_FIXED_MAX];
	int rc = align__wire_fixed(m, fixed, flen, bulk, blen);
	if (rc)
		return rc;
	if (*blen > ALIGN_WIRE_MAX - *flen)
		return ALIGN_ELIMIT;
	if (!(*out = malloc(ALIGN_WIRE_HEADER + *flen + *blen)))
		return ALIGN_ENOMEM;
	memcpy(*out + ALIGN_WIRE_HEADER, fixed, *flen);
	return 0;
}

int align_msg_encode(const align_msg *m, size_t zmin, unsigned char **out, size_t *len)
{
	if (!out || !len)
		return ALIGN_EINVAL;
	*out = NULL;
	*len = 0;
	if (!m)
		return ALIGN_EINVAL;
	unsigned char *buf;
	size_t flen, blen;
	const void *bulk;
	int rc = encode_begin(m, &buf, &flen, &bulk, &blen);
	if (rc)
		return rc;
	if (blen)
		memcpy(buf + ALIGN_WIRE_HEADER + flen, bulk, blen);
	size_t plen = flen + blen;
	unsigned flags = 0;
	if (zmin && plen >= zmin) {
		size_t before = plen;
		try_deflate(&buf, &plen);
		if (plen != before)
			flags |= ALIGN_WIRE_F_DEFLATE;
	}
	put_header(buf, m->type, flags, m->id, plen);
	align_wire_seal(buf, ALIGN_WIRE_HEADER + plen);
	*out = buf;
	*len = ALIGN_WIRE_HEADER + plen;
	return 0;
}

int align_msg_encode_open(const align_msg *m, unsigned char **out, size_t *len,
                          unsigned char **bulk)
{
	static const unsigned char none[1];
	if (!out || !len || !bulk)
		return ALIGN_EINVAL;
	*out = *bulk = NULL;
	*len = 0;
	if (!m)
		return ALIGN_EINVAL;
	align_msg t = *m; /* the bulk is not read: any pointer will do */
	if (t.type == ALIGN_MSG_ROUND)
		t.u.round.data = none;
	else if (t.type == ALIGN_MSG_SLICE)
		t.u.slice.data = none;
	else
		return ALIGN_EINVAL;
	unsigned char *buf;
	size_t flen, blen;
	const void *ignored;
	int rc = encode_begin(&t, &buf, &flen, &ignored, &blen);
	if (rc)
		return rc;
	put_header(buf, t.type, 0, t.id, flen + blen);
	*out = buf;
	*len = ALIGN_WIRE_HEADER + flen + blen;
	*bulk = buf + ALIGN_WIRE_HEADER + flen;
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
	align__sum sum;        /* of the payload bytes so far */
	int plain;             /* the last message's payload is buf: take may have it */
	align_error e;         /* the first failure: the decoder stays failed */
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

static int check_header(align_wire_decoder *d)
{
	const unsigned char *h = d->hdr;
	uint32_t magic = be32_get(h);
	if (magic != ALIGN_WIRE_MAGIC)
		return align__fail(&d->e, ALIGN_EPROTO, "bad magic 0x%08lx (want 0x%08lx)",
		                   (unsigned long)magic, (unsigned long)ALIGN_WIRE_MAGIC);
	if (h[4] != ALIGN_WIRE_VERSION)
		return align__fail(&d->e, ALIGN_EUNSUPPORTED, "protocol version %u (this is version %u)",
		                   h[4], ALIGN_WIRE_VERSION);
	unsigned flags = (unsigned)h[6] << 8 | h[7];
	if (flags & ~ALIGN_WIRE_F_DEFLATE)
		return align__fail(&d->e, ALIGN_EUNSUPPORTED, "unknown flags 0x%04lx", (unsigned long)flags);
	size_t len = be32_get(h + 12);
	/* A deflated payload carries 4 more bytes and must be smaller than
	 * what it inflates to, so the same limit bounds both. */
	if (len > d->max)
		return align__fail(&d->e, ALIGN_ELIMIT, "payload of %lu bytes exceeds the limit of %lu",
		                   (unsigned long)len, (unsigned long)d->max);
	if ((flags & ALIGN_WIRE_F_DEFLATE) && len < 4)
		return align__fail(&d->e, ALIGN_EFORMAT, "deflated payload of only %lu bytes",
		                   (unsigned long)len);
	d->need = len;
	d->have = 0;
	align__sum_init(&d->sum);
	return 0;
}

/* The message is all here: check it and fill f. */
static int complete(align_wire_decoder *d, align_wire_frame *f)
{
	const unsigned char *h = d->hdr;
	uint32_t want = be32_get(h + 16), check = header_check(h, align__sum_end(&d->sum));
	if (check != want)
		return align__fail(&d->e, ALIGN_ECHECKSUM, "checksum 0x%08lx, header says 0x%08lx",
		                   (unsigned long)check, (unsigned long)want);
	f->type = h[5];
	f->flags = (unsigned)h[6] << 8 | h[7];
	f->id = be32_get(h + 8);
	f->wire_len = ALIGN_WIRE_HEADER + d->need;
	f->payload = d->buf;
	f->len = d->need;
	if (f->flags & ALIGN_WIRE_F_DEFLATE) {
		size_t raw = be32_get(d->buf);
		if (raw > d->max)
			return align__fail(&d->e, ALIGN_ELIMIT, "inflated payload of %lu bytes exceeds %lu",
			                   (unsigned long)raw, (unsigned long)d->max);
		/* Deflate cannot expand more than 1032:1 (258 bytes per 2 bits):
		 * a claim beyond that is false, refuse it before allocating. */
		if (raw / 1032 > d->need - 4)
			return align__fail(&d->e, ALIGN_EFORMAT, "%lu deflated bytes cannot inflate to %lu",
			                   (unsigned long)(d->need - 4), (unsigned long)raw);
		if (raw > d->rawcap) {
			unsigned char *b = realloc(d->raw, raw ? raw : 1);
			if (!b)
				return align__fail(&d->e, ALIGN_ENOMEM, "no memory for %lu bytes", (unsigned long)raw);
			d->raw = b;
			d->rawcap = raw;
		}
		uLongf got = (uLongf)raw;
		int zr = uncompress(d->raw, &got, d->buf + 4, (uLong)(d->need - 4));
		if (zr != Z_OK || got != raw)
			return align__fail(&d->e, ALIGN_EFORMAT, "deflated payload does not inflate to %lu bytes",
			                   (unsigned long)raw);
		f->payload = d->raw;
		f->len = raw;
	}
	d->plain = !(f->flags & ALIGN_WIRE_F_DEFLATE) && d->need;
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
	if (d->e.code)
		return d->e.code;
	d->plain = 0;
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
		if (d->hlen >= 4 && d->hlen - n < 4 && be32_get(d->hdr) != ALIGN_WIRE_MAGIC) {
			*used = off;
			return align__fail(&d->e, ALIGN_EPROTO, "bad magic 0x%08lx (want 0x%08lx)",
			                   (unsigned long)be32_get(d->hdr),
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
			return align__fail(&d->e, ALIGN_ENOMEM, "no memory for %lu bytes", (unsigned long)cap);
		}
		d->buf = b;
		d->cap = cap;
	}
	if (n) {
		memcpy(d->buf + d->have, p + off, n);
		align__sum_add(&d->sum, d->buf + d->have, n); /* while the bytes are in cache */
	}
	d->have += n;
	off += n;
	*used = off;
	if (d->have < d->need)
		return 0;
	return complete(d, f);
}

/* How far align_wire_space allocates ahead of the bytes in: a stalled
 * peer holds at most twice what it sent, or this. */
#define SPACE_AHEAD ((size_t)4 << 20)

void *align_wire_space(align_wire_decoder *d, size_t min, size_t *n)
{
	if (n)
		*n = 0;
	if (!d || !n || d->e.code || d->hlen < ALIGN_WIRE_HEADER || d->need - d->have < min ||
	    d->need == d->have)
		return NULL;
	size_t ahead = d->have > SPACE_AHEAD ? d->have : SPACE_AHEAD;
	size_t want = d->need - d->have > ahead ? d->have + ahead : d->need;
	if (d->cap < want) {
		unsigned char *b = realloc(d->buf, want);
		if (!b)
			return NULL;
		d->buf = b;
		d->cap = want;
	}
	d->plain = 0;
	*n = (d->cap < d->need ? d->cap : d->need) - d->have;
	return d->buf + d->have;
}

int align_wire_wrote(align_wire_decoder *d, size_t n, align_wire_frame *f)
{
	if (!d || !f)
		return ALIGN_EINVAL;
	if (d->e.code)
		return d->e.code;
	if (d->hlen < ALIGN_WIRE_HEADER || n > d->need - d->have || n > d->cap - d->have)
		return ALIGN_EINVAL;
	align__sum_add(&d->sum, d->buf + d->have, n);
	d->have += n;
	return d->have < d->need ? 0 : complete(d, f);
}

void *align_wire_take(align_wire_decoder *d)
{
	if (!d || !d->plain)
		return NULL;
	void *b = d->buf;
	d->buf = NULL;
	d->cap = 0;
	d->plain = 0;
	return b;
}

int align_wire_finish(const align_wire_decoder *d)
{
	if (!d)
		return ALIGN_EINVAL;
	if (d->e.code)
		return d->e.code;
	return d->hlen ? ALIGN_ETRUNCATED : 0;
}

const char *align_wire_error(const align_wire_decoder *d)
{
	if (!d)
		return "";
	if (d->hlen && !d->e.code)
		return "stream ends inside a message";
	return d->e.msg;
}
