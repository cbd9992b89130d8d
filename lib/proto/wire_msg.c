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

const char *align_wire_vtype_name(unsigned vtype)
{
	return vtype == ALIGN_WIRE_U32 ? "u32" : vtype <= ALIGN_F32 ? align_type_name((int)vtype) : NULL;
}

/* ------------------------------------------------------------------------
 * Fixed fields
 */
static size_t width(int kind)
{
	return kind == ALIGN__W_U32 || kind == ALIGN__W_I32 ? 4 : kind == ALIGN__W_AUTH ?
	       ALIGN_AUTH_BYTES : 8;
}

size_t align__fields_len(const align__fields *l)
{
	size_t n = 0;
	for (size_t i = 0; i < l->n; i++)
		n += width(l->f[i].kind);
	return n;
}

size_t align__fields_put(unsigned char *p, const align__fields *l)
{
	size_t at = 0;
	for (size_t i = 0; i < l->n; i++) {
		const void *v = l->f[i].p;
		switch (l->f[i].kind) {
		case ALIGN__W_U32: be32_put(p + at, *(const uint32_t *)v); break;
		case ALIGN__W_I32: be32_put(p + at, (uint32_t)*(const int32_t *)v); break;
		case ALIGN__W_U64: be64_put(p + at, *(const uint64_t *)v); break;
		case ALIGN__W_F64: bed_put(p + at, *(const double *)v); break;
		default: memcpy(p + at, v, ALIGN_AUTH_BYTES); break;
		}
		at += width(l->f[i].kind);
	}
	return at;
}

size_t align__fields_get(const unsigned char *p, const align__fields *l)
{
	size_t at = 0;
	for (size_t i = 0; i < l->n; i++) {
		void *v = l->f[i].p;
		switch (l->f[i].kind) {
		case ALIGN__W_U32: *(uint32_t *)v = be32_get(p + at); break;
		case ALIGN__W_I32: *(int32_t *)v = (int32_t)be32_get(p + at); break;
		case ALIGN__W_U64: *(uint64_t *)v = be64_get(p + at); break;
		case ALIGN__W_F64: *(double *)v = bed_get(p + at); break;
		default: memcpy(v, p + at, ALIGN_AUTH_BYTES); break;
		}
		at += width(l->f[i].kind);
	}
	return at;
}

/* ------------------------------------------------------------------------
 * Records: a node's line of a REPORT, its last word reserved (zero).
 */
static const align__fields *record_fields(align__fields *l, align_node_report *r,
                                          uint32_t *reserved)
{
	l->n = 0;
	FIELD(l, r->index);
	FIELD(l, r->nodes);
	FIELD(l, r->flags);
	FIELD(l, r->code);
	FIELD(l, r->sector);
	FIELD(l, r->crc);
	FIELD(l, r->yaw);
	FIELD(l, r->uptime_ms);
	FIELD(l, r->nx);
	FIELD(l, r->ny);
	FIELD(l, r->nz);
	FIELD(l, r->owned_first);
	FIELD(l, r->owned);
	FIELD(l, r->held);
	FIELDS(l, r->sent, 2);
	FIELDS(l, r->op_sent, 2);
	FIELD(l, r->op_rounds);
	FIELD(l, r->op_messages);
	FIELDS(l, r->wire, 2);
	FIELD(l, r->volume);
	FIELD(l, r->store);
	FIELD(l, *reserved);
	return l;
}

_Static_assert(ALIGN_WIRE_RECORD == 144, "a record's fields take 144 bytes");

void align_wire_record_put(unsigned char *p, const align_node_report *r)
{
	align_node_report c = *r;
	uint32_t reserved = 0;
	align__fields l;
	align__fields_put(p, record_fields(&l, &c, &reserved));
}

void align_wire_record_get(const unsigned char *p, align_node_report *r)
{
	uint32_t reserved;
	align__fields l;
	align__fields_get(p, record_fields(&l, r, &reserved));
}

/* ------------------------------------------------------------------------
 * Each type's fixed fields, and how long its bulk (text, cells, records)
 * after them may be: the one list its encoder and decoder walk.
 */
static const size_t unbounded = (size_t)-1;

static void fields(align__fields *l, align_msg *m, size_t *bulk_max)
{
	*bulk_max = 0;
	switch (m->type) {
	case ALIGN_MSG_HELLO:
		FIELD(l, m->u.hello.role);
		FIELD(l, m->u.hello.index);
		FIELD(l, m->u.hello.nodes);
		FIELD(l, m->u.hello.ring);
		*bulk_max = ALIGN_WIRE_NAME_MAX;
		break;
	case ALIGN_MSG_ERROR:
		FIELD(l, m->u.error.code);
		FIELD(l, m->u.error.node);
		FIELD(l, m->u.error.origin);
		FIELD(l, m->u.error.volume);
		*bulk_max = ALIGN_WIRE_TEXT_MAX;
		break;
	case ALIGN_MSG_SUBMIT_BEGIN:
		FIELD(l, m->u.submit.nx);
		FIELD(l, m->u.submit.ny);
		FIELD(l, m->u.submit.nz);
		FIELD(l, m->u.submit.voxel_bytes);
		FIELD(l, m->u.submit.vtype);
		FIELD(l, m->u.submit.partition);
		FIELD(l, m->u.submit.pad);
		FIELD(l, m->u.submit.origin);
		FIELDS(l, m->u.submit.spacing, 3);
		FIELD(l, m->u.submit.volume);
		break;
	case ALIGN_MSG_SLICE:
		FIELD(l, m->u.slice.x);
		FIELD(l, m->u.slice.z);
		*bulk_max = unbounded;
		break;
	case ALIGN_MSG_SUBMIT_END:
		FIELD(l, m->u.end.slices);
		FIELD(l, m->u.end.flags);
		FIELD(l, m->u.end.origin);
		break;
	case ALIGN_MSG_ALIGN:
		FIELD(l, m->u.align.yaw);
		FIELD(l, m->u.align.flags);
		FIELD(l, m->u.align.origin);
		FIELD(l, m->u.align.volume);
		break;
	case ALIGN_MSG_ROUND:
		FIELD(l, m->u.round.step);
		FIELD(l, m->u.round.round);
		FIELD(l, m->u.round.dir);
		*bulk_max = unbounded;
		break;
	case ALIGN_MSG_STATUS:
		FIELD(l, m->u.status.flags);
		FIELD(l, m->u.status.origin);
		break;
	case ALIGN_MSG_REPORT:
		FIELD(l, m->u.report.op);
		FIELD(l, m->u.report.origin);
		FIELD(l, m->u.report.count);
		FIELD(l, m->u.report.code);
		*bulk_max = unbounded;
		break;
	case ALIGN_MSG_LOCK:
		FIELD(l, m->u.lock.op);
		FIELD(l, m->u.lock.origin);
		break;
	case ALIGN_MSG_AUTH:
		FIELD(l, m->u.auth.op);
		FIELD_AUTH(l, m->u.auth.data);
		break;
	default: /* BYE, PING: nothing */
		break;
	}
}

int align__wire_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                      const void **bulk, size_t *blen)
{
	*bulk = NULL;
	*blen = 0;
	switch (m->type) {
	case ALIGN_MSG_RENDER:
	case ALIGN_MSG_TILE:
	case ALIGN_MSG_FRAME:
		return align__wire_render_fixed(m, f, flen, bulk, blen);
	case ALIGN_MSG_HELLO: case ALIGN_MSG_BYE: case ALIGN_MSG_ERROR:
	case ALIGN_MSG_SUBMIT_BEGIN: case ALIGN_MSG_SLICE: case ALIGN_MSG_SUBMIT_END:
	case ALIGN_MSG_ALIGN: case ALIGN_MSG_ROUND: case ALIGN_MSG_STATUS: case ALIGN_MSG_REPORT:
	case ALIGN_MSG_LOCK: case ALIGN_MSG_AUTH: case ALIGN_MSG_PING:
		break;
	default:
		return ALIGN_EINVAL;
	}
	align_msg c = *m;
	align__fields l = {.n = 0};
	size_t max;
	fields(&l, &c, &max);
	*flen = align__fields_put(f, &l);
	switch (m->type) {
	case ALIGN_MSG_HELLO:
		*bulk = m->u.hello.name;
		*blen = strnlen(m->u.hello.name, sizeof m->u.hello.name);
		break;
	case ALIGN_MSG_ERROR:
		*bulk = m->u.error.text;
		*blen = strnlen(m->u.error.text, sizeof m->u.error.text);
		break;
	case ALIGN_MSG_SLICE:
		*bulk = m->u.slice.data;
		*blen = m->u.slice.len;
		break;
	case ALIGN_MSG_ROUND:
		*bulk = m->u.round.data;
		*blen = m->u.round.len;
		break;
	case ALIGN_MSG_REPORT:
		*bulk = m->u.report.records;
		*blen = (size_t)m->u.report.count * ALIGN_WIRE_RECORD;
		break;
	default:
		break;
	}
	return *blen > max || (*blen && !*bulk) ? ALIGN_EINVAL : 0;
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

int align_msg_decode(const align_wire_frame *f, align_msg *m, align_error *err)
{
	if (!f || !m || (f->len && !f->payload))
		return ALIGN_EINVAL;
	memset(m, 0, sizeof *m);
	m->type = f->type;
	m->id = f->id;
	m->wire_len = f->wire_len;
	switch (f->type) {
	case ALIGN_MSG_RENDER:
	case ALIGN_MSG_TILE:
	case ALIGN_MSG_FRAME:
		return align__wire_render_decode(f, m, err);
	case ALIGN_MSG_HELLO: case ALIGN_MSG_BYE: case ALIGN_MSG_ERROR:
	case ALIGN_MSG_SUBMIT_BEGIN: case ALIGN_MSG_SLICE: case ALIGN_MSG_SUBMIT_END:
	case ALIGN_MSG_ALIGN: case ALIGN_MSG_ROUND: case ALIGN_MSG_STATUS: case ALIGN_MSG_REPORT:
	case ALIGN_MSG_LOCK: case ALIGN_MSG_AUTH: case ALIGN_MSG_PING:
		break;
	default:
		return align__fail(err, ALIGN_EUNSUPPORTED, "message type %u (%s) not supported",
		                   f->type, align_msg_name(f->type));
	}
	align__fields l = {.n = 0};
	size_t max;
	fields(&l, m, &max);
	size_t fixed = align__fields_len(&l);
	if (max == 0 && f->len != fixed)
		return align__fail(err, ALIGN_EFORMAT, "%s message: %zu payload bytes, want %zu",
		                   align_msg_name(f->type), f->len, fixed);
	if (max == unbounded && f->len < fixed)
		return bad(err, f, "shorter than its header");
	if (f->len < fixed || f->len - fixed > max)
		return bad(err, f, "length out of range");
	/* An empty payload (BYE, PING) may have no buffer at all. */
	const unsigned char *b = f->len ? f->payload + align__fields_get(f->payload, &l) : NULL;
	size_t blen = f->len - fixed;
	switch (f->type) {
	case ALIGN_MSG_HELLO:
		if (m->u.hello.role > ALIGN_ROLE_NODE)
			return bad(err, f, "unknown role");
		if (!text_ok(b, blen))
			return bad(err, f, "name is not text");
		memcpy(m->u.hello.name, b, blen);
		return 0;
	case ALIGN_MSG_ERROR:
		if (m->u.error.code >= 0)
			return bad(err, f, "error code is not negative");
		if (!text_ok(b, blen))
			return bad(err, f, "text is not text");
		memcpy(m->u.error.text, b, blen);
		return 0;
	case ALIGN_MSG_SUBMIT_BEGIN: {
		for (int i = 0; i < 3; i++)
			if (!isfinite(m->u.submit.spacing[i]) || m->u.submit.spacing[i] <= 0)
				return bad(err, f, "spacing is not a positive number");
		uint32_t vb = m->u.submit.voxel_bytes;
		if (!m->u.submit.nx || !m->u.submit.ny || !m->u.submit.nz)
			return bad(err, f, "a dimension is zero");
		/* The type's size: a node renders by the type, and shifts by the
		 * size. */
		static const uint32_t size_of[] = {0, 1, 2, 2, 4, 4}; /* by vtype */
		uint32_t vt = m->u.submit.vtype;
		if (vt == 0 || vt > ALIGN_WIRE_U32)
			return bad(err, f, "voxel type is not 1 (u8) .. 5 (u32)");
		if (vb != size_of[vt])
			return bad(err, f, "voxel size is not its type's");
		if (m->u.submit.partition > ALIGN_PART_CYCLIC || m->u.submit.pad > 3)
			return bad(err, f, "unknown partition or pad above 3");
		return 0;
	}
	case ALIGN_MSG_SLICE:
		m->u.slice.data = b;
		m->u.slice.len = blen;
		return 0;
	case ALIGN_MSG_SUBMIT_END:
		return m->u.end.flags != 0 && m->u.end.flags != ALIGN_WIRE_ABORT &&
		       m->u.end.flags != ALIGN_WIRE_COMMIT && m->u.end.flags != ALIGN_WIRE_PREPARE
		       ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_ALIGN:
		if (!isfinite(m->u.align.yaw))
			return align__fail(err, ALIGN_EANGLE, "ALIGN message: yaw is not finite");
		if (m->u.align.flags & ~(ALIGN_TO_ALT | ALIGN_WIRE_WANT_CRC))
			return bad(err, f, "unknown flags");
		return 0;
	case ALIGN_MSG_ROUND:
		if (m->u.round.dir != 1 && m->u.round.dir != -1)
			return bad(err, f, "direction is not +1 or -1");
		if (m->u.round.round == 0)
			return bad(err, f, "round 0");
		m->u.round.data = b;
		m->u.round.len = blen;
		return 0;
	case ALIGN_MSG_STATUS:
		return m->u.status.flags & ~ALIGN_WIRE_WANT_CRC ? bad(err, f, "unknown flags") : 0;
	case ALIGN_MSG_REPORT:
		if (m->u.report.op < ALIGN_OP_SUBMIT || m->u.report.op > ALIGN_OP_RENDER)
			return bad(err, f, "unknown operation");
		if (m->u.report.code > 0)
			return bad(err, f, "positive result code");
		if (blen / ALIGN_WIRE_RECORD != m->u.report.count || blen % ALIGN_WIRE_RECORD)
			return bad(err, f, "record count does not match its length");
		m->u.report.records = b;
		/* The last word of a record is reserved: zero, so that a record
		 * reads back to the bytes it came from. */
		for (uint32_t i = 0; i < m->u.report.count; i++)
			if (be32_get(b + (size_t)i * ALIGN_WIRE_RECORD + ALIGN_WIRE_RECORD - 4))
				return bad(err, f, "reserved bytes of a record are not zero");
		return 0;
	case ALIGN_MSG_LOCK:
		if (m->u.lock.op < ALIGN_LOCK_ACQUIRE || m->u.lock.op > ALIGN_LOCK_RELEASE)
			return bad(err, f, "unknown lock operation");
		return 0;
	case ALIGN_MSG_AUTH:
		if (m->u.auth.op != ALIGN_AUTH_CHALLENGE && m->u.auth.op != ALIGN_AUTH_RESPONSE)
			return bad(err, f, "unknown operation");
		return 0;
	default: /* BYE, PING */
		return 0;
	}
}
