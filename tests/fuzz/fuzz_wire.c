/*
 * The wire decoder (align/wire.h) on arbitrary bytes.
 *
 * Input: one control byte, then the stream.  The low 2 bits pick the
 * decoder's payload limit (so ALIGN_ELIMIT and the inflated-size check are
 * reachable with small inputs); bits 2-6 pick how the stream is cut into
 * feeds; bit 7 has the target put the right check into every whole message
 * first, since a mutated payload with its old check never reaches the
 * payload decoder.  Checked beyond "no crash":
 *   - fed whole and fed in pieces (some of them empty), the stream gives
 *     the same messages, the same decode results and the same error:
 *     decoding must not depend on how TCP cut the bytes;
 *   - align_wire_feed() never claims more bytes than it was given, and a
 *     0 return means it took them all;
 *   - every payload align_msg_decode() accepts re-encodes to exactly the
 *     same bytes (the encoding is canonical), and that message, plain and
 *     deflated, decodes again to the same payload;
 *   - REPORT records survive align_wire_record_get()/put() bit for bit.
 */
#include <string.h>
#include <zlib.h>
#include "align.h"
#include "wire.h"
#include "fuzz.h"

static const size_t limits[4] = {ALIGN_WIRE_MAX, (size_t)1 << 16, 300, 20};

/* A running digest of what a decoder produced: messages and errors. */
typedef struct trace {
	uLong crc;
	unsigned messages;
} trace;

static void note(trace *t, const void *p, size_t n)
{
	t->crc = crc32(t->crc, p, (uInt)n);
}

static void note_int(trace *t, long v)
{
	note(t, &v, sizeof v);
}

/* m re-encoded (deflated when zmin > 0) must decode to payload p. */
static void reencode(const align_msg *m, size_t zmin, const unsigned char *p,
                     size_t len)
{
	unsigned char *buf;
	size_t blen, used;
	FUZZ_CHECK(align_msg_encode(m, zmin, &buf, &blen) == 0);
	if (zmin == 0) {
		FUZZ_CHECK(blen == ALIGN_WIRE_HEADER + len);
		FUZZ_CHECK(len == 0 || memcmp(buf + ALIGN_WIRE_HEADER, p, len) == 0);
	}
	align_wire_decoder *d;
	align_wire_frame f;
	FUZZ_CHECK(align_wire_decoder_create(&d, ALIGN_WIRE_MAX) == 0);
	FUZZ_CHECK(align_wire_feed(d, buf, blen, &used, &f) == 1);
	FUZZ_CHECK(used == blen && f.wire_len == blen);
	FUZZ_CHECK(f.type == m->type && f.id == m->id && f.len == len);
	FUZZ_CHECK(len == 0 || memcmp(f.payload, p, len) == 0);
	FUZZ_CHECK(align_wire_finish(d) == 0);
	align_wire_decoder_destroy(d);
	free(buf);
}

static void message(trace *t, const align_wire_frame *f, int check)
{
	align_msg m;
	align_error err = {0, ""};
	int rc = align_msg_decode(f, &m, &err);
	note_int(t, f->type);
	note_int(t, (long)f->flags);
	note_int(t, (long)f->id);
	note_int(t, (long)f->len);
	note_int(t, (long)f->wire_len);
	if (f->len)
		note(t, f->payload, f->len);
	note_int(t, rc);
	t->messages++;
	FUZZ_CHECK(align_msg_name(f->type) != NULL);
	if (rc) {
		/* Malformed, unsupported, or a value out of its range (a pitch
		 * past 90 in a RENDER view). */
		FUZZ_CHECK(rc == ALIGN_EFORMAT || rc == ALIGN_EUNSUPPORTED ||
		           rc == ALIGN_EANGLE || rc == ALIGN_ERANGE);
		FUZZ_CHECK(err.code == rc && err.msg[0] != '\0');
		FUZZ_CHECK(memchr(err.msg, '\0', sizeof err.msg) != NULL);
		return;
	}
	FUZZ_CHECK(m.type == f->type && m.id == f->id);
	if (!check)
		return;
	if (m.type == ALIGN_MSG_REPORT) {
		for (uint32_t i = 0; i < m.u.report.count; i++) {
			const unsigned char *r = m.u.report.records + (size_t)i * ALIGN_WIRE_RECORD;
			unsigned char back[ALIGN_WIRE_RECORD];
			align_node_report rec;
			align_wire_record_get(r, &rec);
			align_wire_record_put(back, &rec);
			FUZZ_CHECK(memcmp(back, r, sizeof back) == 0);
		}
	}
	reencode(&m, 0, f->payload, f->len);
	reencode(&m, 1, f->payload, f->len);
}

static uint32_t next(uint32_t *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 17;
	*s ^= *s << 5;
	return *s;
}

/*
 * Run the stream through a fresh decoder in pieces of at most piece_max
 * bytes (0: whole); seed varies the piece lengths.  Only the whole run does
 * the (slower) re-encoding checks: the pieces must agree with it anyway.
 */
static void run(const uint8_t *p, size_t n, size_t limit, size_t piece_max,
                uint32_t seed, trace *t)
{
	align_wire_decoder *d;
	align_wire_frame f;
	size_t off = 0, used;
	int rc = 0;
	t->crc = crc32(0L, Z_NULL, 0);
	t->messages = 0;
	FUZZ_CHECK(align_wire_decoder_create(&d, limit) == 0);
	while (off < n) {
		size_t want = n - off;
		if (piece_max) {
			uint32_t r = next(&seed);
			size_t k = (r & 15) == 0 ? 0 : 1 + (r >> 4) % piece_max;
			if (k < want)
				want = k;
		}
		/* The in-place path must decode the same; under the smaller
		 * limits only, since it allocates ahead (up to 4 MiB). */
		size_t room;
		void *sp = piece_max && limit <= ((size_t)1 << 16) && (seed & 0x100) ?
		           align_wire_space(d, 1, &room) : NULL;
		if (sp) {
			used = want < room ? want : room;
			memcpy(sp, p + off, used);
			rc = align_wire_wrote(d, used, &f);
			want = used;
		} else {
			rc = align_wire_feed(d, p + off, want, &used, &f);
		}
		FUZZ_CHECK(used <= want);
		off += used;
		if (rc < 0)
			break;
		if (rc == 0)
			FUZZ_CHECK(used == want);
		else
			message(t, &f, piece_max == 0);
	}
	int fin = align_wire_finish(d);
	note_int(t, rc < 0 ? rc : 0);
	note_int(t, fin);
	if (rc < 0) {
		/* Sticky: the decoder refuses anything more. */
		FUZZ_CHECK(fin == rc);
		FUZZ_CHECK(align_wire_feed(d, p, n, &used, &f) == rc && used == 0);
		FUZZ_CHECK(align_wire_error(d)[0] != '\0');
	} else {
		FUZZ_CHECK(fin == 0 || fin == ALIGN_ETRUNCATED);
	}
	const char *msg = align_wire_error(d);
	note(t, msg, strlen(msg));
	align_wire_decoder_destroy(d);
}

/* Rewrite the check field of every message that is all there, up to the first that
 * is not. */
static void fix_crcs(unsigned char *p, size_t n)
{
	for (size_t off = 0; n - off >= ALIGN_WIRE_HEADER;) {
		unsigned char *h = p + off;
		size_t len = (size_t)h[12] << 24 | (size_t)h[13] << 16 | (size_t)h[14] << 8 | h[15];
		if (len > n - off - ALIGN_WIRE_HEADER)
			break;
		align_wire_seal(h, ALIGN_WIRE_HEADER + len);
		off += ALIGN_WIRE_HEADER + len;
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	unsigned ctl = data[0];
	unsigned char *copy = NULL;
	if (ctl & 0x80) {
		if (!(copy = malloc(size)))
			return 0;
		memcpy(copy, data, size);
		fix_crcs(copy + 1, size - 1);
		data = copy;
	}
	size_t limit = limits[ctl & 3];
	/* Piece sizes: single bytes, sizes around the 20-byte header, and
	 * large pieces that hold several messages. */
	static const size_t pieces[8] = {1, 3, 7, 19, 20, 21, 128, 65536};
	size_t piece = pieces[(ctl >> 2) & 7];
	uint32_t seed = 0x9e3779b9u ^ ((ctl >> 5) & 3) ^ (uint32_t)size;
	trace whole, cut;
	run(data + 1, size - 1, limit, 0, seed, &whole);
	run(data + 1, size - 1, limit, piece, seed, &cut);
	FUZZ_CHECK(whole.messages == cut.messages);
	FUZZ_CHECK(whole.crc == cut.crc);
	free(copy);
	return 0;
}
