/*
 * Wire protocol payloads (align/wire.h): names, records, and each type's
 * fields, encoded and decoded with their exact lengths and ranges.
 */
#include <math.h>
#include <stdio.h>
#include "wire_int.h"

static const char *const names[] = {
	"?", "HELLO", "BYE", "ERROR", "SUBMIT_BEGIN", "SLICE", "SUBMIT_END",
	"ALIGN", "ROUND", "STATUS", "REPORT", "LOCK", "AUTH", "PING",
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
	put64(p + 128, r->volume);
	put32(p + 136, (uint32_t)r->store);
	put32(p + 140, 0);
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
	r->volume = get64(p + 128);
	r->store = (int32_t)get32(p + 136);
}

/* ------------------------------------------------------------------------
 * The fixed part of each payload, then its bulk (cells, text).
 */
int align__wire_fixed(const align_msg *m, unsigned char *f, size_t *flen,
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
		put64(f + 12, m->u.error.volume);
		*flen = 20;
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
		put64(f + 56, m->u.submit.volume);
		*flen = 64;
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
		put64(f + 16, m->u.align.volume);
		*flen = 24;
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
	case ALIGN_MSG_AUTH:
		put32(f, m->u.auth.op);
		memcpy(f + 4, m->u.auth.data, ALIGN_AUTH_BYTES);
		*flen = 4 + ALIGN_AUTH_BYTES;
		return 0;
	case ALIGN_MSG_PING:
		*flen = 0;
		return 0;
	case ALIGN_MSG_RENDER:
	case ALIGN_MSG_TILE:
	case ALIGN_MSG_FRAME:
		return align__wire_render_fixed(m, f, flen, bulk, blen);
	default:
		return ALIGN_EINVAL;
	}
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
	m->wire_len = f->wire_len;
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
		if (f->len < 20 || f->len > 20 + ALIGN_WIRE_TEXT_MAX)
			return bad(err, f, "length out of range");
		m->u.error.code = (int32_t)get32(p);
		m->u.error.node = get32(p + 4);
		m->u.error.origin = get32(p + 8);
		m->u.error.volume = get64(p + 12);
		if (m->u.error.code >= 0)
			return bad(err, f, "error code is not negative");
		if (!text_ok(p + 20, f->len - 20))
			return bad(err, f, "text is not text");
		memcpy(m->u.error.text, p + 20, f->len - 20);
		return 0;
	case ALIGN_MSG_SUBMIT_BEGIN: {
		if ((rc = want_len(f, 64, err)) != 0)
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
		m->u.submit.volume = get64(p + 56);
		uint32_t vb = m->u.submit.voxel_bytes;
		if (!m->u.submit.nx || !m->u.submit.ny || !m->u.submit.nz)
			return bad(err, f, "a dimension is zero");
		if (vb != 1 && vb != 2 && vb != 4 && vb != 8)
			return bad(err, f, "voxel size is not 1, 2, 4 or 8");
		if (m->u.submit.partition > ALIGN_PART_CYCLIC || m->u.submit.pad > 3)
			return bad(err, f, "unknown partition or pad above 3");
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
		return m->u.end.flags != 0 && m->u.end.flags != ALIGN_WIRE_ABORT &&
		       m->u.end.flags != ALIGN_WIRE_COMMIT ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_ALIGN:
		if ((rc = want_len(f, 24, err)) != 0)
			return rc;
		m->u.align.yaw = getd(p);
		m->u.align.flags = get32(p + 8);
		m->u.align.origin = get32(p + 12);
		m->u.align.volume = get64(p + 16);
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
		if (m->u.report.op < ALIGN_OP_SUBMIT || m->u.report.op > ALIGN_OP_RENDER)
			return bad(err, f, "unknown operation");
		if (m->u.report.code > 0)
			return bad(err, f, "positive result code");
		if ((f->len - 16) / ALIGN_WIRE_RECORD != m->u.report.count ||
		    (f->len - 16) % ALIGN_WIRE_RECORD)
			return bad(err, f, "record count does not match its length");
		m->u.report.records = p + 16;
		/* The last word of a record is reserved: zero, so that a record
		 * reads back to the bytes it came from. */
		for (uint32_t i = 0; i < m->u.report.count; i++)
			if (get32(m->u.report.records + (size_t)i * ALIGN_WIRE_RECORD + 140))
				return bad(err, f, "reserved bytes of a record are not zero");
		return 0;
	case ALIGN_MSG_LOCK:
		if ((rc = want_len(f, 8, err)) != 0)
			return rc;
		m->u.lock.op = get32(p);
		m->u.lock.origin = get32(p + 4);
		if (m->u.lock.op < ALIGN_LOCK_ACQUIRE || m->u.lock.op > ALIGN_LOCK_RELEASE)
			return bad(err, f, "unknown lock operation");
		return 0;
	case ALIGN_MSG_AUTH:
		if ((rc = want_len(f, 4 + ALIGN_AUTH_BYTES, err)) != 0)
			return rc;
		m->u.auth.op = get32(p);
		memcpy(m->u.auth.data, p + 4, ALIGN_AUTH_BYTES);
		if (m->u.auth.op != ALIGN_AUTH_CHALLENGE && m->u.auth.op != ALIGN_AUTH_RESPONSE)
			return bad(err, f, "unknown operation");
		return 0;
	case ALIGN_MSG_PING:
		return want_len(f, 0, err);
	case ALIGN_MSG_RENDER:
	case ALIGN_MSG_TILE:
	case ALIGN_MSG_FRAME:
		return align__wire_render_decode(f, m, err);
	default:
		return align__fail(err, ALIGN_EUNSUPPORTED, "message type %u (%s) not supported",
		                   f->type, align_msg_name(f->type));
	}
}
