/*
 * Writes the wire target's seed corpus (tests/fuzz/corpus/wire/): one
 * message of every type from the library's own encoder, a deflated slice,
 * and a conversation of several messages in one stream.  Each file is the
 * target's control byte and the stream.  Rebuild the seeds with
 *
 *   make && cc -Iinclude -Ilib/proto $(pkg-config --cflags OpenEXR) tests/fuzz/gen_wire.c \
 *     build/obj/libalign_proto.a lib/libalign.a -lOpenEXRCore-3_1 -lsodium -lz -lm -pthread \
 *     -o /tmp/gen_wire && /tmp/gen_wire tests/fuzz/corpus/wire
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "align.h"
#include "wire.h"

static void put(const char *dir, const char *name, unsigned ctl,
                const unsigned char *p, size_t n)
{
	char path[512];
	snprintf(path, sizeof path, "%s/%s", dir, name);
	FILE *f = fopen(path, "wb");
	if (!f || fputc((int)ctl, f) == EOF || fwrite(p, 1, n, f) != n || fclose(f)) {
		perror(path);
		exit(1);
	}
}

/* Append m's encoding to *s (size *n). */
static void add(unsigned char **s, size_t *n, const align_msg *m, size_t zmin)
{
	unsigned char *b;
	size_t len;
	if (align_msg_encode(m, zmin, &b, &len)) {
		fprintf(stderr, "encode %s failed\n", align_msg_name(m->type));
		exit(1);
	}
	/* Every seed must be a message the decoder takes. */
	align_wire_decoder *d;
	align_wire_frame f;
	align_msg back;
	size_t used;
	if (align_wire_decoder_create(&d, ALIGN_WIRE_MAX) || align_wire_feed(d, b, len, &used, &f) != 1 ||
	    align_msg_decode(&f, &back, NULL)) {
		fprintf(stderr, "%s does not decode\n", align_msg_name(m->type));
		exit(1);
	}
	align_wire_decoder_destroy(d);
	unsigned char *t = realloc(*s, *n + len);
	if (!t)
		exit(1);
	memcpy(t + *n, b, len);
	*s = t;
	*n += len;
	free(b);
}

int main(int argc, char **argv)
{
	if (argc != 2) {
		fprintf(stderr, "usage: gen_wire DIR\n");
		return 2;
	}
	static unsigned char cells[6000], recs[2 * ALIGN_WIRE_RECORD];
	for (size_t i = 0; i < sizeof cells; i++)
		cells[i] = (unsigned char)(i / 7);
	align_node_report r = {0};
	r.nodes = 2;
	r.flags = ALIGN_NODE_VOLUME;
	r.yaw = 12.5;
	r.nx = r.ny = r.nz = 8;
	r.owned = 4;
	r.held = 6;
	align_wire_record_put(recs, &r);
	r.index = 1;
	r.owned_first = 4;
	align_wire_record_put(recs + ALIGN_WIRE_RECORD, &r);

	align_msg m[15];
	memset(m, 0, sizeof m);
	m[0].type = ALIGN_MSG_HELLO;
	m[0].u.hello.role = ALIGN_ROLE_NODE;
	m[0].u.hello.nodes = 2;
	m[0].u.hello.ring = 0xabcdef01u;
	strcpy(m[0].u.hello.name, "node0");
	m[1].type = ALIGN_MSG_BYE;
	m[2].type = ALIGN_MSG_ERROR;
	m[2].u.error.code = ALIGN_EPROTO;
	m[2].u.error.node = 1;
	strcpy(m[2].u.error.text, "bad magic\tfrom peer");
	m[3].type = ALIGN_MSG_SUBMIT_BEGIN;
	m[3].u.submit.nx = m[3].u.submit.ny = m[3].u.submit.nz = 8;
	m[3].u.submit.voxel_bytes = 1;
	m[3].u.submit.vtype = ALIGN_U8;
	m[3].u.submit.pad = 1;
	m[3].u.submit.origin = ALIGN_WIRE_NONE;
	m[3].u.submit.spacing[0] = m[3].u.submit.spacing[1] = m[3].u.submit.spacing[2] = 1;
	m[4].type = ALIGN_MSG_SLICE;
	m[4].u.slice.x = 3;
	m[4].u.slice.data = cells;
	m[4].u.slice.len = 64;
	m[5].type = ALIGN_MSG_SUBMIT_END;
	m[5].u.end.slices = 8;
	m[6].type = ALIGN_MSG_ALIGN;
	m[6].u.align.yaw = 30;
	m[6].u.align.flags = ALIGN_WIRE_WANT_CRC;
	m[7].type = ALIGN_MSG_ROUND;
	m[7].u.round.step = 1;
	m[7].u.round.round = 1;
	m[7].u.round.dir = -1;
	m[7].u.round.data = cells;
	m[7].u.round.len = 24;
	m[8].type = ALIGN_MSG_STATUS;
	m[8].u.status.flags = ALIGN_WIRE_WANT_CRC;
	m[9].type = ALIGN_MSG_REPORT;
	m[9].u.report.op = ALIGN_OP_STATUS;
	m[9].u.report.count = 2;
	m[9].u.report.records = recs;
	m[10].type = ALIGN_MSG_LOCK;
	m[10].u.lock.op = ALIGN_LOCK_GRANT;
	m[11].type = ALIGN_MSG_SLICE; /* big and compressible: goes deflated */
	m[11].u.slice.data = cells;
	m[11].u.slice.len = sizeof cells;
	/* Render settings with a cut: a crop box, a clip plane, the view plane. */
	align_tf *tf;
	static unsigned char pts[2 * ALIGN_WIRE_TF_POINT];
	if (align_tf_ramp(&tf, 0, 255) || align_tf_points(tf) != 2)
		return 1;
	align_wire_tf_put(pts, tf);
	align_tf_destroy(tf);
	m[12].type = ALIGN_MSG_RENDER;
	m[12].u.render.op = ALIGN_RENDER_SETUP;
	m[12].u.render.view.yaw = 30;
	m[12].u.render.zoom = 1;
	align_render_opts_default(&m[12].u.render.opts);
	m[12].u.render.opts.crop = 1;
	m[12].u.render.opts.crop_box[1] = m[12].u.render.opts.crop_box[3] = 5;
	m[12].u.render.opts.crop_box[5] = 6.5;
	m[12].u.render.opts.nclips = 1;
	m[12].u.render.opts.clip[0][0] = 1, m[12].u.render.opts.clip[0][3] = 3;
	m[12].u.render.opts.clip_view = 1, m[12].u.render.opts.clip_depth = -1;
	m[12].u.render.points = 2;
	m[12].u.render.tf = pts;
	m[12].u.render.pixels = ALIGN_WIRE_PX_SRGB8; /* PPM pixels over a background */
	m[12].u.render.background[0] = 0.25, m[12].u.render.background[2] = 1;
	/* A 3 x 2 frame of half pixels after one render record, and a tile of
	 * two runs (columns 0 and 2..3) of 2 rays. */
	static unsigned char fbulk[ALIGN_WIRE_RREC + 3 * 2 * 8], tbulk[ALIGN_WIRE_RREC + 16 + 3 * 2 * 16];
	align_render_report rr = {.index = 1, .flags = ALIGN_STAGE_RENDER, .rays = 6, .tile = {9, 7}};
	align_wire_rrecord_put(fbulk, &rr);
	for (size_t i = ALIGN_WIRE_RREC; i < sizeof fbulk; i++)
		fbulk[i] = (unsigned char)(i * 37);
	m[13].type = ALIGN_MSG_FRAME;
	m[13].u.frame.w = 3;
	m[13].u.frame.h = 2;
	m[13].u.frame.stages = ALIGN_STAGE_RENDER | ALIGN_STAGE_WARP;
	m[13].u.frame.count = 1;
	m[13].u.frame.pixels = ALIGN_WIRE_PX_HALF;
	m[13].u.frame.bulk = fbulk;
	m[13].u.frame.len = sizeof fbulk;
	static const uint32_t runs[4] = {0, 1, 2, 2};
	static const float cols[3 * 2 * 4] = {0.5f, 0.25f, 0, 1};
	align_wire_tile_pack(tbulk, &rr, runs, 2, cols, 3, 2);
	m[14].type = ALIGN_MSG_TILE;
	m[14].u.tile.origin = 0;
	m[14].u.tile.node = 1;
	m[14].u.tile.nu = 4;
	m[14].u.tile.nv = 2;
	m[14].u.tile.nruns = 2;
	m[14].u.tile.bulk = tbulk;
	m[14].u.tile.len = sizeof tbulk;

	unsigned char *all = NULL;
	size_t nall = 0;
	for (int i = 0; i < 15; i++) {
		unsigned char *s = NULL;
		size_t n = 0;
		m[i].id = (uint32_t)i + 1;
		add(&s, &n, &m[i], ALIGN_WIRE_ZMIN);
		add(&all, &nall, &m[i], ALIGN_WIRE_ZMIN);
		char name[64];
		snprintf(name, sizeof name, "%02d-%s%s", i, align_msg_name(m[i].type),
		         i == 11 ? "-deflate" : "");
		/* Control byte: no limit but the hard one; pieces vary with i;
		 * the CRCs are right, but let the target keep them right. */
		put(argv[1], name, 0x80 | ((unsigned)(i << 2) & 0x7c), s, n);
		free(s);
	}
	/* Pieces of 1 byte, of 20 (a header), of 64 K; a 300-byte limit. */
	put(argv[1], "stream-1", 0 << 2, all, nall);
	put(argv[1], "stream-20", 4 << 2, all, nall);
	put(argv[1], "stream-64k", 0x80 | 7 << 2, all, nall);
	put(argv[1], "stream-limit300", 2 | 5 << 2, all, nall);
	put(argv[1], "stream-truncated", 3 << 2, all, nall - 5);
	free(all);
	return 0;
}
