/*
 * Rendering in tiles, as alignd does it: every column of the base image
 * belongs to exactly one PU, a PU's tile holds exactly what
 * align_render_slab() writes there, and tiles sent over the wire assemble
 * into the base image align_renderer makes, bit for bit.  Transfer
 * functions cross the wire as points, and stay the same function.
 */
#include <math.h>
#include "testutil.h"
#include "wire.h"

static align_volume *smooth(size_t nx, size_t ny, size_t nz)
{
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, ALIGN_F32));
	for (size_t z = 0; z < nz; z++)
		for (size_t y = 0; y < ny; y++)
			for (size_t x = 0; x < nx; x++)
				align_volume_set(v, x, y, z,
				                 sin(0.7 * (double)x) * cos(0.5 * (double)y) +
				                         0.3 * (double)z / (double)nz);
	return v;
}

static align_tf *tf_of(void)
{
	static const char text[] = "-1 0 0 0 0\n0 0.2 0.5 1 0.05\n0.5 1 0.6 0.1 0.4\n1.3 1 1 1 0.9\n";
	align_tf *tf;
	AOK(align_tf_parse(text, sizeof text - 1, &tf, NULL));
	return tf;
}

/* Encode and decode one message. */
static void wire(const align_msg *in, unsigned char **buf, align_wire_decoder *d, align_msg *out)
{
	size_t len, used;
	AOK(align_msg_encode(in, 64, buf, &len));
	align_wire_frame f;
	assert_int_equal(align_wire_feed(d, *buf, len, &used, &f), 1);
	AOK(align_msg_decode(&f, out, NULL));
	assert_int_equal(out->wire_len, len);
}

/* One view on p PUs: tiles through the wire against align_render_slab. */
static void check_view(const align_volume *v, const align_tf *tf, const align_render_opts *o,
                       unsigned p, int part, const align_view_angles *view)
{
	align_renderer *r;
	AOK(align_renderer_create(&r, v, p, part, tf, o));
	align_frame *ref;
	size_t w, h;
	AOK(align_frame_default_size(v, &w, &h));
	AOK(align_frame_create(&ref, w, h));
	align_frame_stats fst;
	AOK(align_renderer_frame(r, view, 1, ref, &fst));
	uint64_t samples = 0, skipped = 0;
	const align_dvol *d = align_renderer_dvol(r);
	align_base_geom g;
	AOK(align_base_geometry(v, view, &g));
	align_base *whole, *joined;
	AOK(align_base_create(&whole, &g));
	AOK(align_base_create(&joined, &g));
	/* Poison the joined image: every column must be overwritten. */
	memset(joined->rgba, 0x7f, g.nu * g.nv * 4 * sizeof(float));
	const align_layout *l = align_slab_layout(align_dvol_slab_c(d, 0));
	size_t total = 0;
	align_wire_decoder *dec;
	AOK(align_wire_decoder_create(&dec, ALIGN_WIRE_MAX));
	for (unsigned q = 0; q < p; q++) {
		const align_slab *s = align_dvol_slab_c(d, q);
		AOK(align_render_slab(s, v, tf, o, whole, NULL));
		uint32_t *runs = malloc(2 * g.nu * sizeof *runs);
		size_t nr, nc, nr2;
		int rc0 = align_base_runs(l, q, &g, runs, 0, &nr, &nc);
		assert_int_equal(rc0, nr ? ALIGN_ERANGE : 0);
		AOK(align_base_runs(l, q, &g, runs, g.nu, &nr2, &nc));
		assert_int_equal(nr, nr2);
		total += nc;
		float *tile = malloc((nc ? nc : 1) * g.nv * 4 * sizeof *tile);
		align_render_stats st = {0, 0, 0, 0};
		AOK(align_render_tile(s, v, tf, o, &g, tile, nc, &st));
		samples += st.samples, skipped += st.skipped;
		assert_int_equal(align_render_tile(s, v, tf, o, &g, tile, nc + 1, NULL), ALIGN_EINVAL);
		align_render_report rr = {.index = q, .flags = ALIGN_STAGE_RENDER, .rays = st.rays,
		                          .samples = st.samples, .sent = {1, 2}, .render_us = 77};
		size_t blen;
		AOK(align_wire_tile_size(nr, nc, g.nv, &blen));
		unsigned char *bulk = malloc(blen);
		align_wire_tile_pack(bulk, &rr, runs, nr, tile, nc, g.nv);
		align_msg m = {.type = ALIGN_MSG_TILE, .id = 9}, o2;
		m.u.tile.origin = 0;
		m.u.tile.node = q;
		m.u.tile.nu = (uint32_t)g.nu;
		m.u.tile.nv = (uint32_t)g.nv;
		m.u.tile.nruns = (uint32_t)nr;
		m.u.tile.bulk = bulk;
		m.u.tile.len = blen;
		unsigned char *buf;
		wire(&m, &buf, dec, &o2);
		assert_int_equal(o2.u.tile.ncols, nc);
		align_render_report back;
		if (nr) { /* other columns than the sender's are refused */
			runs[0] ^= 1;
			assert_int_equal(align_wire_tile_unpack(&o2, runs, nr, NULL, joined), ALIGN_EPROTO);
			runs[0] ^= 1;
		}
		AOK(align_wire_tile_unpack(&o2, runs, nr, &back, joined));
		assert_int_equal(back.index, q);
		assert_int_equal(back.samples, st.samples);
		assert_int_equal(back.sent[1], 2);
		assert_int_equal(back.render_us, 77);
		free(buf);
		free(bulk);
		free(tile);
		free(runs);
	}
	assert_int_equal(total, g.nu); /* every column, once */
	/* The renderer's skip tables come from the volume's quads and row
	 * ranges, the tiles' from the slabs' summaries: the same decisions. */
	assert_int_equal(samples, fst.render.samples);
	assert_int_equal(skipped, fst.render.skipped);
	assert_memory_equal(whole->rgba, joined->rgba, g.nu * g.nv * 4 * sizeof(float));
	align_frame *f;
	AOK(align_frame_create(&f, w, h));
	AOK(align_base_fill(joined, o));
	AOK(align_warp(joined, view, 1, f));
	assert_true(align_frame_equal(f, ref));
	align_wire_decoder_destroy(dec);
	align_frame_destroy(f);
	align_frame_destroy(ref);
	align_base_destroy(whole);
	align_base_destroy(joined);
	align_renderer_destroy(r);
}

static void test_tiles_assemble_the_base(void **state)
{
	(void)state;
	align_volume *v = smooth(13, 7, 10);
	align_tf *tf = tf_of();
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	o.nlights = 1;
	o.light[0][0] = 1, o.light[0][1] = 1, o.light[0][2] = -1;
	static const align_view_angles views[] = {
		{0, 0, 0}, {30, 20, 0}, {45, -10, 5}, {100, 35, 0}, {200, 70, 0}, {315, 0, 0},
		{-80, -89, 10},
	};
	for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
		check_view(v, tf, &o, 1, ALIGN_PART_SLAB, &views[i]);
		check_view(v, tf, &o, 3, ALIGN_PART_SLAB, &views[i]);
		check_view(v, tf, &o, 4, ALIGN_PART_CYCLIC, &views[i]);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
	/* u8, a blob the band leaves mostly empty around, every sampling. */
	AOK(align_volume_create(&v, 17, 29, 11, ALIGN_U8));
	for (size_t z = 0; z < 11; z++)
		for (size_t y = 0; y < 29; y++)
			for (size_t x = 0; x < 17; x++) {
				double r2 = (x - 8.0) * (x - 8.0) + (y - 12.0) * (y - 12.0) + (z - 5.0) * (z - 5.0);
				align_volume_set(v, x, y, z, 220 * exp(-r2 / 30));
			}
	static const char band[] = "120 1 0.5 0 0\n140 1 0.5 0 0.6\n170 0 1 1 0.6\n180 0 1 1 0\n";
	AOK(align_tf_parse(band, sizeof band - 1, &tf, NULL));
	for (int sm = 0; sm < 3; sm++) {
		o.sampling = sm;
		o.samples = 1 + (unsigned)sm % 2;
		for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
			check_view(v, tf, &o, 1, ALIGN_PART_SLAB, &views[i]);
			check_view(v, tf, &o, 3, ALIGN_PART_CYCLIC, &views[i]);
		}
	}
	/* Strided previews: the same on a ring of tiles (filled at the entry). */
	for (unsigned k = 2; k <= 3; k++) {
		o.stride = k;
		for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
			check_view(v, tf, &o, 1, ALIGN_PART_SLAB, &views[i]);
			check_view(v, tf, &o, 4, ALIGN_PART_CYCLIC, &views[i]);
		}
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A strided base: the cast columns are the full render's, bit for bit; the
 * others are filled from them; k times fewer rays. */
static void test_stride_preview(void **state)
{
	(void)state;
	align_volume *v = smooth(13, 7, 10);
	align_tf *tf = tf_of();
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_BILINEAR;
	align_view_angles view = {30, 20, 0};
	align_renderer *r;
	AOK(align_renderer_create(&r, v, 2, ALIGN_PART_SLAB, tf, &o));
	align_frame *f;
	AOK(align_frame_create(&f, 20, 20));
	AOK(align_renderer_frame(r, &view, 1, f, NULL));
	align_base_geom g;
	AOK(align_base_geometry(v, &view, &g));
	align_base *full, *pre;
	AOK(align_base_create(&full, &g));
	AOK(align_base_create(&pre, &g));
	const align_dvol *d = align_renderer_dvol(r);
	align_render_stats s1 = {0, 0, 0, 0}, s2 = {0, 0, 0, 0};
	for (unsigned q = 0; q < 2; q++)
		AOK(align_render_slab(align_dvol_slab_c(d, q), v, tf, &o, full, &s1));
	o.stride = 2;
	for (unsigned q = 0; q < 2; q++)
		AOK(align_render_slab(align_dvol_slab_c(d, q), v, tf, &o, pre, &s2));
	assert_true(s2.rays * 2 <= s1.rays + g.nv && s2.rays * 2 + 2 * g.nv >= s1.rays);
	AOK(align_base_fill(pre, &o));
	size_t nv = g.nv, cast = 0;
	for (size_t a = 0; a < g.nu; a++) {
		const float *c = pre->rgba + 4 * a * nv;
		if ((g.u0 + (int64_t)a) % 2 == 0) {
			assert_memory_equal(c, full->rgba + 4 * a * nv, 4 * nv * sizeof *c);
			cast++;
			continue;
		}
		for (size_t i = 0; i < 4 * nv; i++) {
			float lo = a ? c[i - 4 * nv] : 0, hi = a + 1 < g.nu ? c[i + 4 * nv] : 0;
			assert_true(c[i] == 0.5f * lo + 0.5f * hi);
		}
	}
	assert_true(cast >= g.nu / 2);
	/* Filling again changes nothing; bad strides are refused. */
	float *copy = malloc(g.nu * nv * 4 * sizeof *copy);
	memcpy(copy, pre->rgba, g.nu * nv * 4 * sizeof *copy);
	AOK(align_base_fill(pre, &o));
	assert_memory_equal(copy, pre->rgba, g.nu * nv * 4 * sizeof *copy);
	o.stride = ALIGN_MAX_STRIDE + 1;
	assert_int_equal(align_base_fill(pre, &o), ALIGN_ERANGE);
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	assert_int_equal(align_base_fill(NULL, &o), ALIGN_EINVAL);
	free(copy);
	align_base_destroy(full);
	align_base_destroy(pre);
	align_frame_destroy(f);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A transfer function through RENDER settings is the same function. */
static void test_render_settings_roundtrip(void **state)
{
	(void)state;
	align_tf *tf = tf_of(), *back;
	unsigned char pts[4 * ALIGN_WIRE_TF_POINT];
	assert_int_equal(align_tf_points(tf), 4);
	align_wire_tf_put(pts, tf);
	align_msg m = {.type = ALIGN_MSG_RENDER, .id = 3}, o;
	m.u.render.op = ALIGN_RENDER_RING;
	m.u.render.origin = 2;
	m.u.render.view = (align_view_angles){33.25, -20, 7};
	m.u.render.w = 40;
	m.u.render.h = 30;
	m.u.render.zoom = 1.5;
	align_render_opts_default(&m.u.render.opts);
	m.u.render.opts.nlights = 2;
	m.u.render.opts.light[1][2] = -1;
	m.u.render.opts.light[0][0] = 0.1;
	m.u.render.opts.stride = 3;
	m.u.render.points = 4;
	m.u.render.tf = pts;
	align_wire_decoder *dec;
	AOK(align_wire_decoder_create(&dec, 1 << 20));
	unsigned char *buf;
	wire(&m, &buf, dec, &o);
	assert_int_equal(o.u.render.op, ALIGN_RENDER_RING);
	assert_int_equal(o.u.render.origin, 2);
	assert_memory_equal(&o.u.render.view, &m.u.render.view, sizeof o.u.render.view);
	assert_memory_equal(&o.u.render.opts, &m.u.render.opts, sizeof o.u.render.opts);
	assert_true(o.u.render.zoom == 1.5 && o.u.render.w == 40 && o.u.render.h == 30);
	AOK(align_wire_tf_get(&o, &back, NULL));
	for (size_t i = 0; i < 4; i++) {
		double a, b;
		float ca[4], cb[4];
		AOK(align_tf_point(tf, i, &a, ca));
		AOK(align_tf_point(back, i, &b, cb));
		assert_true(a == b);
		assert_memory_equal(ca, cb, sizeof ca);
	}
	assert_true(align_tf_max_alpha(tf) == align_tf_max_alpha(back));
	assert_int_equal(o.u.render.pixels, ALIGN_WIRE_PX_FLOAT);
	free(buf);
	align_tf_destroy(back);
	/* The pixels wanted, and the background only where it is used. */
	m.u.render.pixels = ALIGN_WIRE_PX_SRGB8;
	m.u.render.background[0] = 0.25, m.u.render.background[2] = 1;
	wire(&m, &buf, dec, &o);
	assert_true(o.u.render.pixels == ALIGN_WIRE_PX_SRGB8 && o.u.render.background[0] == 0.25 &&
	            o.u.render.background[1] == 0 && o.u.render.background[2] == 1);
	free(buf);
	m.u.render.pixels = ALIGN_WIRE_PX_HALF;
	wire(&m, &buf, dec, &o);
	assert_true(o.u.render.pixels == ALIGN_WIRE_PX_HALF && o.u.render.background[0] == 0 &&
	            o.u.render.background[2] == 0);
	free(buf);
	size_t blen, at = ALIGN_WIRE_HEADER + ALIGN_WIRE_RENDER_SETTINGS - 28;
	m.u.render.pixels = ALIGN_WIRE_PX_SRGB8;
	AOK(align_msg_encode(&m, 0, &buf, &blen));
	align_wire_frame sf = {ALIGN_MSG_RENDER, 0, 0, buf + ALIGN_WIRE_HEADER, blen - ALIGN_WIRE_HEADER, 0};
	AOK(align_msg_decode(&sf, &o, NULL));
	buf[at + 3] = 4; /* no such format */
	assert_int_equal(align_msg_decode(&sf, &o, NULL), ALIGN_EFORMAT);
	buf[at + 3] = ALIGN_WIRE_PX_SRGB8A; /* a background it does not use */
	assert_int_equal(align_msg_decode(&sf, &o, NULL), ALIGN_EFORMAT);
	buf[at + 3] = ALIGN_WIRE_PX_SRGB8;
	buf[at + 4 + 8 + 8] = 0x3f, buf[at + 4 + 8 + 8 + 1] = 0xf1; /* blue 1.06 */
	assert_int_equal(align_msg_decode(&sf, &o, NULL), ALIGN_EFORMAT);
	free(buf);
	m.u.render.pixels = ALIGN_WIRE_PX_FLOAT;
	/* A bad point is named. */
	align_error e = {0, ""};
	double vals[2] = {1, 0};
	float c[2][4] = {{0, 0, 0, 0}, {1, 1, 1, 1}};
	assert_int_equal(align_tf_from_points(&back, 2, vals, (const float(*)[4])c, &e), ALIGN_EFORMAT);
	assert_non_null(strstr(e.msg, "point 2"));
	c[0][1] = 2;
	vals[1] = 2;
	assert_int_equal(align_tf_from_points(&back, 2, vals, (const float(*)[4])c, &e), ALIGN_ERANGE);
	assert_int_equal(align_tf_from_points(&back, 0, vals, (const float(*)[4])c, &e), ALIGN_EFORMAT);
	/* A view alone, and views that are not. */
	align_msg vm = {.type = ALIGN_MSG_RENDER};
	vm.u.render.op = ALIGN_RENDER_VIEW;
	vm.u.render.view.pitch = 90;
	wire(&vm, &buf, dec, &o);
	free(buf);
	unsigned char raw[ALIGN_WIRE_RENDER_SETTINGS] = {0};
	raw[3] = ALIGN_RENDER_VIEW;
	align_wire_frame f = {ALIGN_MSG_RENDER, 0, 0, raw, ALIGN_WIRE_RENDER_VIEW + 1, 0};
	assert_int_equal(align_msg_decode(&f, &o, NULL), ALIGN_EFORMAT);
	raw[3] = ALIGN_RENDER_SETUP; /* zero settings: samples 0, zoom 0, no points */
	f.len = ALIGN_WIRE_RENDER_SETTINGS;
	assert_int_equal(align_msg_decode(&f, &o, NULL), ALIGN_EFORMAT);
	align_wire_decoder_destroy(dec);
	align_tf_destroy(tf);
}

/* FRAME: records and pixels, every bit; lengths checked. */
static void test_frame_roundtrip(void **state)
{
	(void)state;
	enum { W = 5, H = 3 };
	float px[W * H * 4];
	for (int i = 0; i < W * H * 4; i++)
		px[i] = (float)i / 7.0f - 1.0f;
	px[3] = -0.0f;
	unsigned char bulk[2 * ALIGN_WIRE_RREC + W * H * 16];
	align_render_report r = {.index = 1, .flags = 3, .rounds = 4, .tile = {5, 6},
	                         .terminated = 1ull << 50};
	align_wire_rrecord_put(bulk, &r);
	r.index = 0;
	align_wire_rrecord_put(bulk + ALIGN_WIRE_RREC, &r);
	align_wire_floats_put(bulk + 2 * ALIGN_WIRE_RREC, px, W * H * 4);
	align_msg m = {.type = ALIGN_MSG_FRAME, .id = 12}, o;
	m.u.frame.w = W;
	m.u.frame.h = H;
	m.u.frame.stages = ALIGN_STAGE_RENDER | ALIGN_STAGE_WARP;
	m.u.frame.count = 2;
	m.u.frame.warp_us = 99;
	m.u.frame.bulk = bulk;
	m.u.frame.len = sizeof bulk;
	align_wire_decoder *dec;
	AOK(align_wire_decoder_create(&dec, 1 << 20));
	unsigned char *buf;
	wire(&m, &buf, dec, &o);
	assert_int_equal(o.u.frame.count, 2);
	assert_int_equal(o.u.frame.warp_us, 99);
	align_render_report b;
	align_wire_rrecord_get(o.u.frame.bulk, &b);
	assert_int_equal(b.index, 1);
	assert_int_equal(b.tile[1], 6);
	assert_int_equal(b.terminated, 1ull << 50);
	float back[W * H * 4];
	align_wire_floats_get(o.u.frame.bulk + 2 * ALIGN_WIRE_RREC, back, W * H * 4);
	assert_memory_equal(back, px, sizeof px);
	free(buf);
	align_wire_frame f = {ALIGN_MSG_FRAME, 0, 0, bulk, 24 + W * H * 16, 0};
	assert_int_equal(align_msg_decode(&f, &o, NULL), ALIGN_EFORMAT); /* zero size */
	align_wire_decoder_destroy(dec);
}

/* FRAME pixels in each format: exactly the bytes the client's output
 * would make of the float frame (align_frame_srgb8 for 8 bits, halves read
 * back exactly), floats bit for bit; a frame a format cannot hold is
 * refused, for the entry to send floats instead; render settings carry the
 * format and the background, zero unless it is used. */
static void test_frame_pixels(void **state)
{
	(void)state;
	enum { W = 7, H = 5 };
	align_frame *f, *back;
	AOK(align_frame_create(&f, W, H));
	AOK(align_frame_create(&back, W, H));
	for (int i = 0; i < W * H; i++) {
		float a = (float)(i % 11) / 10.0f;
		for (int k = 0; k < 3; k++)
			f->rgba[4 * i + k] = a * (float)((i * 7 + k * 3) % 13) / 12.0f;
		f->rgba[4 * i + 3] = a;
	}
	f->rgba[5] = 1.0f / 3.0f + 1e-7f; /* not a half: rounds */
	const float bg[3] = {0.2f, 0.3f, 0.4f};
	unsigned char want[W * H * 4], bulk[ALIGN_WIRE_RREC + W * H * 16];
	align_wire_decoder *dec;
	AOK(align_wire_decoder_create(&dec, 1 << 20));
	for (unsigned px = ALIGN_WIRE_PX_FLOAT; px <= ALIGN_WIRE_PX_MAX; px++) {
		size_t n = align_wire_px_bytes(px);
		static const size_t bytes[] = {16, 8, 4, 3};
		assert_int_equal(n, bytes[px]);
		align_render_report r = {.index = 0};
		align_wire_rrecord_put(bulk, &r);
		AOK(align_wire_px_put(bulk + ALIGN_WIRE_RREC, f, px, bg, NULL));
		align_msg m = {.type = ALIGN_MSG_FRAME, .id = 3}, o;
		m.u.frame.w = W;
		m.u.frame.h = H;
		m.u.frame.count = 1;
		m.u.frame.pixels = px;
		m.u.frame.bulk = bulk;
		m.u.frame.len = ALIGN_WIRE_RREC + W * H * n;
		unsigned char *buf;
		wire(&m, &buf, dec, &o);
		assert_int_equal(o.u.frame.pixels, px);
		if (px >= ALIGN_WIRE_PX_SRGB8A) {
			int ch = px == ALIGN_WIRE_PX_SRGB8A ? 4 : 3;
			AOK(align_frame_srgb8(f, ch, ch == 3 ? bg : NULL, want, NULL));
			assert_memory_equal(align_wire_frame_px(&o), want, (size_t)W * H * ch);
			assert_int_equal(align_wire_px_get(&o, back), ALIGN_EINVAL);
		} else {
			AOK(align_wire_px_get(&o, back));
			for (int i = 0; i < W * H * 4; i++) {
				float d = fabsf(back->rgba[i] - f->rgba[i]);
				/* halves: within half an ulp of 2^-11 relative */
				assert_true(px == ALIGN_WIRE_PX_FLOAT ? d == 0 : d <= fabsf(f->rgba[i]) * 0x1p-11f);
			}
			if (px == ALIGN_WIRE_PX_HALF)
				assert_true(back->rgba[5] != f->rgba[5]);
		}
		free(buf);
		/* One byte short of its pixels, or another format: refused. */
		size_t len;
		AOK(align_msg_encode(&m, 0, &buf, &len));
		align_wire_frame fr = {ALIGN_MSG_FRAME, 0, 0, buf + ALIGN_WIRE_HEADER,
		                       len - ALIGN_WIRE_HEADER - 1, 0};
		assert_int_equal(align_msg_decode(&fr, &o, NULL), ALIGN_EFORMAT);
		fr.len++;
		AOK(align_msg_decode(&fr, &o, NULL));
		buf[ALIGN_WIRE_HEADER + 27] = (unsigned char)(px == 0 ? 1 : 0); /* pixels' low byte */
		assert_int_equal(align_msg_decode(&fr, &o, NULL), ALIGN_EFORMAT);
		buf[ALIGN_WIRE_HEADER + 27] = 4;
		assert_int_equal(align_msg_decode(&fr, &o, NULL), ALIGN_EFORMAT);
		free(buf);
	}
	/* Beyond the largest half, or not finite: not in halves (nor 8 bits). */
	f->rgba[2] = 70000.0f;
	assert_int_equal(align_wire_px_put(bulk, f, ALIGN_WIRE_PX_HALF, NULL, NULL), ALIGN_ERANGE);
	AOK(align_wire_px_put(bulk, f, ALIGN_WIRE_PX_SRGB8A, NULL, NULL)); /* clamped, as PNG does */
	f->rgba[2] = NAN;
	assert_int_equal(align_wire_px_put(bulk, f, ALIGN_WIRE_PX_SRGB8, bg, NULL), ALIGN_ERANGE);
	assert_int_equal(align_wire_px_put(bulk, f, 9, NULL, NULL), ALIGN_EINVAL);
	align_frame_destroy(f);
	align_frame_destroy(back);
	align_wire_decoder_destroy(dec);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tiles_assemble_the_base),
		cmocka_unit_test(test_stride_preview),
		cmocka_unit_test(test_render_settings_roundtrip),
		cmocka_unit_test(test_frame_roundtrip),
		cmocka_unit_test(test_frame_pixels),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
