/*
 * The wire protocol (align/wire.h): framing, compression, the decoder and
 * the typed payloads.  Everything a peer sends is length-checked before it
 * is read; nothing here trusts a length it has not compared with a limit.
 */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include "internal.h"
#include "align/wire.h"

/* ------------------------------------------------------------------------
 * Big-endian fields
 */
static void put32(unsigned char *p, uint32_t v)
{
	p[0] = (unsigned char)(v >> 24);
	p[1] = (unsigned char)(v >> 16);
	p[2] = (unsigned char)(v >> 8);
	p[3] = (unsigned char)v;
}

static uint32_t get32(const unsigned char *p)
{
	return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static void put64(unsigned char *p, uint64_t v)
{
	put32(p, (uint32_t)(v >> 32));
	put32(p + 4, (uint32_t)v);
}

static uint64_t get64(const unsigned char *p)
{
	return (uint64_t)get32(p) << 32 | get32(p + 4);
}

static void putd(unsigned char *p, double d)
{
	uint64_t v;
	memcpy(&v, &d, sizeof v);
	put64(p, v);
}

static double getd(const unsigned char *p)
{
	uint64_t v = get64(p);
	double d;
	memcpy(&d, &v, sizeof d);
	return d;
}

static const char *const names[] = {
	"?", "HELLO", "BYE", "ERROR", "SUBMIT_BEGIN", "SLICE", "SUBMIT_END",
	"ALIGN", "ROUND", "STATUS", "REPORT", "LOCK",
};

const char *align_msg_name(unsigned type)
{
	if (type < sizeof names / sizeof names[0])
		return names[type];
	switch (type) {
	case ALIGN_MSG_RENDER: return "RENDER";
	case ALIGN_MSG_TILE: return "TILE";
	case ALIGN_MSG_FRAME: return "FRAME";
	default: return "?";
	}
}

/* ------------------------------------------------------------------------
 * Records
 */
void align_wire_record_put(unsigned char *p, const align_node_report *r)
{
	put32(p, r->index);
	put32(p + 4, r->nodes);
	put32(p + 8, r->flags);
	put32(p + 12, (uint32_t)r->code);
	put32(p + 16, (uint32_t)r->sector);
	put32(p + 20, r->crc);
	putd(p + 24, r->yaw);
	put64(p + 32, r->uptime_ms);
	put32(p + 40, r->nx);
	put32(p + 44, r->ny);
	put32(p + 48, r->nz);
	put32(p + 52, r->owned_first);
	put32(p + 56, r->owned);
	put32(p + 60, r->held);
	put64(p + 64, r->sent[0]);
	put64(p + 72, r->sent[1]);
	put64(p + 80, r->op_sent[0]);
	put64(p + 88, r->op_sent[1]);
	put64(p + 96, r->op_rounds);
	put64(p + 104, r->op_messages);
	put64(p + 112, r->wire[0]);
	put64(p + 120, r->wire[1]);
}

void align_wire_record_get(const unsigned char *p, align_node_report *r)
{
	r->index = get32(p);
	r->nodes = get32(p + 4);
	r->flags = get32(p + 8);
	r->code = (int32_t)get32(p + 12);
	r->sector = (int32_t)get32(p + 16);
	r->crc = get32(p + 20);
	r->yaw = getd(p + 24);
	r->uptime_ms = get64(p + 32);
	r->nx = get32(p + 40);
	r->ny = get32(p + 44);
	r->nz = get32(p + 48);
	r->owned_first = get32(p + 52);
	r->owned = get32(p + 56);
	r->held = get32(p + 60);
	r->sent[0] = get64(p + 64);
	r->sent[1] = get64(p + 72);
	r->op_sent[0] = get64(p + 80);
	r->op_sent[1] = get64(p + 88);
	r->op_rounds = get64(p + 96);
	r->op_messages = get64(p + 104);
	r->wire[0] = get64(p + 112);
	r->wire[1] = get64(p + 120);
}

/* ------------------------------------------------------------------------
 * Encoding: the fixed part of each payload, then its bulk (cells, text).
 */
#define FIXED_MAX 56

static int fixed_part(const align_msg *m, unsigned char *f, size_t *flen,
                      const void **bulk, size_t *blen)
{
	*bulk = NULL;
	*blen = 0;
	switch (m->type) {
	case ALIGN_MSG_HELLO:
		put32(f, m->u.hello.role);
		put32(f + 4, m->u.hello.index);
		put32(f + 8, m->u.hello.nodes);
		put32(f + 12, m->u.hello.ring);
		*flen = 16;
		*bulk = m->u.hello.name;
		*blen = strnlen(m->u.hello.name, sizeof m->u.hello.name);
		return *blen <= ALIGN_WIRE_NAME_MAX ? 0 : ALIGN_EINVAL;
	case ALIGN_MSG_BYE:
		*flen = 0;
		return 0;
	case ALIGN_MSG_ERROR:
		put32(f, (uint32_t)m->u.error.code);
		put32(f + 4, m->u.error.node);
		put32(f + 8, m->u.error.origin);
		*flen = 12;
		*bulk = m->u.error.text;
		*blen = strnlen(m->u.error.text, sizeof m->u.error.text);
		return *blen <= ALIGN_WIRE_TEXT_MAX ? 0 : ALIGN_EINVAL;
	case ALIGN_MSG_SUBMIT_BEGIN:
		put32(f, m->u.submit.nx);
		put32(f + 4, m->u.submit.ny);
		put32(f + 8, m->u.submit.nz);
		put32(f + 12, m->u.submit.voxel_bytes);
		put32(f + 16, m->u.submit.vtype);
		put32(f + 20, m->u.submit.partition);
		put32(f + 24, m->u.submit.pad);
		put32(f + 28, m->u.submit.origin);
		for (int i = 0; i < 3; i++)
			putd(f + 32 + 8 * i, m->u.submit.spacing[i]);
		*flen = 56;
		return 0;
	case ALIGN_MSG_SLICE:
		put32(f, m->u.slice.x);
		*flen = 4;
		*bulk = m->u.slice.data;
		*blen = m->u.slice.len;
		return *blen && !*bulk ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_SUBMIT_END:
		put32(f, m->u.end.slices);
		put32(f + 4, m->u.end.flags);
		put32(f + 8, m->u.end.origin);
		*flen = 12;
		return 0;
	case ALIGN_MSG_ALIGN:
		putd(f, m->u.align.yaw);
		put32(f + 8, m->u.align.flags);
		put32(f + 12, m->u.align.origin);
		*flen = 16;
		return 0;
	case ALIGN_MSG_ROUND:
		put32(f, m->u.round.step);
		put32(f + 4, m->u.round.round);
		put32(f + 8, (uint32_t)m->u.round.dir);
		*flen = 12;
		*bulk = m->u.round.data;
		*blen = m->u.round.len;
		return *blen && !*bulk ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_STATUS:
		put32(f, m->u.status.flags);
		put32(f + 4, m->u.status.origin);
		*flen = 8;
		return 0;
	case ALIGN_MSG_REPORT:
		put32(f, m->u.report.op);
		put32(f + 4, m->u.report.origin);
		put32(f + 8, m->u.report.count);
		put32(f + 12, (uint32_t)m->u.report.code);
		*flen = 16;
		*bulk = m->u.report.records;
		*blen = (size_t)m->u.report.count * ALIGN_WIRE_RECORD;
		return *blen && !*bulk ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_LOCK:
		put32(f, m->u.lock.op);
		put32(f + 4, m->u.lock.origin);
		*flen = 8;
		return 0;
	default:
		return ALIGN_EINVAL;
	}
}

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
	unsigned char fixed[FIXED_MAX];
	size_t flen;
	const void *bulk;
	size_t blen;
	int rc = fixed_part(m, fixed, &flen, &bulk, &blen);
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
 * Decoding payloads
 */
static int bad(align_error *err, const align_wire_frame *f, const char *what)
{
	return align__fail(err, ALIGN_EFORMAT, "%s message: %s", align_msg_name(f->type),
	                   what);
}

/* Text fields: bounded, no NUL, no control characters but tab. */
static int text_ok(const unsigned char *p, size_t n)
{
	for (size_t i = 0; i < n; i++)
		if ((p[i] < 0x20 && p[i] != '\t') || p[i] == 0x7f)
			return 0;
	return 1;
}

static int want_len(const align_wire_frame *f, size_t n, align_error *err)
{
	if (f->len != n)
		return align__fail(err, ALIGN_EFORMAT, "%s message: %zu payload bytes, want %zu",
		                   align_msg_name(f->type), f->len, n);
	return 0;
}

int align_msg_decode(const align_wire_frame *f, align_msg *m, align_error *err)
{
	if (!f || !m || (f->len && !f->payload))
		return ALIGN_EINVAL;
	memset(m, 0, sizeof *m);
	m->type = f->type;
	m->id = f->id;
	const unsigned char *p = f->payload;
	int rc;
	switch (f->type) {
	case ALIGN_MSG_HELLO:
		if (f->len < 16 || f->len > 16 + ALIGN_WIRE_NAME_MAX)
			return bad(err, f, "length out of range");
		m->u.hello.role = get32(p);
		m->u.hello.index = get32(p + 4);
		m->u.hello.nodes = get32(p + 8);
		m->u.hello.ring = get32(p + 12);
		if (m->u.hello.role > ALIGN_ROLE_NODE)
			return bad(err, f, "unknown role");
		if (!text_ok(p + 16, f->len - 16))
			return bad(err, f, "name is not text");
		memcpy(m->u.hello.name, p + 16, f->len - 16);
		return 0;
	case ALIGN_MSG_BYE:
		return want_len(f, 0, err);
	case ALIGN_MSG_ERROR:
		if (f->len < 12 || f->len > 12 + ALIGN_WIRE_TEXT_MAX)
			return bad(err, f, "length out of range");
		m->u.error.code = (int32_t)get32(p);
		m->u.error.node = get32(p + 4);
		m->u.error.origin = get32(p + 8);
		if (m->u.error.code >= 0)
			return bad(err, f, "error code is not negative");
		if (!text_ok(p + 12, f->len - 12))
			return bad(err, f, "text is not text");
		memcpy(m->u.error.text, p + 12, f->len - 12);
		return 0;
	case ALIGN_MSG_SUBMIT_BEGIN: {
		if ((rc = want_len(f, 56, err)) != 0)
			return rc;
		uint32_t *v[] = {&m->u.submit.nx, &m->u.submit.ny, &m->u.submit.nz,
		                 &m->u.submit.voxel_bytes, &m->u.submit.vtype,
		                 &m->u.submit.partition, &m->u.submit.pad, &m->u.submit.origin};
		for (int i = 0; i < 8; i++)
			*v[i] = get32(p + 4 * i);
		for (int i = 0; i < 3; i++) {
			m->u.submit.spacing[i] = getd(p + 32 + 8 * i);
			if (!isfinite(m->u.submit.spacing[i]) || m->u.submit.spacing[i] <= 0)
				return bad(err, f, "spacing is not a positive number");
		}
		uint32_t vb = m->u.submit.voxel_bytes;
		if (!m->u.submit.nx || !m->u.submit.ny || !m->u.submit.nz)
			return bad(err, f, "a dimension is zero");
		if (vb != 1 && vb != 2 && vb != 4 && vb != 8)
			return bad(err, f, "voxel size is not 1, 2, 4 or 8");
		if (m->u.submit.partition > ALIGN_PART_CYCLIC || m->u.submit.pad > 2)
			return bad(err, f, "unknown partition or pad above 2");
		return 0;
	}
	case ALIGN_MSG_SLICE:
		if (f->len < 4)
			return bad(err, f, "shorter than its header");
		m->u.slice.x = get32(p);
		m->u.slice.data = p + 4;
		m->u.slice.len = f->len - 4;
		return 0;
	case ALIGN_MSG_SUBMIT_END:
		if ((rc = want_len(f, 12, err)) != 0)
			return rc;
		m->u.end.slices = get32(p);
		m->u.end.flags = get32(p + 4);
		m->u.end.origin = get32(p + 8);
		return m->u.end.flags & ~ALIGN_WIRE_ABORT ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_ALIGN:
		if ((rc = want_len(f, 16, err)) != 0)
			return rc;
		m->u.align.yaw = getd(p);
		m->u.align.flags = get32(p + 8);
		m->u.align.origin = get32(p + 12);
		if (!isfinite(m->u.align.yaw))
			return align__fail(err, ALIGN_EANGLE, "ALIGN message: yaw is not finite");
		if (m->u.align.flags & ~(ALIGN_TO_ALT | ALIGN_WIRE_WANT_CRC))
			return bad(err, f, "unknown flags");
		return 0;
	case ALIGN_MSG_ROUND:
		if (f->len < 12)
			return bad(err, f, "shorter than its header");
		m->u.round.step = get32(p);
		m->u.round.round = get32(p + 4);
		m->u.round.dir = (int32_t)get32(p + 8);
		if (m->u.round.dir != 1 && m->u.round.dir != -1)
			return bad(err, f, "direction is not +1 or -1");
		if (m->u.round.round == 0)
			return bad(err, f, "round 0");
		m->u.round.data = p + 12;
		m->u.round.len = f->len - 12;
		return 0;
	case ALIGN_MSG_STATUS:
		if ((rc = want_len(f, 8, err)) != 0)
			return rc;
		m->u.status.flags = get32(p);
		m->u.status.origin = get32(p + 4);
		return m->u.status.flags & ~ALIGN_WIRE_WANT_CRC ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_REPORT:
		if (f->len < 16)
			return bad(err, f, "shorter than its header");
		m->u.report.op = get32(p);
		m->u.report.origin = get32(p + 4);
		m->u.report.count = get32(p + 8);
		m->u.report.code = (int32_t)get32(p + 12);
		if (m->u.report.op < ALIGN_OP_SUBMIT || m->u.report.op > ALIGN_OP_STATUS)
			return bad(err, f, "unknown operation");
		if (m->u.report.code > 0)
			return bad(err, f, "positive result code");
		if ((f->len - 16) / ALIGN_WIRE_RECORD != m->u.report.count ||
		    (f->len - 16) % ALIGN_WIRE_RECORD)
			return bad(err, f, "record count does not match its length");
		m->u.report.records = p + 16;
		return 0;
	case ALIGN_MSG_LOCK:
		if ((rc = want_len(f, 8, err)) != 0)
			return rc;
		m->u.lock.op = get32(p);
		m->u.lock.origin = get32(p + 4);
		if (m->u.lock.op < ALIGN_LOCK_ACQUIRE || m->u.lock.op > ALIGN_LOCK_RELEASE)
			return bad(err, f, "unknown lock operation");
		return 0;
	default:
		return align__fail(err, ALIGN_EUNSUPPORTED, "message type %u (%s) not supported",
		                   f->type, align_msg_name(f->type));
	}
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
	if (len > d->cap) {
		unsigned char *b = realloc(d->buf, len);
		if (!b)
			return fail(d, ALIGN_ENOMEM, "no memory for %lu bytes", (unsigned long)len);
		d->buf = b;
		d->cap = len;
	}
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
