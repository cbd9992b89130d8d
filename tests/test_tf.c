/* Transfer functions: parsing, evaluation, empty-space queries, ramp. */
#include <math.h>
#include <unistd.h>
#include "testutil.h"

static align_tf *parse_ok(const char *text)
{
	align_tf *tf = NULL;
	align_error err = {0, ""};
	int rc = align_tf_parse(text, strlen(text), &tf, &err);
	if (rc != 0)
		fail_msg("parse -> %s: %s", align_err_name(rc), err.msg);
	return tf;
}

static void expect_rgba(const align_tf *tf, double v, float r, float g,
                        float b, float a)
{
	float c[4];
	align_tf_eval(tf, v, c);
	if (c[0] != r || c[1] != g || c[2] != b || c[3] != a)
		fail_msg("eval(%g) = (%g %g %g %g), expected (%g %g %g %g)", v,
		         (double)c[0], (double)c[1], (double)c[2], (double)c[3],
		         (double)r, (double)g, (double)b, (double)a);
}

static void test_tf_parse_good(void **state)
{
	(void)state;
	align_tf *tf = parse_ok(
		"# value r g b a\n"
		"\n"
		"0   0 0 0 0      # transparent\r\n"
		"\t0.5 1 0.25 0 0.625\r\n"
		"   \n"
		"1 1 1 1 1");  /* no final newline */
	assert_int_equal(align_tf_points(tf), 3);
	double v;
	float c[4];
	AOK(align_tf_point(tf, 1, &v, c));
	assert_true(v == 0.5);
	assert_true(c[0] == 1 && c[1] == 0.25f && c[2] == 0 && c[3] == 0.625f);
	AOK(align_tf_point(tf, 2, &v, NULL));
	assert_true(v == 1);
	assert_int_equal(align_tf_point(tf, 3, &v, c), ALIGN_EINVAL);
	assert_int_equal(align_tf_point(NULL, 0, &v, c), ALIGN_EINVAL);
	assert_true(align_tf_max_alpha(tf) == 1);
	align_tf_destroy(tf);
	align_tf_destroy(NULL);

	/* len, not a terminator, ends the text. */
	align_tf *t2 = NULL;
	AOK(align_tf_parse("0 0 0 0 0\n1 1 1 1 1 garbage", 19, &t2, NULL));
	assert_int_equal(align_tf_points(t2), 2);
	align_tf_destroy(t2);
}

struct bad {
	const char *text;
	size_t len;  /* 0: strlen */
	int code;
	const char *needle;
};

static void test_tf_parse_bad(void **state)
{
	(void)state;
	static const struct bad cases[] = {
		{"0 0 0 0\n", 0, ALIGN_EFORMAT, "line 1: 4 fields, expected 5"},
		{"# c\n0 0 0 0 0 0\n", 0, ALIGN_EFORMAT,
		 "line 2: more than 5 fields"},
		{"0 0 0 0 0\n\n1 x 0 0 0\n", 0, ALIGN_EFORMAT,
		 "line 3: r 'x' is not a number"},
		{"0 0 0 0 0.5x\n", 0, ALIGN_EFORMAT, "line 1: a '0.5x'"},
		{"0,5 0 0 0 0\n", 0, ALIGN_EFORMAT, "line 1: value '0,5'"},
		{"0x1 0 0 0 0\n", 0, ALIGN_EFORMAT, "line 1: value"},
		{"nan 0 0 0 0\n", 0, ALIGN_ERANGE, "line 1: value is not finite"},
		{"0 0 0 0 0\n1e999 0 0 0 0\n", 0, ALIGN_ERANGE,
		 "line 2: value is not finite"},
		{"0 0 0 0 inf\n", 0, ALIGN_ERANGE, "line 1: a is not finite"},
		{"0 0 0 nan 0\n", 0, ALIGN_ERANGE, "line 1: b is not finite"},
		{"0 1.5 0 0 0\n", 0, ALIGN_ERANGE, "line 1: r 1.5 is outside [0, 1]"},
		{"0 0 -0.1 0 0\n", 0, ALIGN_ERANGE, "line 1: g -0.1 is outside"},
		{"0 0 0 0 -1\n", 0, ALIGN_ERANGE, "line 1: a -1 is outside [0, 1]"},
		/* An opacity, not an extinction as our first versions read it. */
		{"0 0 0 0 0\n1 1 1 1 1.5\n", 0, ALIGN_ERANGE,
		 "line 2: a 1.5 is outside [0, 1] (an opacity, not an extinction)"},
		{"0 0 0 0 1e39\n", 0, ALIGN_ERANGE, "outside [0, 1]"},
		{"1 0 0 0 0\n0.5 0 0 0 0\n", 0, ALIGN_EFORMAT,
		 "line 2: value 0.5 is below the previous point's 1"},
		{"", 0, ALIGN_EFORMAT, "no points"},
		{"# only a comment\n\n   \n", 0, ALIGN_EFORMAT, "no points"},
		{"0 0 0 0 0\n1 0\0 0 0 0\n", 21, ALIGN_EFORMAT, "line 2: NUL byte"},
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		const struct bad *c = &cases[i];
		align_tf *tf = (align_tf *)&tf;  /* must stay untouched */
		align_error err = {0, ""};
		size_t len = c->len ? c->len : strlen(c->text);
		int rc = align_tf_parse(c->text, len, &tf, &err);
		if (rc != c->code || err.code != c->code ||
		    !strstr(err.msg, c->needle))
			fail_msg("case %zu: %s '%s', expected %s '%s'", i,
			         align_err_name(rc), err.msg, align_err_name(c->code),
			         c->needle);
		assert_ptr_equal(tf, (align_tf *)&tf);
	}
	align_tf *tf;
	assert_int_equal(align_tf_parse(NULL, 3, &tf, NULL), ALIGN_EINVAL);
	assert_int_equal(align_tf_parse("0 0 0 0 0", 9, NULL, NULL),
	                 ALIGN_EINVAL);
}

static void test_tf_parse_limit(void **state)
{
	(void)state;
	size_t n = ALIGN_TF_MAX_POINTS + 1;
	char *text = malloc(n * 10 + 1);
	assert_non_null(text);
	for (size_t i = 0; i < n; i++)
		memcpy(text + 10 * i, "0 0 0 0 0\n", 10);
	align_tf *tf = NULL;
	align_error err = {0, ""};
	/* Exactly the limit is fine ... */
	AOK(align_tf_parse(text, (n - 1) * 10, &tf, &err));
	assert_int_equal(align_tf_points(tf), ALIGN_TF_MAX_POINTS);
	align_tf_destroy(tf);
	/* ... one more is not. */
	assert_int_equal(align_tf_parse(text, n * 10, &tf, &err), ALIGN_ELIMIT);
	assert_non_null(strstr(err.msg, "line 65537"));
	free(text);
}

static void test_tf_eval(void **state)
{
	(void)state;
	align_tf *tf = parse_ok("0 0 0 0 0\n"
	                        "1 1 0 0 1\n"
	                        "1 0 1 0 0.5\n" /* zero-width step at 1 */
	                        "2 0 0 1 0\n");
	/* At the points. */
	expect_rgba(tf, 0, 0, 0, 0, 0);
	expect_rgba(tf, 2, 0, 0, 1, 0);
	/* At the step: value >= 1 takes the later point. */
	expect_rgba(tf, 1, 0, 1, 0, 0.5f);
	/* Between points (values exact in binary). */
	expect_rgba(tf, 0.25, 0.25f, 0, 0, 0.25f);
	expect_rgba(tf, 0.75, 0.75f, 0, 0, 0.75f);
	expect_rgba(tf, 1.5, 0, 0.5f, 0.5f, 0.25f);
	/* Just below the step: close to the earlier point. */
	float c[4];
	align_tf_eval(tf, nextafter(1, 0), c);
	assert_true(c[0] > 0.999f && c[1] == 0 && c[3] > 0.999f && c[3] <= 1);
	/* Outside: the end points. */
	expect_rgba(tf, -5, 0, 0, 0, 0);
	expect_rgba(tf, 1e300, 0, 0, 1, 0);
	expect_rgba(tf, -INFINITY, 0, 0, 0, 0);
	expect_rgba(tf, INFINITY, 0, 0, 1, 0);
	/* NaN: transparent black. */
	c[0] = c[1] = c[2] = c[3] = 7;
	align_tf_eval(tf, NAN, c);
	assert_true(c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0);
	assert_true(align_tf_max_alpha(tf) == 1);
	align_tf_destroy(tf);

	/* A step at the first point and three points at one value. */
	tf = parse_ok("0 1 0 0 1\n0 0 1 0 1\n5 0 0 1 1\n5 1 1 1 1\n"
	              "5 0.5 0.5 0.5 0.75\n");
	expect_rgba(tf, -1, 1, 0, 0, 1);
	expect_rgba(tf, 0, 0, 1, 0, 1);
	expect_rgba(tf, 5, 0.5f, 0.5f, 0.5f, 0.75f);
	expect_rgba(tf, 2.5, 0, 0.5f, 0.5f, 1);
	align_tf_destroy(tf);

	/* One point: constant.  Huge range: no overflow in the slope. */
	tf = parse_ok("3 0.5 0.5 0.5 0.5\n");
	expect_rgba(tf, -1e308, 0.5f, 0.5f, 0.5f, 0.5f);
	expect_rgba(tf, 3, 0.5f, 0.5f, 0.5f, 0.5f);
	align_tf_destroy(tf);
	tf = parse_ok("-1e308 0 0 0 0\n1e308 1 1 1 1\n");
	expect_rgba(tf, 0, 0.5f, 0.5f, 0.5f, 0.5f);
	align_tf_destroy(tf);
}

static void test_tf_empty(void **state)
{
	(void)state;
	align_tf *tf = parse_ok("0 0 0 0 0\n1 1 1 1 0\n2 1 1 1 1\n"
	                        "3 0 0 0 0\n4 0 0 0 0\n");
	assert_int_equal(align_tf_empty(tf, 0, 1), 1);
	assert_int_equal(align_tf_empty(tf, -10, 0.5), 1);
	assert_int_equal(align_tf_empty(tf, 1, 1), 1);
	assert_int_equal(align_tf_empty(tf, 1, 0), 1);  /* swapped */
	assert_int_equal(align_tf_empty(tf, 0, 1.5), 0);
	assert_int_equal(align_tf_empty(tf, 2.5, 3), 0);
	assert_int_equal(align_tf_empty(tf, 3, 4), 1);
	assert_int_equal(align_tf_empty(tf, 3, 1e300), 1);
	assert_int_equal(align_tf_empty(tf, -1e300, 1e300), 0);
	assert_int_equal(align_tf_empty(tf, NAN, 1), 0);
	assert_int_equal(align_tf_empty(tf, 0, NAN), 0);
	align_tf_destroy(tf);

	/* An opaque spike strictly inside, zero at both ends. */
	tf = parse_ok("0 0 0 0 0\n1 0 0 0 0\n1.5 1 1 1 1\n2 0 0 0 0\n");
	assert_int_equal(align_tf_empty(tf, 0.5, 2.5), 0);
	assert_int_equal(align_tf_empty(tf, 2, 9), 1);
	assert_int_equal(align_tf_empty(tf, -1, 1), 1);
	align_tf_destroy(tf);

	/* A step down at 1: from 1 on it is empty; just before 1 it is not. */
	tf = parse_ok("0 1 1 1 1\n1 1 1 1 1\n1 0 0 0 0\n2 0 0 0 0\n");
	assert_int_equal(align_tf_empty(tf, 1, 2), 1);
	assert_int_equal(align_tf_empty(tf, 0.9, 2), 0);
	assert_int_equal(align_tf_empty(tf, 5, 6), 1);
	assert_int_equal(align_tf_empty(tf, -1, -0.5), 0);
	align_tf_destroy(tf);
}

static void test_tf_ramp(void **state)
{
	(void)state;
	align_tf *tf = NULL;
	AOK(align_tf_ramp(&tf, 0, 10));
	assert_int_equal(align_tf_points(tf), 2);
	const float am = (float)ALIGN_TF_RAMP_ALPHA;
	expect_rgba(tf, 0, 0, 0, 0, 0);
	expect_rgba(tf, 10, 1, 1, 1, am);
	expect_rgba(tf, 5, 0.5f, 0.5f, 0.5f, (float)(0.5 * am));
	expect_rgba(tf, -3, 0, 0, 0, 0);
	expect_rgba(tf, 30, 1, 1, 1, am);
	assert_true(align_tf_max_alpha(tf) == (double)am);
	assert_int_equal(align_tf_empty(tf, -5, 0), 1);
	assert_int_equal(align_tf_empty(tf, -5, 0.001), 0);
	align_tf_destroy(tf);

	/* vmin == vmax: a step. */
	AOK(align_tf_ramp(&tf, 3, 3));
	expect_rgba(tf, 2.999, 0, 0, 0, 0);
	expect_rgba(tf, 3, 1, 1, 1, am);
	expect_rgba(tf, 4, 1, 1, 1, am);
	align_tf_destroy(tf);

	assert_int_equal(align_tf_ramp(NULL, 0, 1), ALIGN_EINVAL);
	assert_int_equal(align_tf_ramp(&tf, 1, 0), ALIGN_ERANGE);
	assert_int_equal(align_tf_ramp(&tf, NAN, 1), ALIGN_ERANGE);
	assert_int_equal(align_tf_ramp(&tf, 0, INFINITY), ALIGN_ERANGE);
}

static void test_tf_read(void **state)
{
	(void)state;
	char path[] = "/tmp/align-tf-XXXXXX";
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	const char text[] = "# ramp\n0 0 0 0 0\n255 1 1 1 0.5\n";
	assert_int_equal(write(fd, text, sizeof text - 1), sizeof text - 1);
	close(fd);
	align_tf *tf = NULL;
	align_error err = {0, ""};
	AOK(align_tf_read(path, &tf, &err));
	assert_int_equal(align_tf_points(tf), 2);
	align_tf_destroy(tf);

	/* Parse errors name the file and the line. */
	FILE *fp = fopen(path, "w");
	assert_non_null(fp);
	fputs("0 0 0 0 0\n1 2 0 0 0\n", fp);
	fclose(fp);
	assert_int_equal(align_tf_read(path, &tf, &err), ALIGN_ERANGE);
	assert_non_null(strstr(err.msg, path));
	assert_non_null(strstr(err.msg, "line 2"));
	unlink(path);

	assert_int_equal(align_tf_read(path, &tf, &err), ALIGN_EIO);
	assert_non_null(strstr(err.msg, path));
	assert_int_equal(align_tf_read("/", &tf, &err), ALIGN_EUNSUPPORTED); /* a directory */
	assert_int_equal(align_tf_read(NULL, &tf, &err), ALIGN_EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tf_parse_good),
		cmocka_unit_test(test_tf_parse_bad),
		cmocka_unit_test(test_tf_parse_limit),
		cmocka_unit_test(test_tf_eval),
		cmocka_unit_test(test_tf_empty),
		cmocka_unit_test(test_tf_ramp),
		cmocka_unit_test(test_tf_read),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
