/* Angle-stream lines: align_angles_parse_line(). */
#include <math.h>
#include "testutil.h"

static const align_view_angles sentinel = {-1234.5, -1234.5, -1234.5};

/* Parse line, expecting a frame line with the given angles. */
static void expect_angles(const char *line, double yaw, double pitch,
                          double roll)
{
	align_view_angles a = sentinel;
	align_error err = {0, ""};
	int rc = align_angles_parse_line(line, &a, &err);
	if (rc != 1)
		fail_msg("'%s' -> %d (%s)", line, rc, err.msg);
	assert_true(a.yaw == yaw);
	assert_true(a.pitch == pitch);
	assert_true(a.roll == roll);
}

/* Parse line, expecting code (0: skipped line) and out left untouched. */
static void expect_code(const char *line, int code, const char *needle)
{
	align_view_angles a = sentinel;
	align_error err = {0, ""};
	int rc = align_angles_parse_line(line, &a, &err);
	if (rc != code)
		fail_msg("'%s' -> %d (%s), expected %d", line, rc, err.msg, code);
	assert_memory_equal(&a, &sentinel, sizeof a);
	if (code < 0) {
		assert_int_equal(err.code, code);
		if (!strstr(err.msg, needle))
			fail_msg("'%s': message '%s' lacks '%s'", line, err.msg,
			         needle);
	}
}

static void test_angles_good(void **state)
{
	(void)state;
	expect_angles("10", 10, 0, 0);
	expect_angles("10 20", 10, 20, 0);
	expect_angles("10 20 30", 10, 20, 30);
	expect_angles("  -5.5\t+2e1   7  ", -5.5, 20, 7);
	expect_angles("10 20 30\n", 10, 20, 30);
	expect_angles("10 20 30\r\n", 10, 20, 30);
	expect_angles("1 2\r", 1, 2, 0);
	expect_angles("45 # turn to the boundary", 45, 0, 0);
	expect_angles("45#no space before the comment", 45, 0, 0);
	expect_angles("0 90 0", 0, 90, 0);
	expect_angles("0 -90", 0, -90, 0);
	expect_angles("-0", -0.0, 0, 0);
	expect_angles(".5 5. 1e-3", 0.5, 5, 1e-3);
	/* Yaw and roll are any finite number; the core reduces yaw. */
	expect_angles("1e300 0 -1e300", 1e300, 0, -1e300);
	expect_angles("725.25", 725.25, 0, 0);
}

static void test_angles_skipped(void **state)
{
	(void)state;
	expect_code("", 0, NULL);
	expect_code("   \t ", 0, NULL);
	expect_code("\n", 0, NULL);
	expect_code("\r\n", 0, NULL);
	expect_code("# yaw pitch roll", 0, NULL);
	expect_code("   # 1 2 3", 0, NULL);
	expect_code("#", 0, NULL);
}

static void test_angles_bad(void **state)
{
	(void)state;
	expect_code("abc", ALIGN_EFORMAT, "yaw 'abc' is not a number");
	expect_code("10 x", ALIGN_EFORMAT, "column 4: pitch 'x'");
	expect_code("10abc", ALIGN_EFORMAT, "junk 'abc' after yaw");
	expect_code("10,5", ALIGN_EFORMAT, "junk ',5'");
	expect_code("1e", ALIGN_EFORMAT, "junk 'e'");
	expect_code("--1", ALIGN_EFORMAT, "not a number");
	expect_code(".", ALIGN_EFORMAT, "not a number");
	expect_code("+", ALIGN_EFORMAT, "not a number");
	expect_code("0x10", ALIGN_EFORMAT, "not a number");
	expect_code("10 20 30 40", ALIGN_EFORMAT, "more than 3 numbers");
	expect_code("nan", ALIGN_EANGLE, "yaw 'nan' is not finite");
	expect_code("NaN 0 0", ALIGN_EANGLE, "not finite");
	expect_code("10 inf", ALIGN_EANGLE, "pitch 'inf' is not finite");
	expect_code("0 0 -Infinity", ALIGN_EANGLE, "roll");
	expect_code("1e999", ALIGN_EANGLE, "not finite");
	expect_code("0 91", ALIGN_ERANGE, "pitch 91");
	expect_code("0 -90.0001 0", ALIGN_ERANGE, "outside [-90, 90]");
	/* NaN is reported as such, not as a range error. */
	expect_code("0 nan", ALIGN_EANGLE, "pitch");
}

static void test_angles_args(void **state)
{
	(void)state;
	align_view_angles a;
	assert_int_equal(align_angles_parse_line(NULL, &a, NULL), ALIGN_EINVAL);
	assert_int_equal(align_angles_parse_line("1", NULL, NULL), ALIGN_EINVAL);
	/* err is optional. */
	assert_int_equal(align_angles_parse_line("x", &a, NULL), ALIGN_EFORMAT);
}

/* A program in a decimal-comma locale: test_locale.c, which makes one. */

/* Random garbage, biased toward the characters that matter, never crashes
 * and always gets a defined answer. */
static void test_angles_garbage(void **state)
{
	(void)state;
	static const char alphabet[] = "0123456789.+-eE #\t\r\nnaifNAIFx,";
	uint64_t seed = 0x5eed5eedULL;
	char line[64];
	int counts[3] = {0, 0, 0};
	for (int t = 0; t < 5000; t++) {
		size_t n = (size_t)(tu_rand(&seed) % 40);
		for (size_t i = 0; i < n; i++) {
			uint64_t r = tu_rand(&seed);
			line[i] = (r & 7) == 0 ? (char)(1 + (r >> 8) % 255) :
			          alphabet[(r >> 8) % (sizeof alphabet - 1)];
		}
		line[n] = '\0';
		align_view_angles a = sentinel;
		align_error err = {0, ""};
		int rc = align_angles_parse_line(line, &a, &err);
		if (rc == 1) {
			assert_true(isfinite(a.yaw) && isfinite(a.roll));
			assert_true(fabs(a.pitch) <= 90);
			counts[1]++;
		} else if (rc == 0) {
			assert_memory_equal(&a, &sentinel, sizeof a);
			counts[0]++;
		} else {
			assert_true(rc == ALIGN_EFORMAT || rc == ALIGN_EANGLE ||
			            rc == ALIGN_ERANGE);
			assert_int_equal(err.code, rc);
			assert_true(err.msg[0] != '\0');
			assert_memory_equal(&a, &sentinel, sizeof a);
			counts[2]++;
		}
	}
	/* The generator must reach every outcome, or the loop tests little. */
	assert_true(counts[0] > 0 && counts[1] > 0 && counts[2] > 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_angles_good),
		cmocka_unit_test(test_angles_skipped),
		cmocka_unit_test(test_angles_bad),
		cmocka_unit_test(test_angles_args),
		cmocka_unit_test(test_angles_garbage),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
