/*
 * The wire protocol: every type survives a round trip, compression is used
 * only when it pays, every malformed stream gets its own code, and garbage
 * never crashes the decoder.
 */
#include <math.h>
#include "testutil.h"
#include "wire.h"

#define MAXP ((size_t)1 << 20)

/* Decode one whole buffer that holds exactly one message. */
static int decode_one(const unsigned char *buf, size_t len, align_msg *m,
                      align_wire_frame *f, align_wire_decoder **keep)
{
	align_wire_decoder *d;
	AOK(align_wire_decoder_create(&d, MAXP));
	size_t used;
	int rc = align_wire_feed(d, buf, len, &used, f);
	if (rc == 1) {
		assert_int_equal(used, len);
		rc = align_msg_decode(f, m, NULL);
	}
	*keep = d; /* the frame points into it */
	return rc;
}

static void roundtrip(const align_msg *in, size_t zmin, align_msg *out,
                      align_wire_decoder **keep, unsigned *flags)
{
	unsigned char *buf;
	size_t len;
	AOK(align_msg_encode(in, zmin, &buf, &len));
	align_wire_frame f;
	AOK(decode_one(buf, len, out, &f, keep));
	assert_int_equal(out->type, in->type);
	assert_int_equal(out->id, in->id);
	assert_int_equal(f.wire_len, len);
	*flags = f.flags;
	free(buf);
}

static void test_roundtrip_every_type(void **state)
{
	(void)state;
	unsigned char cells[300];
	for (size_t i = 0; i < sizeof cells; i++)
		cells[i] = (unsigned char)(i * 7);
	align_node_report r = {.index = 2, .nodes = 3, .flags = 1, .code = -7, .sector = 3,
	                       .yaw = -44.5, .uptime_ms = 1ull << 40, .nx = 9, .ny = 8,
	                       .nz = 7, .owned_first = 3, .owned = 3, .held = 5,
	                       .crc = 0xdeadbeef, .sent = {1, 2}, .op_sent = {3, 4},
	                       .op_rounds = 5, .op_messages = 6, .wire = {7, 1ull << 63}};
	unsigned char rec[2 * ALIGN_WIRE_RECORD];
	align_wire_record_put(rec, &r);
	r.index = 0;
	align_wire_record_put(rec + ALIGN_WIRE_RECORD, &r);

	align_msg m[11];
	memset(m, 0, sizeof m);
	m[0].type = ALIGN_MSG_HELLO;
	m[0].u.hello.role = ALIGN_ROLE_NODE;
	m[0].u.hello.index = 4;
	m[0].u.hello.nodes = 5;
	m[0].u.hello.ring = 0x12345678;
	strcpy(m[0].u.hello.name, "alignd 0.1.0");
	m[1].type = ALIGN_MSG_BYE;
	m[2].type = ALIGN_MSG_ERROR;
	m[2].u.error.code = ALIGN_ECONN;
	m[2].u.error.node = 2;
	m[2].u.error.origin = ALIGN_WIRE_NONE;
	m[2].u.error.volume = 0x0123456789abcdefull;
	strcpy(m[2].u.error.text, "node 2 (127.0.0.1:1) is down");
	m[3].type = ALIGN_MSG_SUBMIT_BEGIN;
	m[3].u.submit.nx = 64;
	m[3].u.submit.ny = 32;
	m[3].u.submit.nz = 16;
	m[3].u.submit.voxel_bytes = 2;
	m[3].u.submit.vtype = 2; /* u16 */
	m[3].u.submit.partition = ALIGN_PART_CYCLIC;
	m[3].u.submit.pad = 2;
	m[3].u.submit.origin = 1;
	m[3].u.submit.spacing[0] = 1;
	m[3].u.submit.spacing[1] = 0.5;
	m[3].u.submit.spacing[2] = 1e-3;
	m[4].type = ALIGN_MSG_SLICE;
	m[4].u.slice.x = 63;
	m[4].u.slice.z = 7;
	m[4].u.slice.data = cells;
	m[4].u.slice.len = sizeof cells;
	m[5].type = ALIGN_MSG_SUBMIT_END;
	m[5].u.end.slices = 64;
	m[5].u.end.flags = ALIGN_WIRE_ABORT;
	m[6].type = ALIGN_MSG_ALIGN;
	m[6].u.align.yaw = 134.999999;
	m[6].u.align.flags = ALIGN_TO_ALT | ALIGN_WIRE_WANT_CRC;
	m[6].u.align.origin = 3;
	m[7].type = ALIGN_MSG_ROUND;
	m[7].u.round.step = 2;
	m[7].u.round.round = 9;
	m[7].u.round.dir = -1;
	m[7].u.round.data = cells;
	m[7].u.round.len = 100;
	m[8].type = ALIGN_MSG_STATUS;
	m[8].u.status.flags = ALIGN_WIRE_WANT_CRC;
	m[8].u.status.origin = 0;
	m[9].type = ALIGN_MSG_REPORT;
	m[9].u.report.op = ALIGN_OP_ALIGN;
	m[9].u.report.origin = 1;
	m[9].u.report.count = 2;
	m[9].u.report.code = ALIGN_ETIMEDOUT;
	m[9].u.report.records = rec;
	m[10].type = ALIGN_MSG_LOCK;
	m[10].u.lock.op = ALIGN_LOCK_GRANT;
	m[10].u.lock.origin = 2;
	for (size_t i = 0; i < 11; i++) {
		m[i].id = (uint32_t)(1000 + i);
		for (int z = 0; z < 2; z++) {
			align_msg o;
			align_wire_decoder *d;
			unsigned flags;
			roundtrip(&m[i], z ? 1 : 0, &o, &d, &flags);
			switch (m[i].type) {
			case ALIGN_MSG_HELLO:
				assert_memory_equal(&o.u.hello, &m[i].u.hello, sizeof o.u.hello);
				break;
			case ALIGN_MSG_ERROR:
				assert_int_equal(o.u.error.code, ALIGN_ECONN);
				assert_int_equal(o.u.error.node, 2);
				assert_true(o.u.error.volume == 0x0123456789abcdefull);
				assert_string_equal(o.u.error.text, m[i].u.error.text);
				break;
			case ALIGN_MSG_SUBMIT_BEGIN:
				assert_memory_equal(&o.u.submit, &m[i].u.submit, sizeof o.u.submit);
				break;
			case ALIGN_MSG_SLICE:
				assert_int_equal(o.u.slice.x, 63);
				assert_int_equal(o.u.slice.z, 7);
				assert_int_equal(o.u.slice.len, sizeof cells);
				assert_memory_equal(o.u.slice.data, cells, sizeof cells);
				break;
			case ALIGN_MSG_SUBMIT_END:
				assert_memory_equal(&o.u.end, &m[i].u.end, sizeof o.u.end);
				break;
			case ALIGN_MSG_ALIGN:
				assert_true(o.u.align.yaw == m[i].u.align.yaw);
				assert_int_equal(o.u.align.flags, m[i].u.align.flags);
				assert_int_equal(o.u.align.origin, 3);
				break;
			case ALIGN_MSG_ROUND:
				assert_int_equal(o.u.round.step, 2);
				assert_int_equal(o.u.round.round, 9);
				assert_int_equal(o.u.round.dir, -1);
				assert_int_equal(o.u.round.len, 100);
				assert_memory_equal(o.u.round.data, cells, 100);
				break;
			case ALIGN_MSG_STATUS:
				assert_memory_equal(&o.u.status, &m[i].u.status, sizeof o.u.status);
				break;
			case ALIGN_MSG_REPORT: {
				assert_int_equal(o.u.report.count, 2);
				assert_int_equal(o.u.report.code, ALIGN_ETIMEDOUT);
				align_node_report a;
				align_wire_record_get(o.u.report.records, &a);
				r.index = 2;
				assert_memory_equal(&a, &r, sizeof a);
				align_wire_record_get(o.u.report.records + ALIGN_WIRE_RECORD, &a);
				assert_int_equal(a.index, 0);
				break;
			}
			case ALIGN_MSG_LOCK:
				assert_memory_equal(&o.u.lock, &m[i].u.lock, sizeof o.u.lock);
				break;
			default:
				break;
			}
			align_wire_decoder_destroy(d);
		}
	}
	assert_string_equal(align_msg_name(ALIGN_MSG_ROUND), "ROUND");
	assert_string_equal(align_msg_name(ALIGN_MSG_FRAME), "FRAME");
	assert_string_equal(align_msg_name(200), "?");
}

static void test_compression_only_when_it_pays(void **state)
{
	(void)state;
	size_t n = 64 * 1024;
	unsigned char *zero = calloc(1, n), *noise = malloc(n);
	assert_non_null(zero);
	assert_non_null(noise);
	uint64_t seed = 5;
	for (size_t i = 0; i < n; i++)
		noise[i] = (unsigned char)tu_rand(&seed);
	align_msg m = {.type = ALIGN_MSG_SLICE, .id = 1};
	m.u.slice.x = 3;
	struct { unsigned char *data; size_t zmin; int deflated; } c[] = {
		{zero, ALIGN_WIRE_ZMIN, 1}, /* compressible, above threshold */
		{zero, 0, 0},               /* compression off */
		{zero, n + 100, 0},         /* below threshold */
		{noise, ALIGN_WIRE_ZMIN, 0},/* does not pay */
	};
	for (size_t i = 0; i < 4; i++) {
		m.u.slice.data = c[i].data;
		m.u.slice.len = n;
		unsigned char *buf;
		size_t len;
		AOK(align_msg_encode(&m, c[i].zmin, &buf, &len));
		if (c[i].deflated)
			assert_true(len < n / 10);
		else
			assert_int_equal(len, ALIGN_WIRE_HEADER + 8 + n); /* x, z */
		align_wire_frame f;
		align_msg o;
		align_wire_decoder *d;
		AOK(decode_one(buf, len, &o, &f, &d));
		assert_int_equal(!!(f.flags & ALIGN_WIRE_F_DEFLATE), c[i].deflated);
		assert_int_equal(o.u.slice.len, n);
		assert_memory_equal(o.u.slice.data, c[i].data, n);
		align_wire_decoder_destroy(d);
		free(buf);
	}
	free(zero);
	free(noise);
}

/* Feed a buffer in pieces of the given size; return the first result that
 * is not "need more", or what finish says. */
static int feed_all(const unsigned char *buf, size_t len, size_t chunk, size_t maxp,
                    int *messages)
{
	align_wire_decoder *d;
	AOK(align_wire_decoder_create(&d, maxp));
	int rc = 0;
	*messages = 0;
	for (size_t off = 0; off < len && rc >= 0;) {
		size_t n = len - off < chunk ? len - off : chunk, used;
		align_wire_frame f;
		rc = align_wire_feed(d, buf + off, n, &used, &f);
		assert_true(used <= n);
		off += used;
		if (rc == 1) {
			(*messages)++;
			rc = 0;
		} else if (rc == 0) {
			assert_int_equal(used, n);
		}
	}
	if (rc >= 0)
		rc = align_wire_finish(d);
	else
		assert_int_equal(align_wire_finish(d), rc); /* sticky */
	if (rc)
		assert_true(strlen(align_wire_error(d)) > 0);
	align_wire_decoder_destroy(d);
	return rc;
}

static void fix_crc(unsigned char *buf, size_t len)
{
	align_wire_seal(buf, len); /* the check a sender would write */
}

static void test_malformed_streams(void **state)
{
	(void)state;
	unsigned char data[5000];
	memset(data, 'a', sizeof data);
	align_msg m = {.type = ALIGN_MSG_SLICE, .id = 9};
	m.u.slice.data = data;
	m.u.slice.len = sizeof data;
	unsigned char *good, *zgood;
	size_t len, zlen;
	AOK(align_msg_encode(&m, 0, &good, &len));
	AOK(align_msg_encode(&m, ALIGN_WIRE_ZMIN, &zgood, &zlen));
	assert_true(zlen < len);
	unsigned char *b = malloc(2 * len);
	assert_non_null(b);
	int msgs;
	for (size_t chunk = 1; chunk <= len; chunk = chunk * 3 + 1) {
		/* Two good messages back to back. */
		memcpy(b, good, len);
		memcpy(b + len, good, len);
		assert_int_equal(feed_all(b, 2 * len, chunk, MAXP, &msgs), 0);
		assert_int_equal(msgs, 2);
		/* Bad magic. */
		memcpy(b, good, len);
		b[1] ^= 1;
		assert_int_equal(feed_all(b, len, chunk, MAXP, &msgs), ALIGN_EPROTO);
		/* Wrong version. */
		memcpy(b, good, len);
		b[4] = ALIGN_WIRE_VERSION - 1;
		assert_int_equal(feed_all(b, len, chunk, MAXP, &msgs), ALIGN_EUNSUPPORTED);
		/* Unknown flag. */
		memcpy(b, good, len);
		b[6] = 0x80;
		assert_int_equal(feed_all(b, len, chunk, MAXP, &msgs), ALIGN_EUNSUPPORTED);
		/* Length above the receiver's limit, or above any limit. */
		assert_int_equal(feed_all(good, len, chunk, 1000, &msgs), ALIGN_ELIMIT);
		memcpy(b, good, len);
		b[12] = 0xff;
		assert_int_equal(feed_all(b, len, chunk, MAXP, &msgs), ALIGN_ELIMIT);
		/* A flipped payload bit, a flipped header bit, a flipped crc. */
		size_t flips[] = {len - 1, ALIGN_WIRE_HEADER, 9, 17};
		for (size_t i = 0; i < 4; i++) {
			memcpy(b, good, len);
			b[flips[i]] ^= 0x10;
			assert_int_equal(feed_all(b, len, chunk, MAXP, &msgs), ALIGN_ECHECKSUM);
		}
		/* Truncated anywhere: in the header or in the payload. */
		size_t cuts[] = {1, 4, 19, 20, 21, len - 1};
		for (size_t i = 0; i < 6; i++)
			assert_int_equal(feed_all(good, cuts[i], chunk, MAXP, &msgs), ALIGN_ETRUNCATED);
		/* A deflated payload that lies about its size, with a valid crc. */
		memcpy(b, zgood, zlen);
		b[ALIGN_WIRE_HEADER + 3] ^= 1;
		fix_crc(b, zlen);
		assert_int_equal(feed_all(b, zlen, chunk, MAXP, &msgs), ALIGN_EFORMAT);
		/* A deflated payload inflating beyond the limit. */
		memcpy(b, zgood, zlen);
		b[ALIGN_WIRE_HEADER] = 0x7f;
		fix_crc(b, zlen);
		assert_int_equal(feed_all(b, zlen, chunk, MAXP, &msgs), ALIGN_ELIMIT);
		/* A corrupt zlib stream, with a valid crc. */
		memcpy(b, zgood, zlen);
		b[ALIGN_WIRE_HEADER + 6] ^= 0x55;
		fix_crc(b, zlen);
		assert_int_equal(feed_all(b, zlen, chunk, MAXP, &msgs), ALIGN_EFORMAT);
	}
	/* The deflated original is fine. */
	assert_int_equal(feed_all(zgood, zlen, 7, MAXP, &msgs), 0);
	assert_int_equal(msgs, 1);
	free(b);
	free(good);
	free(zgood);
}

/* Payloads of the wrong size or with bad fields, in valid frames. */
static void test_malformed_payloads(void **state)
{
	(void)state;
	static const struct { unsigned type; size_t len; int code; } c[] = {
		{ALIGN_MSG_HELLO, 15, ALIGN_EFORMAT},  {ALIGN_MSG_HELLO, 80, ALIGN_EFORMAT},
		{ALIGN_MSG_BYE, 1, ALIGN_EFORMAT},     {ALIGN_MSG_ERROR, 11, ALIGN_EFORMAT},
		{ALIGN_MSG_SUBMIT_BEGIN, 63, ALIGN_EFORMAT},
		{ALIGN_MSG_SUBMIT_BEGIN, 64, ALIGN_EFORMAT}, /* zeros: dims 0 */
		{ALIGN_MSG_SLICE, 3, ALIGN_EFORMAT},   {ALIGN_MSG_SUBMIT_END, 13, ALIGN_EFORMAT},
		{ALIGN_MSG_ALIGN, 23, ALIGN_EFORMAT},  {ALIGN_MSG_ROUND, 11, ALIGN_EFORMAT},
		{ALIGN_MSG_ROUND, 20, ALIGN_EFORMAT},  /* dir 0 */
		{ALIGN_MSG_STATUS, 9, ALIGN_EFORMAT},  {ALIGN_MSG_REPORT, 17, ALIGN_EFORMAT},
		{ALIGN_MSG_REPORT, 16, ALIGN_EFORMAT}, /* op 0 */
		{ALIGN_MSG_LOCK, 8, ALIGN_EFORMAT},    /* op 0 */
		{ALIGN_MSG_AUTH, 35, ALIGN_EFORMAT},   {ALIGN_MSG_AUTH, 36, ALIGN_EFORMAT}, /* op 0 */
		{ALIGN_MSG_PING, 1, ALIGN_EFORMAT},
		{ALIGN_MSG_RENDER, 0, ALIGN_EFORMAT},  {ALIGN_MSG_TILE, 0, ALIGN_EFORMAT},
		{ALIGN_MSG_FRAME, 23, ALIGN_EFORMAT},  {0, 0, ALIGN_EUNSUPPORTED},
		{99, 4, ALIGN_EUNSUPPORTED},
	};
	unsigned char zero[100] = {0};
	for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
		align_wire_frame f = {c[i].type, 0, 1, zero, c[i].len, 0};
		align_msg m;
		align_error e = {0, ""};
		assert_int_equal(align_msg_decode(&f, &m, &e), c[i].code);
		assert_int_equal(e.code, c[i].code);
		assert_true(strlen(e.msg) > 0);
	}
	/* Angles must be finite; error codes negative; text printable. */
	unsigned char p[16];
	align_msg m = {.type = ALIGN_MSG_ALIGN};
	m.u.align.yaw = NAN;
	unsigned char *buf;
	size_t len;
	AOK(align_msg_encode(&m, 0, &buf, &len));
	align_wire_frame f = {ALIGN_MSG_ALIGN, 0, 0, buf + ALIGN_WIRE_HEADER, 24, len};
	align_msg o;
	assert_int_equal(align_msg_decode(&f, &o, NULL), ALIGN_EANGLE);
	free(buf);
	memset(p, 0, sizeof p);
	p[3] = 5; /* code +5 */
	f = (align_wire_frame){ALIGN_MSG_ERROR, 0, 0, p, 12, 0};
	assert_int_equal(align_msg_decode(&f, &o, NULL), ALIGN_EFORMAT);
	p[0] = 0xff;
	p[12] = '\n';
	f.len = 13;
	assert_int_equal(align_msg_decode(&f, &o, NULL), ALIGN_EFORMAT);
	/* A submit's voxel type is one of the five, its size the type's. */
	static const struct { uint32_t vtype, vb; int code; } vt[] = {
		{1, 1, 0}, {2, 2, 0}, {3, 2, 0}, {4, 4, 0}, {5, 4, 0},
		{0, 1, ALIGN_EFORMAT}, {6, 4, ALIGN_EFORMAT}, {4, 1, ALIGN_EFORMAT},
		{1, 2, ALIGN_EFORMAT}, {5, 8, ALIGN_EFORMAT},
	};
	for (size_t i = 0; i < sizeof vt / sizeof vt[0]; i++) {
		align_msg sb = {.type = ALIGN_MSG_SUBMIT_BEGIN};
		sb.u.submit.nx = sb.u.submit.ny = sb.u.submit.nz = 4;
		sb.u.submit.spacing[0] = sb.u.submit.spacing[1] = sb.u.submit.spacing[2] = 1;
		sb.u.submit.vtype = vt[i].vtype, sb.u.submit.voxel_bytes = vt[i].vb;
		AOK(align_msg_encode(&sb, 0, &buf, &len));
		f = (align_wire_frame){ALIGN_MSG_SUBMIT_BEGIN, 0, 0, buf + ALIGN_WIRE_HEADER,
		                       len - ALIGN_WIRE_HEADER, len};
		assert_int_equal(align_msg_decode(&f, &o, NULL), vt[i].code);
		free(buf);
	}
	/* Encoder refuses what it cannot send. */
	align_msg big = {.type = ALIGN_MSG_SLICE};
	big.u.slice.len = ALIGN_WIRE_MAX;
	big.u.slice.data = p;
	assert_int_equal(align_msg_encode(&big, 0, &buf, &len), ALIGN_ELIMIT);
	big.type = 77;
	assert_int_equal(align_msg_encode(&big, 0, &buf, &len), ALIGN_EINVAL);
	assert_null(buf);
	assert_int_equal(align_wire_decoder_create(&(align_wire_decoder *){NULL}, 0), ALIGN_EINVAL);
}

/* Random bytes, random mutations of good streams, random chunking: the
 * decoder returns codes and never crashes; every loop is bounded. */
static void test_garbage_never_crashes(void **state)
{
	(void)state;
	uint64_t seed = 31337;
	unsigned char good[4096];
	size_t glen = 0;
	align_msg m = {.type = ALIGN_MSG_ROUND, .id = 3};
	unsigned char cells[600];
	memset(cells, 3, sizeof cells);
	m.u.round.step = 0;
	m.u.round.round = 1;
	m.u.round.dir = 1;
	m.u.round.data = cells;
	m.u.round.len = sizeof cells;
	for (int z = 0; z < 2; z++) {
		unsigned char *buf;
		size_t len;
		AOK(align_msg_encode(&m, z ? 64 : 0, &buf, &len));
		memcpy(good + glen, buf, len);
		glen += len;
		free(buf);
	}
	unsigned char junk[8192];
	unsigned counts[4] = {0, 0, 0, 0}; /* stream errors, frames, decoded, refused */
	for (int it = 0; it < 3000; it++) {
		size_t len;
		if (it % 2) {
			len = tu_rand(&seed) % sizeof junk;
			for (size_t i = 0; i < len; i++)
				junk[i] = (unsigned char)tu_rand(&seed);
		} else {
			memcpy(junk, good, glen);
			len = glen;
			/* Half of these only chunked: frames come through. */
			for (int k = (int)(tu_rand(&seed) % 4); it % 4 == 2 && k >= 0; k--)
				junk[tu_rand(&seed) % glen] ^= (unsigned char)(1u << (tu_rand(&seed) % 8));
			if (tu_rand(&seed) % 3 == 0)
				len = tu_rand(&seed) % glen;
		}
		align_wire_decoder *d;
		size_t max = 1 + tu_rand(&seed) % 8192;
		AOK(align_wire_decoder_create(&d, max));
		size_t off = 0;
		int rc = 0;
		for (int guard = 0; guard < 20000 && off < len; guard++) {
			size_t n = 1 + tu_rand(&seed) % 64, used = SIZE_MAX;
			if (n > len - off)
				n = len - off;
			align_wire_frame f;
			rc = align_wire_feed(d, junk + off, n, &used, &f);
			assert_true(used <= n);
			off += used;
			if (rc < 0) {
				/* A known code, said, and sticky. */
				assert_string_not_equal(align_err_name(rc), "ALIGN_E?");
				assert_true(align_wire_error(d)[0] != '\0');
				assert_int_equal(align_wire_feed(d, junk, 1, &used, &f), rc);
				assert_int_equal(align_wire_finish(d), rc);
				counts[0]++;
				break;
			}
			if (rc == 0) {
				assert_int_equal(used, n); /* all taken, more needed */
				continue;
			}
			assert_int_equal(rc, 1);
			assert_true(f.len <= max && f.wire_len >= ALIGN_WIRE_HEADER);
			counts[1]++;
			align_msg o;
			align_error e = {0, ""};
			int drc = align_msg_decode(&f, &o, &e);
			if (drc == 0) {
				assert_int_equal(o.type, f.type);
				counts[2]++;
			}
			/* The payload changed past the checksum, its length and
			 * type too: the message decoder's own checks, alone. */
			static unsigned char bad[sizeof cells + 64];
			align_wire_frame g = f;
			g.len = f.len <= sizeof bad ? f.len : sizeof bad;
			memcpy(bad, f.payload, g.len);
			for (int k = (int)(tu_rand(&seed) % 4); g.len && k >= 0; k--)
				bad[tu_rand(&seed) % g.len] = (unsigned char)tu_rand(&seed);
			if (tu_rand(&seed) % 2)
				g.len = tu_rand(&seed) % sizeof bad;
			if (tu_rand(&seed) % 2)
				g.type = (unsigned)(tu_rand(&seed) % 256);
			g.payload = bad;
			drc = align_msg_decode(&g, &o, &e);
			if (drc == 0) {
				assert_int_equal(o.type, g.type);
			} else {
				assert_true(drc < 0);
				assert_string_not_equal(align_err_name(drc), "ALIGN_E?");
				assert_true(e.msg[0] != '\0');
				counts[3]++;
			}
		}
		/* Between messages, inside one, or the stream's error. */
		int frc = align_wire_finish(d);
		assert_true(frc == 0 || frc == ALIGN_ETRUNCATED || (rc < 0 && frc == rc));
		align_wire_decoder_destroy(d);
	}
	/* Both ways out were taken: bad streams refused, frames decoded, and
	 * frames that came through whole but whose fields were refused. */
	assert_true(counts[0] > 100 && counts[1] > 100 && counts[2] > 100 && counts[3] > 0);
}

/* Every single-bit flip of a payload is caught, and so are changes that
 * cancel under a bare multiply-xor: the top bit of two words of one lane,
 * two words swapped, a run zeroed. */
static void test_payload_corruption(void **state)
{
	(void)state;
	uint64_t seed = 7;
	unsigned char data[1000 + 37];
	for (size_t i = 0; i < sizeof data; i++)
		data[i] = (unsigned char)tu_rand(&seed);
	align_msg m = {.type = ALIGN_MSG_SLICE, .id = 4};
	m.u.slice.data = data;
	m.u.slice.len = sizeof data;
	unsigned char *good, *b;
	size_t len;
	int msgs;
	AOK(align_msg_encode(&m, 0, &good, &len));
	assert_non_null(b = malloc(len));
	size_t pay = ALIGN_WIRE_HEADER + 4; /* the cells, after the slice's x */
	for (size_t i = ALIGN_WIRE_HEADER; i < len; i++)
		for (int bit = 0; bit < 8; bit++) {
			memcpy(b, good, len);
			b[i] ^= (unsigned char)(1u << bit);
			assert_int_equal(feed_all(b, len, len, MAXP, &msgs), ALIGN_ECHECKSUM);
		}
	for (size_t w = 0; w + 8 * 8 + 8 <= len - pay; w += 8) {
		memcpy(b, good, len); /* bit 63 of words w and w + 8 (one lane) */
		b[pay + w + 7] ^= 0x80;
		b[pay + w + 64 + 7] ^= 0x80;
		assert_int_equal(feed_all(b, len, len, MAXP, &msgs), ALIGN_ECHECKSUM);
		memcpy(b, good, len); /* words w and w + 8 swapped */
		memcpy(b + pay + w, good + pay + w + 64, 8);
		memcpy(b + pay + w + 64, good + pay + w, 8);
		assert_int_equal(feed_all(b, len, len, MAXP, &msgs), ALIGN_ECHECKSUM);
		memcpy(b, good, len); /* 24 bytes zeroed */
		memset(b + pay + w, 0, 24);
		assert_int_equal(feed_all(b, len, len, MAXP, &msgs), ALIGN_ECHECKSUM);
	}
	free(b);
	free(good);
}

/* Receiving in place (space, wrote) gives what feed gives, in any pieces,
 * and take hands the payload over. */
static void test_receive_in_place(void **state)
{
	(void)state;
	uint64_t seed = 11;
	static unsigned char cells[70000];
	for (size_t i = 0; i < sizeof cells; i++)
		cells[i] = (unsigned char)tu_rand(&seed);
	align_msg m = {.type = ALIGN_MSG_ROUND, .id = 5};
	m.u.round.round = 2;
	m.u.round.dir = -1;
	m.u.round.len = sizeof cells;
	unsigned char *buf, *bulk;
	size_t len;
	AOK(align_msg_encode_open(&m, &buf, &len, &bulk));
	memcpy(bulk, cells, sizeof cells);
	align_wire_seal(buf, len);
	m.u.round.data = cells;
	unsigned char *ref;
	size_t rlen;
	AOK(align_msg_encode(&m, 0, &ref, &rlen));
	assert_int_equal(len, rlen);
	assert_memory_equal(buf, ref, len);
	for (int it = 0; it < 20; it++) {
		align_wire_decoder *d;
		AOK(align_wire_decoder_create(&d, MAXP));
		size_t off = 0, used, n;
		align_wire_frame f;
		int rc = 0;
		while (rc == 0 && off < len) {
			void *sp = align_wire_space(d, 1 + it * 100, &n);
			size_t k = 1 + tu_rand(&seed) % 9000;
			if (sp) {
				k = k < n ? k : n;
				memcpy(sp, buf + off, k);
				rc = align_wire_wrote(d, k, &f);
			} else {
				k = k < len - off ? k : len - off;
				rc = align_wire_feed(d, buf + off, k, &used, &f);
				k = used;
			}
			off += k;
		}
		assert_int_equal(rc, 1);
		assert_int_equal(off, len);
		align_msg o;
		AOK(align_msg_decode(&f, &o, NULL));
		assert_int_equal(o.u.round.len, sizeof cells);
		assert_memory_equal(o.u.round.data, cells, sizeof cells);
		unsigned char *own = align_wire_take(d);
		assert_ptr_equal(own, f.payload);
		assert_null(align_wire_take(d));
		assert_int_equal(align_wire_finish(d), 0);
		/* A flipped byte is caught on this path too. */
		buf[len - 1 - (size_t)it] ^= 4;
		for (off = 0, rc = 0; rc == 0 && off < len;) {
			void *sp = align_wire_space(d, 1, &n);
			if (sp) {
				memcpy(sp, buf + off, n);
				rc = align_wire_wrote(d, n, &f);
				off += n;
			} else {
				rc = align_wire_feed(d, buf + off, len - off, &used, &f);
				off += used;
			}
		}
		assert_int_equal(rc, ALIGN_ECHECKSUM);
		buf[len - 1 - (size_t)it] ^= 4;
		free(own);
		align_wire_decoder_destroy(d);
	}
	free(buf);
	free(ref);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_roundtrip_every_type),
		cmocka_unit_test(test_compression_only_when_it_pays),
		cmocka_unit_test(test_malformed_streams),
		cmocka_unit_test(test_malformed_payloads),
		cmocka_unit_test(test_payload_corruption),
		cmocka_unit_test(test_receive_in_place),
		cmocka_unit_test(test_garbage_never_crashes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
