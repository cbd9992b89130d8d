/*
 * alignctl's frame output (client/frameout.c): the format by extension,
 * PNG read back with libpng to the byte, PPM files over the background,
 * directories made as needed.
 */
#include <png.h>
#include <setjmp.h>
#include "frameutil.h"
#include "frameout.h"

/* Three pixels whose bytes are known (align_frame_srgb8's rule): linear
 * 0.5 grey is 188; premultiplied (0.25, 0.1, 0) at alpha 0.5 is straight
 * (0.5, 0.2, 0): 188, 124, 0 with alpha 128; nothing there is 0, 0, 0, 0. */
static align_frame *known(void)
{
	static const float px[12] = {
		0.5f, 0.5f, 0.5f, 1,
		0.25f, 0.1f, 0, 0.5f,
		0, 0, 0, 0,
	};
	align_frame *f = make(3, 1);
	memcpy(f->rgba, px, sizeof px);
	return f;
}

static const float bg[3] = {0, 0, 0.5f}; /* blue 0.5 -> 188 */

/* known() as frame i of the pattern dir/rel, through frameout. */
static void put(const char *rel, int half, unsigned long i)
{
	align_frame *f = known();
	frameout o;
	align_error err = {0, ""};
	char pat[256];
	snprintf(pat, sizeof pat, "%s/%s", dir, rel);
	AOK(frameout_open(&o, pat, half, ALIGN_EXR_ZIP, bg, &err));
	AOK(frameout_write(&o, f, i, &err));
	align_frame_destroy(f);
}

static void test_kind(void **state)
{
	(void)state;
	char msg[256] = "";
	assert_int_equal(frameout_kind("-", msg, sizeof msg), FRAMEOUT_STREAM);
	assert_int_equal(frameout_kind("f/%04d.exr", msg, sizeof msg), FRAMEOUT_EXR);
	assert_int_equal(frameout_kind("a.b/f%d.PNG", msg, sizeof msg), FRAMEOUT_PNG);
	assert_int_equal(frameout_kind("%d.ppm", msg, sizeof msg), FRAMEOUT_PPM);
	assert_int_equal(frameout_kind("n%d/x.png", msg, sizeof msg), FRAMEOUT_PNG);
	static const char *const bad[] = {
		"frame%d.jpg", "frame%d", "frames.png/%d", "f.png", "f%d%d.png",
		"f%s.png", "%d.png.gz", ".png%d",
	};
	for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
		msg[0] = 0;
		if (frameout_kind(bad[i], msg, sizeof msg) != -1)
			fail_msg("'%s' accepted", bad[i]);
		expect_in(msg, bad[i]);
		expect_in(msg, ".exr, .png or .ppm");
	}
	char p[64];
	AOK(frameout_path("f%04d.png", 7, p, sizeof p));
	assert_string_equal(p, "f0007.png");
	AOK(frameout_path("%%%d.exr", 3, p, sizeof p));
	assert_string_equal(p, "%3.exr");
	assert_int_equal(frameout_path("f%d.png", 12345, p, 8), -1);
}

/* The PNG at path through libpng's own reader: pixels, bKGD, sRGB. */
static void read_png(const char *path, unsigned char *px, size_t len, png_color_16 *bkgd,
                     int *srgb)
{
	FILE *fp = fopen(path, "rb");
	assert_non_null(fp);
	png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	png_infop info = png_create_info_struct(png);
	assert_non_null(info);
	if (setjmp(png_jmpbuf(png)))
		fail_msg("libpng cannot read %s", path);
	png_init_io(png, fp);
	png_read_png(png, info, PNG_TRANSFORM_IDENTITY, NULL);
	assert_int_equal(png_get_color_type(png, info), PNG_COLOR_TYPE_RGB_ALPHA);
	assert_int_equal(png_get_bit_depth(png, info), 8);
	size_t w = png_get_image_width(png, info), h = png_get_image_height(png, info);
	assert_int_equal(w * h * 4, len);
	png_bytepp rows = png_get_rows(png, info);
	for (size_t j = 0; j < h; j++)
		memcpy(px + j * w * 4, rows[j], w * 4);
	png_color_16p b;
	assert_true(png_get_bKGD(png, info, &b) != 0);
	*bkgd = *b;
	assert_true(png_get_sRGB(png, info, srgb) != 0);
	png_destroy_read_struct(&png, &info, NULL);
	fclose(fp);
}

static void test_png(void **state)
{
	(void)state;
	put("png/%02d.png", 0, 4);
	unsigned char px[12];
	png_color_16 b;
	int intent;
	read_png(tpath("png/04.png"), px, sizeof px, &b, &intent);
	static const unsigned char want[12] = {188, 188, 188, 255, 188, 124, 0, 128, 0, 0, 0, 0};
	assert_memory_equal(px, want, sizeof want);
	assert_true(b.red == 0 && b.green == 0 && b.blue == 188);
	assert_int_equal(intent, PNG_sRGB_INTENT_PERCEPTUAL);
	assert_int_equal(temp_files(tpath("png")), 0);
}

static void test_ppm_file(void **state)
{
	(void)state;
	put("ppm/f%d.ppm", 1, 0);
	size_t n;
	unsigned char *got = slurp(tpath("ppm/f0.ppm"), &n);
	/* Over (0, 0, 0.5): 188 grey; (0.25, 0.1, 0.25) is 137, 89, 137;
	 * the background itself 0, 0, 188. */
	static const unsigned char want[] = "P6\n3 1\n255\n"
		"\xbc\xbc\xbc" "\x89\x59\x89" "\x00\x00\xbc";
	assert_int_equal(n, sizeof want - 1);
	assert_memory_equal(got, want, n);
	free(got);
}

/* Missing directories, nested, are made -- also where the %d is in one. */
static void test_dirs(void **state)
{
	(void)state;
	align_frame *f = known();
	frameout o;
	align_error err = {0, ""};
	char pat[256];
	snprintf(pat, sizeof pat, "%s/a/b/c/%%d.exr", dir);
	AOK(frameout_open(&o, pat, 0, ALIGN_EXR_ZIP, bg, &err));
	assert_true(exists(tpath("a/b/c")));    /* before the first frame */
	AOK(frameout_write(&o, f, 0, &err));
	assert_true(exists(tpath("a/b/c/0.exr")));

	snprintf(pat, sizeof pat, "%s//turn%%d/x/f.png", dir);
	AOK(frameout_open(&o, pat, 0, ALIGN_EXR_ZIP, bg, &err));
	for (unsigned long i = 0; i < 3; i++)
		AOK(frameout_write(&o, f, i, &err));
	assert_true(exists(tpath("turn0/x/f.png")) && exists(tpath("turn2/x/f.png")));

	/* A file where a directory should be: named. */
	spill(tpath("file"), (const unsigned char *)"x", 1);
	snprintf(pat, sizeof pat, "%s/file/d/%%d.ppm", dir);
	assert_int_equal(frameout_open(&o, pat, 0, ALIGN_EXR_ZIP, bg, &err), ALIGN_EIO);
	expect_in(err.msg, "/file (for ");
	expect_in(err.msg, "is a regular file, not a directory");

	snprintf(pat, sizeof pat, "%s/x%%d.tif", dir);
	assert_int_equal(frameout_open(&o, pat, 0, ALIGN_EXR_ZIP, bg, &err), ALIGN_EINVAL);
	expect_in(err.msg, "x%d.tif");
	align_frame_destroy(f);
}

/* The writer thread: frames of changing content and size come out in
 * order, each the bytes the caller's frame had when handed over (the
 * caller reuses its frame at once); every compression reads back; a
 * failure is reported by a later write or by close, and nothing after the
 * failed frame is written. */
static void test_writer_thread(void **state)
{
	(void)state;
	frameout o;
	align_error err = {0, ""};
	char pat[256];
	for (int c = ALIGN_EXR_NONE; c <= ALIGN_EXR_PIZ; c++) {
		snprintf(pat, sizeof pat, "%s/w%d/%%d.exr", dir, c);
		AOK(frameout_open(&o, pat, 0, c, bg, &err));
		AOK(frameout_start(&o, NULL, &err));
		align_frame *f = NULL;
		for (unsigned long i = 0; i < 7; i++) {
			align_frame_destroy(f);
			f = random_frame(5 + i % 3, 4, 100 + i);
			AOK(frameout_write(&o, f, i, &err));
			memset(f->rgba, 0, f->w * f->h * 4 * sizeof *f->rgba); /* reused */
		}
		align_frame_destroy(f);
		AOK(frameout_close(&o, &err));
		for (unsigned long i = 0; i < 7; i++) {
			char rel[32];
			snprintf(rel, sizeof rel, "w%d/%lu.exr", c, i);
			align_frame *back, *want = random_frame(5 + i % 3, 4, 100 + i);
			AOK(align_frame_read_exr(tpath(rel), &back, NULL));
			if (!align_frame_equal(back, want))
				fail_msg("compression %d frame %lu differs", c, i);
			align_frame_destroy(back);
			align_frame_destroy(want);
		}
	}
	/* Frame 2's directory is a file: frame 2 fails, later writes or close
	 * say so, and frame 3 on are not written. */
	snprintf(pat, sizeof pat, "%s/e%%d/f.exr", dir);
	spill(tpath("e2"), (const unsigned char *)"x", 1);
	AOK(frameout_open(&o, pat, 0, ALIGN_EXR_RLE, bg, &err));
	AOK(frameout_start(&o, NULL, &err));
	align_frame *f = known();
	int failed = 0;
	for (unsigned long i = 0; i < 6 && !failed; i++)
		failed = frameout_write(&o, f, i, &err) != 0;
	int rc = frameout_close(&o, &err);
	assert_true(failed || rc == ALIGN_EIO);
	expect_in(err.msg, "frame 2: ");
	expect_in(err.msg, "/e2 (for ");
	assert_true(exists(tpath("e1/f.exr")) && !exists(tpath("e3/f.exr")) &&
	            !exists(tpath("e5/f.exr")));
	AOK(frameout_close(&o, &err)); /* again: nothing left */
	align_frame_destroy(f);
}

/* Frames whose 8-bit pixels came encoded (from a ring's entry): the same
 * PNG and PPM files, byte for byte, as from the float frame, with the
 * writer thread and without; an EXR file refuses them. */
static void test_write8(void **state)
{
	(void)state;
	static const char *const ext[] = {"png", "ppm"};
	for (int k = 0; k < 2; k++)
		for (int thread = 0; thread <= 1; thread++) {
			align_frame *f = random_frame(6, 5, 7);
			for (size_t i = 3; i < 6 * 5 * 4; i += 4) /* a valid alpha */
				f->rgba[i] = fabsf(f->rgba[i]) > 1 ? 1 : fabsf(f->rgba[i]);
			int ch = k == 0 ? 4 : 3;
			unsigned char px[6 * 5 * 4];
			AOK(align_frame_srgb8(f, ch, ch == 3 ? bg : NULL, px, NULL));
			frameout o;
			align_error err = {0, ""};
			char pat[256], a[64], b[64];
			snprintf(pat, sizeof pat, "%s/w8-%d/%%d.%s", dir, thread, ext[k]);
			AOK(frameout_open(&o, pat, 0, ALIGN_EXR_ZIP, bg, &err));
			if (thread)
				AOK(frameout_start(&o, NULL, &err));
			assert_int_equal(frameout_channels(&o), ch);
			AOK(frameout_write(&o, f, 0, &err));
			AOK(frameout_write8(&o, px, 6, 5, 1, &err));
			memset(px, 0, sizeof px); /* copied when handed over */
			AOK(frameout_close(&o, &err));
			snprintf(a, sizeof a, "w8-%d/0.%s", thread, ext[k]);
			snprintf(b, sizeof b, "w8-%d/1.%s", thread, ext[k]);
			size_t na, nb;
			unsigned char *ga = slurp(tpath(a), &na), *gb = slurp(tpath(b), &nb);
			assert_int_equal(na, nb);
			assert_memory_equal(ga, gb, na);
			free(ga);
			free(gb);
			align_frame_destroy(f);
		}
	frameout o;
	align_error err = {0, ""};
	char pat[256];
	unsigned char px[4] = {0};
	snprintf(pat, sizeof pat, "%s/w8e/%%d.exr", dir);
	AOK(frameout_open(&o, pat, 0, ALIGN_EXR_ZIP, bg, &err));
	assert_int_equal(frameout_channels(&o), 0);
	assert_int_equal(frameout_write8(&o, px, 1, 1, 0, &err), ALIGN_EINVAL);
	expect_in(err.msg, "float frame");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kind),
		cmocka_unit_test(test_png),
		cmocka_unit_test(test_ppm_file),
		cmocka_unit_test(test_dirs),
		cmocka_unit_test(test_writer_thread),
		cmocka_unit_test(test_write8),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
