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
	be32_put(p, r->index);
	be32_put(p + 4, r->nodes);
	be32_put(p + 8, r->flags);
	be32_put(p + 12, (uint32_t)r->code);
	be32_put(p + 16, (uint32_t)r->sector);
	be32_put(p + 20, r->crc);
	bed_put(p + 24, r->yaw);
	be64_put(p + 32, r->uptime_ms);
	be32_put(p + 40, r->nx);
	be32_put(p + 44, r->ny);
	be32_put(p + 48, r->nz);
	be32_put(p + 52, r->owned_first);
	be32_put(p + 56, r->owned);
	be32_put(p + 60, r->held);
	be64_put(p + 64, r->sent[0]);
	be64_put(p + 72, r->sent[1]);
	be64_put(p + 80, r->op_sent[0]);
	be64_put(p + 88, r->op_sent[1]);
	be64_put(p + 96, r->op_rounds);
	be64_put(p + 104, r->op_messages);
	be64_put(p + 112, r->wire[0]);
	be64_put(p + 120, r->wire[1]);
	be64_put(p + 128, r->volume);
	be32_put(p + 136, (uint32_t)r->store);
	be32_put(p + 140, 0);
}

void align_wire_record_get(const unsigned char *p, align_node_report *r)
{
	r->index = be32_get(p);
	r->nodes = be32_get(p + 4);
	r->flags = be32_get(p + 8);
	r->code = (int32_t)be32_get(p + 12);
	r->sector = (int32_t)be32_get(p + 16);
	r->crc = be32_get(p + 20);
	r->yaw = bed_get(p + 24);
	r->uptime_ms = be64_get(p + 32);
	r->nx = be32_get(p + 40);
	r->ny = be32_get(p + 44);
	r->nz = be32_get(p + 48);
	r->owned_first = be32_get(p + 52);
	r->owned = be32_get(p + 56);
	r->held = be32_get(p + 60);
	r->sent[0] = be64_get(p + 64);
	r->sent[1] = be64_get(p + 72);
	r->op_sent[0] = be64_get(p + 80);
	r->op_sent[1] = be64_get(p + 88);
	r->op_rounds = be64_get(p + 96);
	r->op_messages = be64_get(p + 104);
	r->wire[0] = be64_get(p + 112);
	r->wire[1] = be64_get(p + 120);
	r->volume = be64_get(p + 128);
	r->store = (int32_t)be32_get(p + 136);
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
		be32_put(f, m->u.hello.role);
		be32_put(f + 4, m->u.hello.index);
		be32_put(f + 8, m->u.hello.nodes);
		be32_put(f + 12, m->u.hello.ring);
		*flen = 16;
		*bulk = m->u.hello.name;
		*blen = strnlen(m->u.hello.name, sizeof m->u.hello.name);
		return *blen <= ALIGN_WIRE_NAME_MAX ? 0 : ALIGN_EINVAL;
	case ALIGN_MSG_BYE:
		*flen = 0;
		return 0;
	case ALIGN_MSG_ERROR:
		be32_put(f, (uint32_t)m->u.error.code);
		be32_put(f + 4, m->u.error.node);
		be32_put(f + 8, m->u.error.origin);
		be64_put(f + 12, m->u.error.volume);
		*flen = 20;
		*bulk = m->u.error.text;
		*blen = strnlen(m->u.error.text, sizeof m->u.error.text);
		return *blen <= ALIGN_WIRE_TEXT_MAX ? 0 : ALIGN_EINVAL;
	case ALIGN_MSG_SUBMIT_BEGIN:
		be32_put(f, m->u.submit.nx);
		be32_put(f + 4, m->u.submit.ny);
		be32_put(f + 8, m->u.submit.nz);
		be32_put(f + 12, m->u.submit.voxel_bytes);
		be32_put(f + 16, m->u.submit.vtype);
		be32_put(f + 20, m->u.submit.partition);
		be32_put(f + 24, m->u.submit.pad);
		be32_put(f + 28, m->u.submit.origin);
		for (int i = 0; i < 3; i++)
			bed_put(f + 32 + 8 * i, m->u.submit.spacing[i]);
		be64_put(f + 56, m->u.submit.volume);
		*flen = 64;
		return 0;
	case ALIGN_MSG_SLICE:
		be32_put(f, m->u.slice.x);
		*flen = 4;
		*bulk = m->u.slice.data;
		*blen = m->u.slice.len;
		return *blen && !*bulk ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_SUBMIT_END:
		be32_put(f, m->u.end.slices);
		be32_put(f + 4, m->u.end.flags);
		be32_put(f + 8, m->u.end.origin);
		*flen = 12;
		return 0;
	case ALIGN_MSG_ALIGN:
		bed_put(f, m->u.align.yaw);
		be32_put(f + 8, m->u.align.flags);
		be32_put(f + 12, m->u.align.origin);
		be64_put(f + 16, m->u.align.volume);
		*flen = 24;
		return 0;
	case ALIGN_MSG_ROUND:
		be32_put(f, m->u.round.step);
		be32_put(f + 4, m->u.round.round);
		be32_put(f + 8, (uint32_t)m->u.round.dir);
		*flen = 12;
		*bulk = m->u.round.data;
		*blen = m->u.round.len;
		return *blen && !*bulk ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_STATUS:
		be32_put(f, m->u.status.flags);
		be32_put(f + 4, m->u.status.origin);
		*flen = 8;
		return 0;
	case ALIGN_MSG_REPORT:
		be32_put(f, m->u.report.op);
		be32_put(f + 4, m->u.report.origin);
		be32_put(f + 8, m->u.report.count);
		be32_put(f + 12, (uint32_t)m->u.report.code);
		*flen = 16;
		*bulk = m->u.report.records;
		*blen = (size_t)m->u.report.count * ALIGN_WIRE_RECORD;
		return *blen && !*bulk ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_LOCK:
		be32_put(f, m->u.lock.op);
		be32_put(f + 4, m->u.lock.origin);
		*flen = 8;
		return 0;
	case ALIGN_MSG_AUTH:
		be32_put(f, m->u.auth.op);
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
		m->u.hello.role = be32_get(p);
		m->u.hello.index = be32_get(p + 4);
		m->u.hello.nodes = be32_get(p + 8);
		m->u.hello.ring = be32_get(p + 12);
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
		m->u.error.code = (int32_t)be32_get(p);
		m->u.error.node = be32_get(p + 4);
		m->u.error.origin = be32_get(p + 8);
		m->u.error.volume = be64_get(p + 12);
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
			*v[i] = be32_get(p + 4 * i);
		for (int i = 0; i < 3; i++) {
			m->u.submit.spacing[i] = bed_get(p + 32 + 8 * i);
			if (!isfinite(m->u.submit.spacing[i]) || m->u.submit.spacing[i] <= 0)
				return bad(err, f, "spacing is not a positive number");
		}
		m->u.submit.volume = be64_get(p + 56);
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
		m->u.slice.x = be32_get(p);
		m->u.slice.data = p + 4;
		m->u.slice.len = f->len - 4;
		return 0;
	case ALIGN_MSG_SUBMIT_END:
		if ((rc = want_len(f, 12, err)) != 0)
			return rc;
		m->u.end.slices = be32_get(p);
		m->u.end.flags = be32_get(p + 4);
		m->u.end.origin = be32_get(p + 8);
		return m->u.end.flags != 0 && m->u.end.flags != ALIGN_WIRE_ABORT &&
		       m->u.end.flags != ALIGN_WIRE_COMMIT ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_ALIGN:
		if ((rc = want_len(f, 24, err)) != 0)
			return rc;
		m->u.align.yaw = bed_get(p);
		m->u.align.flags = be32_get(p + 8);
		m->u.align.origin = be32_get(p + 12);
		m->u.align.volume = be64_get(p + 16);
		if (!isfinite(m->u.align.yaw))
			return align__fail(err, ALIGN_EANGLE, "ALIGN message: yaw is not finite");
		if (m->u.align.flags & ~(ALIGN_TO_ALT | ALIGN_WIRE_WANT_CRC))
			return bad(err, f, "unknown flags");
		return 0;
	case ALIGN_MSG_ROUND:
		if (f->len < 12)
			return bad(err, f, "shorter than its header");
		m->u.round.step = be32_get(p);
		m->u.round.round = be32_get(p + 4);
		m->u.round.dir = (int32_t)be32_get(p + 8);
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
		m->u.status.flags = be32_get(p);
		m->u.status.origin = be32_get(p + 4);
		return m->u.status.flags & ~ALIGN_WIRE_WANT_CRC ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_REPORT:
		if (f->len < 16)
			return bad(err, f, "shorter than its header");
		m->u.report.op = be32_get(p);
		m->u.report.origin = be32_get(p + 4);
		m->u.report.count = be32_get(p + 8);
		m->u.report.code = (int32_t)be32_get(p + 12);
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
			if (be32_get(m->u.report.records + (size_t)i * ALIGN_WIRE_RECORD + 140))
				return bad(err, f, "reserved bytes of a record are not zero");
		return 0;
	case ALIGN_MSG_LOCK:
		if ((rc = want_len(f, 8, err)) != 0)
			return rc;
		m->u.lock.op = be32_get(p);
		m->u.lock.origin = be32_get(p + 4);
		if (m->u.lock.op < ALIGN_LOCK_ACQUIRE || m->u.lock.op > ALIGN_LOCK_RELEASE)
			return bad(err, f, "unknown lock operation");
		return 0;
	case ALIGN_MSG_AUTH:
		if ((rc = want_len(f, 4 + ALIGN_AUTH_BYTES, err)) != 0)
			return rc;
		m->u.auth.op = be32_get(p);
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
