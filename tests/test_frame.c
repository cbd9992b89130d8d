/* Frames: creation, OpenEXR round trips, exrheader, write failures, the
 * sRGB encoding, PPM. */
#include <float.h>
#include "frameutil.h"

static void test_frame_create(void **state)
{
	(void)state;
	align_frame *f = make(3, 2);
	assert_int_equal(f->w, 3);
	assert_int_equal(f->h, 2);
	for (size_t i = 0; i < 3 * 2 * 4; i++)
		assert_true(f->rgba[i] == 0 && !signbit(f->rgba[i]));
	align_frame_destroy(f);
	align_frame_destroy(NULL);

	align_frame *g = (align_frame *)&g;
	assert_int_equal(align_frame_create(&g, 0, 5), ALIGN_EDIMS);
	assert_int_equal(align_frame_create(&g, 5, 0), ALIGN_EDIMS);
	assert_int_equal(align_frame_create(&g, ALIGN_FRAME_MAX_SIDE + 1, 1),
	                 ALIGN_EDIMS);
	assert_int_equal(align_frame_create(&g, 1, ALIGN_FRAME_MAX_SIDE + 1),
	                 ALIGN_EDIMS);
	assert_ptr_equal(g, (align_frame *)&g);
	assert_int_equal(align_frame_create(NULL, 1, 1), ALIGN_EINVAL);
	f = make(ALIGN_FRAME_MAX_SIDE, 1);
	align_frame_destroy(f);
}

static void test_frame_equal(void **state)
{
	(void)state;
	align_frame *a = random_frame(4, 3, 1), *b = random_frame(4, 3, 1);
	assert_int_equal(align_frame_equal(a, b), 1);
	b->rgba[17] = nextafterf(b->rgba[17], INFINITY);
	assert_int_equal(align_frame_equal(a, b), 0);
	align_frame *c = random_frame(3, 4, 1);
	assert_int_equal(align_frame_equal(a, c), 0);
	assert_int_equal(align_frame_equal(a, NULL), 0);
	assert_int_equal(align_frame_equal(NULL, NULL), 0);
	align_frame *z0 = make(1, 1), *z1 = make(1, 1);
	z1->rgba[0] = -0.0f;  /* equal as numbers, not as bits */
	assert_int_equal(align_frame_equal(z0, z1), 0);
	align_frame_destroy(a);
	align_frame_destroy(b);
	align_frame_destroy(c);
	align_frame_destroy(z0);
	align_frame_destroy(z1);
}

static void roundtrip_float(size_t w, size_t h, uint64_t seed)
{
	align_frame *f = random_frame(w, h, seed), *g = NULL;
	align_error err = {0, ""};
	const char *p = tpath("float.exr");
	if (align_frame_write_exr(f, p, 0, &err) != 0)
		fail_msg("write %zux%zu: %s", w, h, err.msg);
	if (align_frame_read_exr(p, &g, &err) != 0)
		fail_msg("read %zux%zu: %s", w, h, err.msg);
	assert_int_equal(g->w, w);
	assert_int_equal(g->h, h);
	assert_int_equal(align_frame_equal(f, g), 1);
	align_frame_destroy(f);
	align_frame_destroy(g);
}

static void test_exr_float_roundtrip(void **state)
{
	(void)state;
	roundtrip_float(37, 21, 7);  /* two ZIP blocks, the last partial */
	roundtrip_float(1, 1, 8);
	roundtrip_float(3, 48, 9);   /* exactly three blocks */
	roundtrip_float(200, 1, 10);
	assert_int_equal(temp_files(dir), 0);
}

static void test_exr_half_roundtrip(void **state)
{
	(void)state;
	/* Exactly representable in half: must come back exactly. */
	static const float exact[] = {0, 1, 0.5f, 0.25f, 0.75f, 2, -1, 65504,
	                              -65504, 0x1p-24f, 0x1p-14f, 1.0f / 1024,
	                              1 + 1.0f / 1024, 3.140625f, -0.0f};
	const size_t ne = sizeof exact / sizeof exact[0];
	align_frame *f = make(ne, 3), *g = NULL;
	uint64_t seed = 42;
	for (size_t i = 0; i < ne * 4; i++)
		f->rgba[i] = exact[(i * 7) % ne];
	/* Rows 1-2: arbitrary values, within half's precision. */
	for (size_t i = ne * 4; i < ne * 3 * 4; i++)
		f->rgba[i] = (float)(tu_unit(&seed) * 8 - 4);
	align_error err = {0, ""};
	const char *p = tpath("half.exr");
	AOK(align_frame_write_exr(f, p, 1, &err));
	AOK(align_frame_read_exr(p, &g, &err));
	assert_int_equal(g->w, ne);
	assert_int_equal(g->h, 3);
	for (size_t i = 0; i < ne * 4; i++)
		if (memcmp(&f->rgba[i], &g->rgba[i], sizeof(float)) != 0)
			fail_msg("value %zu: %a came back as %a", i,
			         (double)f->rgba[i], (double)g->rgba[i]);
	for (size_t i = ne * 4; i < ne * 3 * 4; i++) {
		double a = f->rgba[i], b = g->rgba[i];
		/* Round to nearest: half an ulp, 2^-11 relative (normal), or
		 * 2^-25 absolute (subnormal). */
		if (fabs(a - b) > fmax(fabs(a) * 0x1p-11, 0x1p-25))
			fail_msg("value %zu: %.9g came back as %.9g", i, a, b);
	}
	align_frame_destroy(f);
	align_frame_destroy(g);
}

/* The half nearest to x, ties to the even one, by arithmetic in double
 * (exact here): x in units of its half's quantum, rounded by nearbyint()
 * (to nearest even in the default mode). */
static float ref_half(float x)
{
	int e = x == 0 ? -14 : ilogb(x);
	double q = ldexp(1, (e < -14 ? -14 : e) - 10);
	return (float)(nearbyint((double)x / q) * q);
}

/* --half rounds as IEEE 754 says, on every value where it matters: each
 * half, its neighbours, the midpoints between halves and the floats next
 * to them, subnormals included, both signs. */
static void test_exr_half_rounding(void **state)
{
	(void)state;
	size_t n = 0, cap = 0x7c00 * 12;
	float *v = malloc(cap * sizeof *v);
	assert_non_null(v);
	for (unsigned h = 0; h < 0x7bff; h++) {
		float a = h < 1024 ? (float)h * 0x1p-24f : ldexpf((float)(1024 | (h & 1023)), (int)(h >> 10) - 25);
		float b = h + 1 < 1024 ? (float)(h + 1) * 0x1p-24f
		                       : ldexpf((float)(1024 | ((h + 1) & 1023)), (int)((h + 1) >> 10) - 25);
		float mid = (float)(((double)a + b) / 2);
		float c[6] = {a, nextafterf(a, 1e9f), nextafterf(a, 0), mid, nextafterf(mid, 0),
		              nextafterf(mid, 1e9f)};
		for (int k = 0; k < 6; k++)
			v[n++] = c[k], v[n++] = -c[k];
	}
	size_t w = 1024, hh = (n / 4 + w - 1) / w;
	align_frame *f = make(w, hh), *g = NULL;
	memcpy(f->rgba, v, n * sizeof *v);
	align_error err = {0, ""};
	const char *p = tpath("halfround.exr");
	AOK(align_frame_write_exr_as(f, p, 1, ALIGN_EXR_NONE, &err));
	AOK(align_frame_read_exr(p, &g, &err));
	for (size_t i = 0; i < n; i++) {
		float want = ref_half(v[i]);
		if (memcmp(&want, &g->rgba[i], sizeof want) != 0)
			fail_msg("%a became the half %a, not %a", (double)v[i], (double)g->rgba[i],
			         (double)want);
	}
	free(v);
	align_frame_destroy(f);
	align_frame_destroy(g);
}

/* Run exrheader on p; return its output (static) or fail. */
static void test_exr_exrheader(void **state)
{
	(void)state;
	align_frame *f = random_frame(19, 33, 3);
	for (size_t i = 0; i < 19 * 33 * 4; i++)
		f->rgba[i] = fmodf(fabsf(f->rgba[i]), 1);  /* half-safe */
	for (int half = 0; half <= 1; half++) {
		const char *p = tpath(half ? "hdr-half.exr" : "hdr-float.exr");
		AOK(align_frame_write_exr(f, p, half, NULL));
		const char *out = exrheader(p);
		const char *type = half ? "16-bit floating-point" :
		                          "32-bit floating-point";
		char line[64];
		for (const char *c = "ABGR"; *c; c++) {
			snprintf(line, sizeof line, "%c, %s, sampling 1 1", *c, type);
			expect_in(out, line);
		}
		expect_in(out, "compression (type compression): zip, "
		               "multi-scanline blocks");
		expect_in(out, "dataWindow (type box2i): (0 0) - (18 32)");
		expect_in(out, "displayWindow (type box2i): (0 0) - (18 32)");
		expect_in(out, "lineOrder (type lineOrder): increasing y");
	}
	align_frame_destroy(f);
}

static void test_exr_unwritable(void **state)
{
	(void)state;
	align_frame *f = random_frame(4, 4, 5);
	align_error err = {0, ""};
	char p[300];

	/* A directory that does not exist. */
	snprintf(p, sizeof p, "%s/no/such/dir/x.exr", dir);
	assert_int_equal(align_frame_write_exr(f, p, 0, &err), ALIGN_EIO);
	assert_int_equal(err.code, ALIGN_EIO);
	expect_in(err.msg, p);
	expect_in(err.msg, "No such file or directory");

	/* A parent that is a regular file (root may write anywhere, so
	 * permissions would not make a reliable test). */
	snprintf(p, sizeof p, "%s/plain", dir);
	FILE *fp = fopen(p, "w");
	assert_non_null(fp);
	fclose(fp);
	snprintf(p, sizeof p, "%s/plain/x.exr", dir);
	assert_int_equal(align_frame_write_exr(f, p, 0, &err), ALIGN_EIO);
	expect_in(err.msg, "Not a directory");

	/* The target is a directory: the whole temporary file is written,
	 * then the rename fails; the temporary file must go. */
	snprintf(p, sizeof p, "%s/isdir", dir);
	assert_int_equal(mkdir(p, 0755), 0);
	assert_int_equal(align_frame_write_exr(f, p, 0, &err), ALIGN_EIO);
	expect_in(err.msg, "rename");
	assert_int_equal(temp_files(dir), 0);
	assert_int_equal(rmdir(p), 0);

	/* Replacing an existing file works and leaves nothing behind. */
	snprintf(p, sizeof p, "%s/replace.exr", dir);
	fp = fopen(p, "w");
	assert_non_null(fp);
	fputs("old", fp);
	fclose(fp);
	AOK(align_frame_write_exr(f, p, 0, &err));
	align_frame *g = NULL;
	AOK(align_frame_read_exr(p, &g, &err));
	assert_int_equal(align_frame_equal(f, g), 1);
	assert_int_equal(temp_files(dir), 0);
	align_frame_destroy(g);
	align_frame_destroy(f);
}

static void test_exr_nonfinite(void **state)
{
	(void)state;
	align_frame *f = make(5, 4);
	align_error err = {0, ""};
	const char *p = tpath("bad.exr");
	f->rgba[4 * (2 * 5 + 3) + 1] = NAN;  /* pixel (3, 2), G */
	f->rgba[4 * (3 * 5 + 0) + 0] = INFINITY;
	assert_int_equal(align_frame_write_exr(f, p, 0, &err), ALIGN_ERANGE);
	assert_int_equal(err.code, ALIGN_ERANGE);
	expect_in(err.msg, "pixel (3, 2) channel G is NaN");
	assert_false(exists(p));

	f->rgba[4 * (2 * 5 + 3) + 1] = 0;
	assert_int_equal(align_frame_write_exr(f, p, 1, &err), ALIGN_ERANGE);
	expect_in(err.msg, "pixel (0, 3) channel R is infinite");
	assert_false(exists(p));

	/* Finite, but it would become inf as a half. */
	f->rgba[4 * (3 * 5 + 0) + 0] = 0;
	f->rgba[4 * (1 * 5 + 4) + 3] = 70000;
	assert_int_equal(align_frame_write_exr(f, p, 1, &err), ALIGN_ERANGE);
	expect_in(err.msg, "pixel (4, 1) channel A is beyond the largest half");
	assert_false(exists(p));
	AOK(align_frame_write_exr(f, p, 0, &err));  /* fine as float */
	/* Infinity is refused as float too, either sign; FLT_MAX is not. */
	const float inf[2] = {INFINITY, -INFINITY};
	assert_int_equal(remove(p), 0);
	for (int i = 0; i < 2; i++) {
		f->rgba[4 * (2 * 5 + 1) + 2] = inf[i]; /* pixel (1, 2), B */
		assert_int_equal(align_frame_write_exr(f, p, 0, &err), ALIGN_ERANGE);
		expect_in(err.msg, "pixel (1, 2) channel B is infinite");
		assert_false(exists(p));
	}
	f->rgba[4 * (2 * 5 + 1) + 2] = -FLT_MAX;
	AOK(align_frame_write_exr(f, p, 0, &err));
	assert_int_equal(temp_files(dir), 0);
	align_frame_destroy(f);
}

static void test_exr_args(void **state)
{
	(void)state;
	align_frame *f = make(2, 2), *g = (align_frame *)&g;
	const char *p = tpath("args.exr");
	assert_int_equal(align_frame_write_exr(NULL, p, 0, NULL), ALIGN_EINVAL);
	assert_int_equal(align_frame_write_exr(f, NULL, 0, NULL), ALIGN_EINVAL);
	assert_int_equal(align_frame_write_exr(f, "", 0, NULL), ALIGN_EINVAL);
	assert_int_equal(align_frame_write_exr(f, p, 2, NULL), ALIGN_EINVAL);
	float px[4] = {0, 0, 0, 0};
	align_frame user = {0, 1, px};  /* built by the caller: w is 0 */
	assert_int_equal(align_frame_write_exr(&user, p, 0, NULL), ALIGN_EDIMS);
	user.w = 1;
	AOK(align_frame_write_exr(&user, p, 0, NULL));
	assert_int_equal(align_frame_read_exr(NULL, &g, NULL), ALIGN_EINVAL);
	assert_int_equal(align_frame_read_exr(p, NULL, NULL), ALIGN_EINVAL);
	assert_ptr_equal(g, (align_frame *)&g);
	align_frame_destroy(f);
}

/* ---- 8-bit sRGB */

/* IEC 61966-2-1 as the header states it, in double: the reference. */
static unsigned char srgb_ref(double c)
{
	c = c > 0 ? c : 0;
	c = c < 1 ? c : 1;
	double s = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1 / 2.4) - 0.055;
	return (unsigned char)floor(255 * s + 0.5);
}

static void test_srgb8(void **state)
{
	(void)state;
	/* Known pixels: linear 0.5 grey is 188; half-covered premultiplied
	 * colour is un-premultiplied first for PNG's straight alpha; PPM's
	 * three channels composite over the background first. */
	align_frame *f = make(4, 1);
	const float px[16] = {
		0.5f, 0.5f, 0.5f, 1,      /* opaque grey */
		0.25f, 0.1f, 0, 0.5f,     /* half covered: 0.5, 0.2, 0 */
		0, 0, 0, 0,               /* nothing: background */
		0.002f, 1.5f, -1, 1,      /* linear piece, clamped both ways */
	};
	memcpy(f->rgba, px, sizeof px);
	unsigned char rgba[16], rgb[12];
	AOK(align_frame_srgb8(f, 4, NULL, rgba, NULL));
	static const unsigned char want4[16] = {
		188, 188, 188, 255,  188, 124, 0, 128,
		0, 0, 0, 0,  7, 255, 0, 255,
	};
	assert_memory_equal(rgba, want4, sizeof want4);
	const float bg[3] = {0.5f, 0, 1};
	AOK(align_frame_srgb8(f, 3, bg, rgb, NULL));
	/* 0.25 + 0.5 * 0.5 = 0.5 -> 188; 0.1 -> 89; 0 + 0.5 * 1 -> 188. */
	static const unsigned char want3[12] = {
		188, 188, 188,  188, 89, 188,  188, 0, 255,  7, 255, 0,
	};
	assert_memory_equal(rgb, want3, sizeof want3);

	/* Every 2^-16 step of [0, 1] and a little beyond, as the formula. */
	align_frame *g = make(256, 257);
	for (size_t i = 0; i < 256 * 257; i++) {
		g->rgba[4 * i] = (float)((double)i / 65536 - 0.0001);
		g->rgba[4 * i + 3] = 1;
	}
	unsigned char *out = malloc(256 * 257 * 3);
	assert_non_null(out);
	AOK(align_frame_srgb8(g, 3, NULL, out, NULL));
	for (size_t i = 0; i < 256 * 257; i++)
		if (out[3 * i] != srgb_ref(g->rgba[4 * i]))
			fail_msg("S(%.9g): %u, want %u", (double)g->rgba[4 * i],
			         out[3 * i], srgb_ref(g->rgba[4 * i]));
	free(out);
	align_frame_destroy(g);

	align_error err = {0, ""};
	assert_int_equal(align_frame_srgb8(f, 2, NULL, rgb, &err), ALIGN_EINVAL);
	expect_in(err.msg, "channels");
	assert_int_equal(align_frame_srgb8(f, 3, NULL, NULL, NULL), ALIGN_EINVAL);
	assert_int_equal(align_frame_srgb8(NULL, 3, NULL, rgb, NULL), ALIGN_EINVAL);
	const float badbg[3] = {0, -0.5f, 0};
	assert_int_equal(align_frame_srgb8(f, 4, badbg, rgba, &err), ALIGN_ERANGE);
	expect_in(err.msg, "background component 1");
	f->rgba[6] = INFINITY;
	memset(rgb, 7, sizeof rgb);
	assert_int_equal(align_frame_srgb8(f, 3, NULL, rgb, &err), ALIGN_ERANGE);
	expect_in(err.msg, "pixel (1, 0) channel B is infinite");
	assert_true(rgb[0] == 7 && rgb[11] == 7);  /* untouched */
	align_frame_destroy(f);
}

/* ---- PPM */

static void test_ppm(void **state)
{
	(void)state;
	align_frame *f = make(2, 2);
	const float px[16] = {
		0.5f, 0.25f, 0, 0.5f,  /* half-covered orange-ish */
		1, 1, 1, 1,            /* opaque white */
		0, 0, 0, 0,            /* empty: background */
		2, -1, 0.2f, 0,        /* out of range: clamped */
	};
	memcpy(f->rgba, px, sizeof px);
	const float bg[3] = {0, 0, 1};
	/* sRGB after compositing: 0.5 -> 188, 0.25 -> 137. */
	static const unsigned char want[] = "P6\n2 2\n255\n"
		"\xbc\x89\xbc" "\xff\xff\xff"
		"\x00\x00\xff" "\xff\x00\xff";
	FILE *fp = tmpfile();
	assert_non_null(fp);
	AOK(align_frame_write_ppm(f, fp, bg, NULL));
	rewind(fp);
	unsigned char got[64];
	size_t n = fread(got, 1, sizeof got, fp);
	assert_int_equal(n, sizeof want - 1);
	assert_memory_equal(got, want, n);
	fclose(fp);

	/* No background: black. */
	fp = tmpfile();
	assert_non_null(fp);
	AOK(align_frame_write_ppm(f, fp, NULL, NULL));
	rewind(fp);
	n = fread(got, 1, sizeof got, fp);
	assert_int_equal(n, 11 + 12);
	assert_true(got[11 + 6] == 0 && got[11 + 7] == 0 && got[11 + 8] == 0);
	assert_true(got[11 + 11] == 124);  /* S(0.2) = 0.4845 */
	fclose(fp);

	align_error err = {0, ""};
	const float badbg[3] = {0, 1.5f, 0};
	assert_int_equal(align_frame_write_ppm(f, stdout, badbg, &err),
	                 ALIGN_ERANGE);
	expect_in(err.msg, "background");
	f->rgba[5] = NAN;
	assert_int_equal(align_frame_write_ppm(f, stdout, NULL, &err),
	                 ALIGN_ERANGE);
	expect_in(err.msg, "pixel (1, 0) channel G is NaN");
	f->rgba[5] = 1;
	assert_int_equal(align_frame_write_ppm(f, NULL, NULL, NULL), ALIGN_EINVAL);
	assert_int_equal(align_frame_write_ppm(NULL, stdout, NULL, NULL),
	                 ALIGN_EINVAL);

	/* A stream that cannot take the bytes. */
	fp = fopen("/dev/full", "w");
	if (fp) {
		assert_int_equal(align_frame_write_ppm(f, fp, NULL, &err),
		                 ALIGN_EIO);
		expect_in(err.msg, "No space left");
		fclose(fp);
	}
	fp = fopen("/dev/null", "r");
	assert_non_null(fp);
	assert_int_equal(align_frame_write_ppm(f, fp, NULL, &err), ALIGN_EIO);
	fclose(fp);
	align_frame_destroy(f);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_frame_create),
		cmocka_unit_test(test_frame_equal),
		cmocka_unit_test(test_exr_float_roundtrip),
		cmocka_unit_test(test_exr_half_rounding),
		cmocka_unit_test(test_exr_half_roundtrip),
		cmocka_unit_test(test_exr_exrheader),
		cmocka_unit_test(test_exr_unwritable),
		cmocka_unit_test(test_exr_nonfinite),
		cmocka_unit_test(test_exr_args),
		cmocka_unit_test(test_srgb8),
		cmocka_unit_test(test_ppm),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
