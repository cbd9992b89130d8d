/* Reading OpenEXR frames: errors, damaged files, files from other writers. */
#include "frameutil.h"

static void test_exr_read_errors(void **state)
{
	(void)state;
	align_frame *g = (align_frame *)&g;
	align_error err = {0, ""};
	assert_int_equal(align_frame_read_exr(tpath("missing.exr"), &g, &err),
	                 ALIGN_EIO);
	expect_in(err.msg, "missing.exr");
	assert_int_equal(align_frame_read_exr(dir, &g, &err), ALIGN_EIO);
	spill(tpath("text.exr"), (const unsigned char *)"hello, world\n", 13);
	assert_int_equal(align_frame_read_exr(tpath("text.exr"), &g, &err),
	                 ALIGN_EFORMAT);
	expect_in(err.msg, "not a readable OpenEXR file");

	/* Every cut of a valid file fails cleanly. */
	align_frame *f = random_frame(40, 40, 11);
	AOK(align_frame_write_exr(f, tpath("whole.exr"), 0, NULL));
	size_t len;
	unsigned char *b = slurp(tpath("whole.exr"), &len);
	const size_t cuts[] = {0, 3, 4, 8, 100, 300, len / 2, len - 100, len - 1};
	for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
		spill(tpath("cut.exr"), b, cuts[i]);
		int rc = align_frame_read_exr(tpath("cut.exr"), &g, &err);
		if (rc >= 0)
			fail_msg("cut at %zu of %zu bytes was accepted", cuts[i], len);
		/* Cut in its pixels, the file is an EXR that ends early (in its
		 * header it may read as a size past the end: frame.h). */
		if (cuts[i] >= len / 2 && rc != ALIGN_ETRUNCATED)
			fail_msg("cut at %zu of %zu bytes: %s, %s", cuts[i], len, align_err_name(rc),
			         err.msg);
		assert_true(rc == ALIGN_ETRUNCATED || rc == ALIGN_EFORMAT);
		assert_ptr_equal(g, (align_frame *)&g);
	}
	/* A whole file with a damaged header is no truncated one: a small
	 * file, whose header OpenEXR reads past the end of. */
	align_frame *small = random_frame(4, 4, 12);
	AOK(align_frame_write_exr(small, tpath("small.exr"), 0, NULL));
	free(b);
	b = slurp(tpath("small.exr"), &len);
	size_t bad = 0;
	for (size_t at = 8; at < 120 && at < len; at++) {
		unsigned char keep = b[at];
		b[at] ^= 0x5a;
		spill(tpath("flip.exr"), b, len);
		b[at] = keep;
		int rc = align_frame_read_exr(tpath("flip.exr"), &g, &err);
		if (rc == 0)
			align_frame_destroy(g), g = (align_frame *)&g;
		bad += rc == ALIGN_ETRUNCATED && !strstr(err.msg, "End of file");
	}
	assert_int_equal(bad, 0);
	align_frame_destroy(small);
	free(b);
	align_frame_destroy(f);
}

/* Damaged files: an answer, never a crash or a bad access (run under
 * ASan by make check). */
static void test_exr_read_fuzz(void **state)
{
	(void)state;
	align_frame *f = random_frame(23, 35, 12);
	for (size_t i = 0; i < 23 * 35 * 4; i++)
		f->rgba[i] = fmodf(f->rgba[i], 60000);  /* half-safe */
	AOK(align_frame_write_exr(f, tpath("good.exr"), 1, NULL));
	size_t len;
	unsigned char *b = slurp(tpath("good.exr"), &len);
	unsigned char *m = malloc(len);
	assert_non_null(m);
	uint64_t seed = 99;
	int ok = 0, bad = 0;
	for (int t = 0; t < 400; t++) {
		memcpy(m, b, len);
		int flips = 1 + (int)(tu_rand(&seed) % 4);
		for (int k = 0; k < flips; k++)
			m[tu_rand(&seed) % len] ^= (unsigned char)(1 + tu_rand(&seed) % 255);
		spill(tpath("fuzz.exr"), m, len);
		align_frame *g = NULL;
		int rc = align_frame_read_exr(tpath("fuzz.exr"), &g, NULL);
		if (rc == 0) {
			assert_true(g->w >= 1 && g->w <= ALIGN_FRAME_MAX_SIDE);
			assert_true(g->h >= 1 && g->h <= ALIGN_FRAME_MAX_SIDE);
			align_frame_destroy(g);
			ok++;
		} else {
			assert_true(rc < 0);
			assert_null(g);
			bad++;
		}
	}
	assert_true(bad > 0);
	(void)ok;
	free(m);
	free(b);
	align_frame_destroy(f);
}

/* ---- a file from another writer: uncompressed, B G R HALF plus a FLOAT
 * Z, no A, data window not at the origin -- built byte by byte */

struct buf {
	unsigned char b[1024];
	size_t n;
};

static void put(struct buf *b, const void *d, size_t n)
{
	assert_true(b->n + n <= sizeof b->b);
	memcpy(b->b + b->n, d, n);
	b->n += n;
}

static void put32(struct buf *b, uint32_t v)
{
	unsigned char x[4] = {(unsigned char)v, (unsigned char)(v >> 8),
	                      (unsigned char)(v >> 16), (unsigned char)(v >> 24)};
	put(b, x, 4);
}

static void putf(struct buf *b, float f)
{
	uint32_t u;
	memcpy(&u, &f, 4);
	put32(b, u);
}

static void attr(struct buf *b, const char *name, const char *type,
                 const struct buf *v)
{
	put(b, name, strlen(name) + 1);
	put(b, type, strlen(type) + 1);
	put32(b, (uint32_t)v->n);
	put(b, v->b, v->n);
}

static const uint16_t hv[8] = {0x3C00, 0x3800, 0x3400, 0x4000,
                               0xBC00, 0x0001, 0x7BFF, 0x0000};
static const float hf[8] = {1, 0.5f, 0.25f, 2, -1, 0x1p-24f, 65504, 0};

/* 3 x 2 pixels at (10, 20); r_type: 1 HALF, 0 UINT, -1 no R channel. */
static void build_foreign(const char *path, int r_type)
{
	static struct buf b, v;
	const char *names = "BGRZ";
	b.n = 0;
	put32(&b, 20000630);  /* magic */
	put32(&b, 2);         /* version 2, single-part scanline */
	v.n = 0;
	for (int c = 0; c < 4; c++) {
		if (names[c] == 'R' && r_type < 0)
			continue;
		char nm[2] = {names[c], 0};
		put(&v, nm, 2);
		put32(&v, names[c] == 'Z' ? 2 : names[c] == 'R' ? (uint32_t)r_type : 1);
		put32(&v, 0);  /* pLinear + reserved */
		put32(&v, 1);
		put32(&v, 1);
	}
	put(&v, "", 1);
	attr(&b, "channels", "chlist", &v);
	v.n = 0;
	put(&v, "", 1);  /* NO_COMPRESSION */
	attr(&b, "compression", "compression", &v);
	v.n = 0;
	put32(&v, 10), put32(&v, 20), put32(&v, 12), put32(&v, 21);
	attr(&b, "dataWindow", "box2i", &v);
	attr(&b, "displayWindow", "box2i", &v);
	v.n = 0;
	put(&v, "", 1);  /* INCREASING_Y */
	attr(&b, "lineOrder", "lineOrder", &v);
	v.n = 0;
	putf(&v, 1);
	attr(&b, "pixelAspectRatio", "float", &v);
	attr(&b, "screenWindowWidth", "float", &v);
	v.n = 0;
	putf(&v, 0), putf(&v, 0);
	attr(&b, "screenWindowCenter", "v2f", &v);
	put(&b, "", 1);

	/* One scanline per chunk when uncompressed. */
	size_t nhalf = 2 + (r_type == 1), nfour = 1 + (r_type == 0);
	size_t line = nhalf * 3 * 2 + nfour * 3 * 4;
	uint64_t off0 = b.n + 16, off1 = off0 + 8 + line;
	put32(&b, (uint32_t)off0), put32(&b, (uint32_t)(off0 >> 32));
	put32(&b, (uint32_t)off1), put32(&b, (uint32_t)(off1 >> 32));
	for (int y = 0; y < 2; y++) {
		put32(&b, (uint32_t)(20 + y));
		put32(&b, (uint32_t)line);
		for (int c = 0; c < 4; c++) {
			if (names[c] == 'R' && r_type < 0)
				continue;
			for (int x = 0; x < 3; x++) {
				int p = y * 3 + x;
				if (names[c] == 'Z') {
					putf(&b, 1000.0f + (float)p);
				} else {
					uint16_t h = hv[(p + c) % 8];
					unsigned char two[2] = {(unsigned char)h,
					                        (unsigned char)(h >> 8)};
					if (names[c] == 'R' && r_type == 0) {
						put32(&b, (uint32_t)p);
						continue;
					}
					put(&b, two, 2);
				}
			}
		}
	}
	spill(path, b.b, b.n);
}

static void test_exr_read_foreign(void **state)
{
	(void)state;
	const char *p = tpath("foreign.exr");
	build_foreign(p, 1);
	exrheader(p);  /* our hand-made file must be valid EXR */
	align_frame *g = NULL;
	align_error err = {0, ""};
	AOK(align_frame_read_exr(p, &g, &err));
	assert_int_equal(g->w, 3);
	assert_int_equal(g->h, 2);
	for (int p_ = 0; p_ < 6; p_++) {
		const float *px = g->rgba + 4 * p_;
		/* File order B, G, R is c = 0, 1, 2. */
		assert_true(px[2] == hf[(p_ + 0) % 8]);
		assert_true(px[1] == hf[(p_ + 1) % 8]);
		assert_true(px[0] == hf[(p_ + 2) % 8]);
		assert_true(px[3] == 1);  /* no A: opaque */
	}
	align_frame_destroy(g);

	g = (align_frame *)&g;
	build_foreign(p, 0);
	assert_int_equal(align_frame_read_exr(p, &g, &err), ALIGN_EUNSUPPORTED);
	expect_in(err.msg, "channel R is not HALF or FLOAT");
	build_foreign(p, -1);
	assert_int_equal(align_frame_read_exr(p, &g, &err), ALIGN_EUNSUPPORTED);
	expect_in(err.msg, "no R channel");
	assert_ptr_equal(g, (align_frame *)&g);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_exr_read_errors),
		cmocka_unit_test(test_exr_read_fuzz),
		cmocka_unit_test(test_exr_read_foreign),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
