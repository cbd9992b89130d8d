/* Sectors, slopes and discrete line patterns: exact where they must be. */
#include <math.h>
#include "testutil.h"

static void test_sector_boundaries_exact(void **state)
{
	(void)state;
	static const struct { double yaw; int sector; double slope; } cases[] = {
		{0, 0, 0}, {45, 0, 1}, {-45, 0, -1}, {90, 1, 0}, {135, 2, -1},
		{180, 2, 0}, {-180, 2, 0}, {225, 2, 1}, {-135, 2, 1}, {270, 3, 0},
		{315, 0, -1}, {360, 0, 0}, {-720, 0, 0}, {1e9, 3, 0 /* -80: not exact */},
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		int sec;
		double s;
		AOK(align_yaw_sector(cases[i].yaw, &sec, &s));
		assert_int_equal(sec, cases[i].sector);
		if (cases[i].yaw != 1e9)
			assert_true(s == cases[i].slope); /* exactly, not nearly */
	}
	/* 1e9 = 2777778 * 360 - 80: cot(-80 deg) */
	double s;
	AOK(align_yaw_sector(1e9, NULL, &s));
	assert_true(fabs(s - 1.0 / tan(-80.0 * M_PI / 180.0)) < 1e-12);
}

static void test_sector_near_boundaries(void **state)
{
	(void)state;
	int sec;
	double s;
	AOK(align_yaw_sector(45 - 1e-12, &sec, &s));
	assert_int_equal(sec, 0);
	assert_true(s < 1.0 && s > 0.999999);
	AOK(align_yaw_sector(45 + 1e-12, &sec, &s));
	assert_int_equal(sec, 1);
	assert_true(s < 1.0 && s > 0.999999);
	AOK(align_yaw_sector(-45 - 1e-12, &sec, &s));
	assert_int_equal(sec, 3);
	assert_true(s > -1.0 && s < -0.999999);
	AOK(align_yaw_sector(135 - 1e-12, &sec, &s));
	assert_int_equal(sec, 1);
	assert_true(s > -1.0 && s < -0.999999);
	/* The smallest steps away from 0 keep the zero pattern's sector. */
	AOK(align_yaw_sector(-1e-300, &sec, &s));
	assert_int_equal(sec, 0);
}

static void test_sector_rejects_nonfinite(void **state)
{
	(void)state;
	int sec = 7;
	assert_int_equal(align_yaw_sector(NAN, &sec, NULL), ALIGN_EANGLE);
	assert_int_equal(align_yaw_sector(INFINITY, NULL, NULL), ALIGN_EANGLE);
	assert_int_equal(align_yaw_sector(-INFINITY, NULL, NULL), ALIGN_EANGLE);
	assert_int_equal(sec, 7); /* outputs untouched on error */
}

static void test_pattern_diagonal(void **state)
{
	(void)state;
	for (size_t ext = 1; ext <= 9; ext++) {
		size_t n = ext + 3;
		int32_t P[16];
		AOK(align_pattern(n, ext, 1.0, P));
		for (size_t k = 0; k < n; k++)
			assert_int_equal(P[k], (int32_t)k - (int32_t)((ext - 1) / 2));
		AOK(align_pattern(n, ext, -1.0, P));
		for (size_t k = 0; k < n; k++)
			assert_int_equal(P[k], (int32_t)(ext / 2) - (int32_t)k);
		AOK(align_pattern(n, ext, 0.0, P));
		for (size_t k = 0; k < n; k++)
			assert_int_equal(P[k], 0);
	}
}

/* The pattern through tan() of 45 degrees must still be the diagonal. */
static void test_pattern_at_45_via_yaw(void **state)
{
	(void)state;
	double yaws[] = {45, -45, 135, 225, 315, 405, -315, 45 + 360 * 1000.0};
	for (size_t i = 0; i < sizeof yaws / sizeof yaws[0]; i++) {
		double s;
		AOK(align_yaw_sector(yaws[i], NULL, &s));
		assert_true(fabs(s) == 1.0);
		int32_t P[256];
		AOK(align_pattern(256, 256, s, P));
		for (size_t k = 1; k < 256; k++)
			assert_int_equal(P[k] - P[k - 1], (int32_t)s);
	}
}

static void test_pattern_connected_and_centred(void **state)
{
	(void)state;
	uint64_t seed = 42;
	int32_t P[301];
	for (int it = 0; it < 2000; it++) {
		double s = 2 * tu_unit(&seed) - 1;
		size_t ext = 1 + tu_rand(&seed) % 300, n = ext + tu_rand(&seed) % 2;
		AOK(align_pattern(n, ext, s, P));
		for (size_t k = 1; k < n; k++) {
			int32_t step = P[k] - P[k - 1];
			assert_true(step == 0 || step == (s > 0 ? 1 : -1));
		}
		/* Centred: within half a voxel of the continuous line. */
		for (size_t k = 0; k < n; k++) {
			double exact = ((double)k - (double)(ext - 1) / 2) * s;
			assert_true(fabs(P[k] - exact) <= 0.5 + 1e-9);
		}
	}
}

static void test_pattern_rejects(void **state)
{
	(void)state;
	int32_t P[4];
	assert_int_equal(align_pattern(4, 4, 1.0000001, P), ALIGN_EINVAL);
	assert_int_equal(align_pattern(4, 4, NAN, P), ALIGN_EINVAL);
	assert_int_equal(align_pattern(0, 0, 0, P), ALIGN_EINVAL);
	assert_int_equal(align_pattern(4, 5, 0, P), ALIGN_EINVAL);
	assert_int_equal(align_pattern(4, 4, 0, NULL), ALIGN_EINVAL);
	AOK(align_pattern(1, 1, 1.0, P));
	assert_int_equal(P[0], 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_sector_boundaries_exact),
		cmocka_unit_test(test_sector_near_boundaries),
		cmocka_unit_test(test_sector_rejects_nonfinite),
		cmocka_unit_test(test_pattern_diagonal),
		cmocka_unit_test(test_pattern_at_45_via_yaw),
		cmocka_unit_test(test_pattern_connected_and_centred),
		cmocka_unit_test(test_pattern_rejects),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
