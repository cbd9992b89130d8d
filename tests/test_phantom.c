/* Phantoms: shapes, types and known values. */
#include <math.h>
#include "testutil.h"

static uint8_t u8_at(const align_volume *v, size_t x, size_t y, size_t z)
{
	return ((const uint8_t *)v->data)[x + v->nx * (y + v->ny * z)];
}

static void test_kinds(void **state)
{
	(void)state;
	const char *const *k = align_phantom_kinds();
	size_t n = 0;
	for (; k[n]; n++) {
		align_volume *v;
		align_error e;
		AOK(align_phantom(&v, k[n], 6, &e));
		assert_int_equal(v->nx, 6);
		assert_int_equal(v->ny, 6);
		assert_int_equal(v->nz, 6);
		assert_int_equal(v->type, strcmp(k[n], "marschner-lobb") == 0
		                          ? ALIGN_F32 : ALIGN_U8);
		assert_true(v->sx == 1 && v->sy == 1 && v->sz == 1);
		align_volume_destroy(v);
	}
	assert_int_equal(n, 6);
}

static void test_errors(void **state)
{
	(void)state;
	align_volume *v = NULL;
	align_error e;
	assert_int_equal(align_phantom(&v, "teapot", 8, &e), ALIGN_EINVAL);
	assert_non_null(strstr(e.msg, "teapot"));
	for (const char *const *k = align_phantom_kinds(); *k; k++)
		assert_non_null(strstr(e.msg, *k));
	assert_int_equal(align_phantom(&v, NULL, 8, &e), ALIGN_EINVAL);
	assert_int_equal(align_phantom(NULL, "dot", 8, &e), ALIGN_EINVAL);
	assert_int_equal(align_phantom(&v, "dot", 0, &e), ALIGN_EDIMS);
	if (sizeof(size_t) >= 8) /* n^3 > 2^64 */
		assert_int_equal(align_phantom(&v, "dot", (size_t)1 << 30, &e),
		                 ALIGN_EOVERFLOW);
	assert_int_equal(align_phantom(&v, "dot", SIZE_MAX / 2, &e),
	                 ALIGN_EOVERFLOW);
	assert_null(v);
}

static void test_marschner_lobb(void **state)
{
	(void)state;
	/*
	 * By hand: at the origin r = 0, so rho = cos(2 pi 6 cos 0) = cos(12 pi)
	 * = 1 and f = (1 - sin 0 + 0.25 (1 + 1)) / (2 * 1.25) = 1.5 / 2.5 = 0.6.
	 * z = 1: (1 - 1 + 0.5) / 2.5 = 0.2; z = -1: (2 + 0.5) / 2.5 = 1.
	 * r = 1 (cos(pi/2) = 0, rho = 1): 0.6 again.  Where
	 * cos(pi r / 2) = 1/12, rho = cos(pi) = -1 and f = 1 / 2.5 = 0.4.
	 */
	assert_true(fabs(align_marschner_lobb(0, 0, 0) - 0.6) < 1e-12);
	assert_true(fabs(align_marschner_lobb(0, 0, 1) - 0.2) < 1e-12);
	assert_true(fabs(align_marschner_lobb(0, 0, -1) - 1.0) < 1e-12);
	assert_true(fabs(align_marschner_lobb(1, 0, 0) - 0.6) < 1e-12);
	assert_true(fabs(align_marschner_lobb(0.6, 0.8, 0) - 0.6) < 1e-12);
	double r = 2 / 3.14159265358979323846 * acos(1.0 / 12);
	assert_true(fabs(align_marschner_lobb(0, r, 0) - 0.4) < 1e-12);

	align_volume *v;
	align_error e;
	AOK(align_phantom(&v, "marschner-lobb", 5, &e));
	assert_true(align_volume_get(v, 2, 2, 2) == (double)0.6f);
	assert_true(align_volume_get(v, 2, 2, 4) == (double)0.2f);
	assert_true(align_volume_get(v, 2, 2, 0) == 1.0);
	assert_true(align_volume_get(v, 4, 2, 2) == (double)(float)align_marschner_lobb(1, 0, 0));
	align_volume_destroy(v);

	AOK(align_phantom(&v, "marschner-lobb", 1, &e)); /* the centre */
	assert_true(align_volume_get(v, 0, 0, 0) == (double)0.6f);
	align_volume_destroy(v);

	double lo, hi;
	AOK(align_phantom(&v, "marschner-lobb", 41, &e));
	AOK(align_volume_range(v, &lo, &hi));
	assert_true(lo >= 0 && hi <= 1 && hi - lo > 0.9);
	align_volume_destroy(v);
}

static void test_sphere(void **state)
{
	(void)state;
	align_volume *v;
	align_error e;
	size_t n = 32, full = 0;
	AOK(align_phantom(&v, "sphere", n, &e));
	assert_int_equal(u8_at(v, 16, 16, 16), 255);
	assert_int_equal(u8_at(v, 15, 15, 15), 255);
	assert_int_equal(u8_at(v, 0, 0, 0), 0);
	assert_int_equal(u8_at(v, 31, 16, 16), 0); /* 15.5 from the centre */
	/* centre 15.5: (27, 16, 16) is 11.52 away, inside R - 1/2 = 12.3; (28, 16,
	 * 16) is 12.52 away, on the edge: 255 * (12.8 + 0.5 - 12.52) = 199. */
	assert_int_equal(u8_at(v, 27, 16, 16), 255);
	assert_int_equal(u8_at(v, 28, 16, 16), 199);
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < n; y++)
			for (size_t x = 0; x < n; x++) {
				assert_int_equal(u8_at(v, x, y, z), u8_at(v, n - 1 - x, y, z));
				assert_int_equal(u8_at(v, x, y, z), u8_at(v, y, z, x));
				full += u8_at(v, x, y, z) == 255;
			}
	/* About the ball's volume, 4/3 pi 12.8^3 = 8785. */
	assert_true(full > 7500 && full < 9000);
	align_volume_destroy(v);
}

static void test_seam(void **state)
{
	(void)state;
	align_volume *v;
	align_error e;
	size_t n = 16;
	AOK(align_phantom(&v, "seam", n, &e));
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < n; y++)
			for (size_t x = 0; x < n; x++)
				assert_int_equal(u8_at(v, x, y, z),
				                 x == 0 || x == n - 1 ? 255 : 0);
	align_volume_destroy(v);
	AOK(align_phantom(&v, "seam", 1, &e));
	assert_int_equal(u8_at(v, 0, 0, 0), 255);
	align_volume_destroy(v);
}

static void test_checker(void **state)
{
	(void)state;
	align_volume *v;
	align_error e;
	size_t n = 16, bright = 0;
	AOK(align_phantom(&v, "checker", n, &e)); /* blocks of 2 */
	assert_int_equal(u8_at(v, 0, 0, 0), 0);
	assert_int_equal(u8_at(v, 1, 1, 1), 0);
	assert_int_equal(u8_at(v, 2, 0, 0), 255);
	assert_int_equal(u8_at(v, 2, 2, 0), 0);
	assert_int_equal(u8_at(v, 2, 2, 2), 255);
	assert_int_equal(u8_at(v, 15, 0, 0), 255);
	for (size_t i = 0; i < n * n * n; i++)
		bright += ((uint8_t *)v->data)[i] == 255;
	assert_int_equal(bright, n * n * n / 2);
	align_volume_destroy(v);
	AOK(align_phantom(&v, "checker", 5, &e)); /* blocks of 1 */
	assert_int_equal(u8_at(v, 1, 0, 0), 255);
	assert_int_equal(u8_at(v, 1, 1, 0), 0);
	align_volume_destroy(v);
}

static void test_dot(void **state)
{
	(void)state;
	static const size_t sizes[] = {1, 7, 8};
	for (size_t s = 0; s < 3; s++) {
		align_volume *v;
		align_error e;
		size_t n = sizes[s], nonzero = 0;
		AOK(align_phantom(&v, "dot", n, &e));
		for (size_t i = 0; i < n * n * n; i++)
			nonzero += ((uint8_t *)v->data)[i] != 0;
		assert_int_equal(nonzero, 1);
		assert_int_equal(u8_at(v, n / 2, n / 2, n / 2), 255);
		align_volume_destroy(v);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kinds),
		cmocka_unit_test(test_errors),
		cmocka_unit_test(test_marschner_lobb),
		cmocka_unit_test(test_sphere),
		cmocka_unit_test(test_seam),
		cmocka_unit_test(test_checker),
		cmocka_unit_test(test_dot),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
