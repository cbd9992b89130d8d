/*
 * ParaView's JSON presets (client/tfjson.c): presets written by hand in
 * ParaView's export format, each the same transfer function as text bit
 * for bit; opacity midpoints and sharpness; notes; errors with line and
 * column.
 */
#include "frameutil.h"
#include "tfjson.h"

/* The preset text into FILE in the scratch directory; its path. */
static const char *preset(const char *name, const char *json)
{
	const char *p = tpath(name);
	spill(p, (const unsigned char *)json, strlen(json));
	return p;
}

static align_tf *read_ok(const char *path, char *note, size_t len)
{
	align_tf *tf = NULL;
	align_error err = {0, ""};
	if (tfjson_read(path, &tf, note, len, &err))
		fail_msg("%s: %s", path, err.msg);
	return tf;
}

/* Same points, bit for bit, as the text transfer function. */
static void same_as_text(const align_tf *tf, const char *text)
{
	align_tf *t = NULL;
	AOK(align_tf_parse(text, strlen(text), &t, NULL));
	assert_int_equal(align_tf_points(tf), align_tf_points(t));
	for (size_t i = 0; i < align_tf_points(t); i++) {
		double a, b;
		float pa[4], pb[4];
		AOK(align_tf_point(tf, i, &a, pa));
		AOK(align_tf_point(t, i, &b, pb));
		if (memcmp(&a, &b, sizeof a) || memcmp(pa, pb, sizeof pa))
			fail_msg("point %zu: %.17g %g %g %g %g, want %.17g %g %g %g %g", i, a,
			         (double)pa[0], (double)pa[1], (double)pa[2], (double)pa[3], b,
			         (double)pb[0], (double)pb[1], (double)pb[2], (double)pb[3]);
	}
	align_tf_destroy(t);
}

/* The preset json, written to name, reads as the text function. */
static void json_is_text(const char *name, const char *json, const char *text)
{
	char note[256];
	align_tf *tf = read_ok(preset(name, json), note, sizeof note);
	same_as_text(tf, text);
	align_tf_destroy(tf);
}

/* As ParaView 5 exports one: an array holding one preset. */
static const char exported[] =
	"[\n"
	"   {\n"
	"      \"ColorSpace\" : \"RGB\",\n"
	"      \"Creator\" : \"by hand\",\n"
	"      \"Name\" : \"glow\",\n"
	"      \"NanColor\" : [ 1, 1, 0 ],\n"
	"      \"Points\" : [ -10, 0, 0.5, 0, 20.5, 0.3, 0.5, 0.0, 100, 0.9, 0.5, 0 ],\n"
	"      \"RGBPoints\" : [ -10, 0, 0, 0.1, 20.5, 0.8, 0.25, 0.1, 100, 1, 1, 1 ]\n"
	"   }\n"
	"]\n";

static void test_exported(void **state)
{
	(void)state;
	char note[256];
	align_tf *tf = read_ok(preset("glow.json", exported), note, sizeof note);
	assert_string_equal(note, "");
	same_as_text(tf, "-10 0 0 0.1 0\n20.5 0.8 0.25 0.1 0.3\n100 1 1 1 0.9\n");
	align_tf_destroy(tf);

	/* One object, no extension, no ColorSpace: read by its first byte. */
	const char *p = preset("glow", "\n\t {\"RGBPoints\": [0, 0, 0, 0, 1, 1, 1, 1],"
	                       " \"Points\": [0, 0, 0.5, 0, 1, 1, 0.5, 0]}");
	assert_int_equal(tfjson_is_json(p), 1);
	tf = read_ok(p, note, sizeof note);
	same_as_text(tf, "0 0 0 0 0\n1 1 1 1 1\n");
	align_tf_destroy(tf);
}

/* A point wherever either function has one, steps of either kept. */
static void test_merge(void **state)
{
	(void)state;
	/* Opacity 0 up to 1, 0.5 at 2, 1 from 3; colour from 0 to 2, a step
	 * at 2, on to 4: at 1 half of (1, 0.5, 0), at 3 half of the last. */
	json_is_text("m.json",
		"{\"RGBPoints\": [0, 0, 0, 0,  2, 1, 0.5, 0,  2, 0, 0, 1,  4, 0, 1, 1],"
		" \"Points\": [1, 0, 0.5, 0,  3, 1, 0.5, 0]}",
		"0 0 0 0 0\n1 0.5 0.25 0 0\n2 1 0.5 0 0.5\n2 0 0 1 0.5\n3 0 0.5 1 1\n4 0 1 1 1\n");
	/* No "Points": opacity ramps from 0 to 1 over the colours' range. */
	json_is_text("r.json", "[{\"RGBPoints\": [10, 1, 0, 0, 20, 0, 0, 1, 30, 0, 1, 0]}]",
	             "10 1 0 0 0\n20 0 0 1 0.5\n30 0 1 0 1\n");
	/* Nodes whose distance overflows a double: halfway is 0, not NaN. */
	json_is_text("wide.json",
		"{\"RGBPoints\": [0, 0, 0, 0, 1e308, 1, 1, 1],"
		" \"Points\": [-1e308, 0, 0.5, 0, 1e308, 1, 0.5, 0]}",
		"-1e+308 0 0 0 0\n0 0 0 0 0.5\n1e+308 1 1 1 1\n");
}

static void test_midpoint_sharpness(void **state)
{
	(void)state;
	char note[256];
	/* Sharpness 0 with midpoint 0.25: linear through 0.5 at x = 1. */
	json_is_text("k.json", "{\"RGBPoints\": [0, 1, 1, 1, 4, 1, 1, 1],"
	             " \"Points\": [0, 0, 0.25, 0, 4, 1, 0.5, 0]}",
	             "0 1 1 1 0\n1 1 1 1 0.5\n4 1 1 1 1\n");
	/* Sharpness 1: a step at the midpoint, the later value from it on. */
	json_is_text("s.json", "{\"RGBPoints\": [0, 1, 1, 1, 4, 1, 1, 1],"
	             " \"Points\": [0, 0.25, 0.75, 1, 4, 1, 0.5, 0]}",
	             "0 1 1 1 0.25\n3 1 1 1 0.25\n3 1 1 1 1\n4 1 1 1 1\n");

	/* In between: vtkPiecewiseFunction's curve, sampled; these values are
	 * its formula's (midpoint 0.3, sharpness 0.8) at t = 0.25, 0.4, 0.5. */
	align_tf *tf = read_ok(preset("c.json", "{\"RGBPoints\": [0, 1, 1, 1, 1, 1, 1, 1],"
	                              " \"Points\": [0, 0, 0.3, 0.8, 1, 1, 0.5, 0]}"),
	                       note, sizeof note);
	assert_int_equal(align_tf_points(tf), 2 + 2 * 64 - 1);
	static const double t[][2] = {{0.25, 0.04046137588939124}, {0.4, 0.940721139017405},
	                              {0.5, 0.9937770995200439}, {0.3, 0.5}};
	for (size_t i = 0; i < 4; i++) {
		float c[4];
		align_tf_eval(tf, t[i][0], c);
		if (fabs(c[3] - t[i][1]) > 0.003)
			fail_msg("opacity at %g: %g, want %g", t[i][0], (double)c[3], t[i][1]);
	}
	float prev = -1;
	for (size_t i = 0; i < align_tf_points(tf); i++) {
		float c[4];
		AOK(align_tf_point(tf, i, NULL, c));
		assert_true(c[3] >= prev);
		prev = c[3];
	}
	align_tf_destroy(tf);
}

static void test_notes(void **state)
{
	(void)state;
	char note[256];
	align_tf *tf = read_ok(preset("d.json",
		"[{\"Name\": \"Cool to Warm\", \"ColorSpace\": \"Diverging\","
		"  \"RGBPoints\": [0, 0.23, 0.299, 0.754, 1, 0.706, 0.016, 0.15]},"
		" {\"Name\": \"other\", \"RGBPoints\": [0, 0, 0, 0]}]"), note, sizeof note);
	expect_in(note, "d.json: using the first of 2 presets, 'Cool to Warm'");
	expect_in(note, "ColorSpace 'Diverging' is interpolated in RGB");
	align_tf_destroy(tf);
}

static void expect_error(const char *name, const char *json, int code, const char *msg)
{
	align_tf *tf = (align_tf *)&tf;
	align_error err = {0, ""};
	char note[256];
	assert_int_equal(tfjson_read(preset(name, json), &tf, note, sizeof note, &err), code);
	assert_ptr_equal(tf, (align_tf *)&tf);
	expect_in(err.msg, name);
	expect_in(err.msg, msg);
}

static void test_errors(void **state)
{
	(void)state;
	/* Bad JSON: the file, line and column, as jansson gives them. */
	expect_error("bad.json", "[\n  {\n    \"RGBPoints\": [0, 1, 1, 1,]\n  }\n]\n",
	             ALIGN_EFORMAT, "bad.json:3:30: unexpected token near ']'");
	expect_error("trunc.json", "[{\"RGBPoints\": [0, 1", ALIGN_EFORMAT, "trunc.json:1:");
	expect_error("none.json", "[{\"Points\": [0, 0, 0.5, 0]}]", ALIGN_EFORMAT,
	             "has no \"RGBPoints\"");
	expect_error("idx.json", "{\"Name\": \"cats\", \"IndexedColors\": [1, 0, 0]}", ALIGN_EFORMAT,
	             "preset 'cats' has no \"RGBPoints\" (indexed colours");
	expect_error("empty.json", "[]", ALIGN_EFORMAT, "want a ParaView preset");
	expect_error("odd.json", "{\"RGBPoints\": [0, 1, 1]}", ALIGN_EFORMAT,
	             "\"RGBPoints\" must be an array of 4 numbers per point (x r g b)");
	expect_error("str.json", "{\"RGBPoints\": [0, 1, \"1\", 1]}", ALIGN_EFORMAT,
	             "\"RGBPoints\"[2] is not a number");
	expect_error("big.json", "{\"RGBPoints\": [0, 0, 0, 0, 1, 1, 1.5, 1]}", ALIGN_ERANGE,
	             "\"RGBPoints\"[6] is 1.5: want a colour component in [0, 1]");
	expect_error("op.json", "{\"RGBPoints\": [0, 0, 0, 0], \"Points\": [0, 2, 0.5, 0]}",
	             ALIGN_ERANGE, "\"Points\"[1] is 2: want an opacity in [0, 1]");
	expect_error("sh.json", "{\"RGBPoints\": [0, 0, 0, 0], \"Points\": [0, 1, 0.5, -1]}",
	             ALIGN_ERANGE, "\"Points\"[3] is -1: want a sharpness in [0, 1]");
	expect_error("ord.json", "{\"RGBPoints\": [1, 0, 0, 0, 0, 1, 1, 1]}", ALIGN_EFORMAT,
	             "\"RGBPoints\"[4] is 0, less than the point before it (1)");
	align_tf *tf = NULL;
	align_error err = {0, ""};
	char note[8];
	assert_int_equal(tfjson_read(tpath("missing.json"), &tf, note, sizeof note, &err),
	                 ALIGN_EIO);
	expect_in(err.msg, "missing.json: No such file");
}

static void test_sniff(void **state)
{
	(void)state;
	assert_int_equal(tfjson_is_json(preset("t.tf", "# a comment\n0 0 0 0 0\n")), 0);
	assert_int_equal(tfjson_is_json(preset("t.txt", "  \r\n [1]")), 1);
	assert_int_equal(tfjson_is_json(tpath("nothing.JSON")), 1); /* the name says so */
	assert_int_equal(tfjson_is_json(tpath("nothing")), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_exported),
		cmocka_unit_test(test_merge),
		cmocka_unit_test(test_midpoint_sharpness),
		cmocka_unit_test(test_notes),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_sniff),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
