/* In-memory volumes and voxel types. */
#include <math.h>
#include "testutil.h"

static void test_types(void **state)
{
	(void)state;
	static const struct { int type; size_t size; const char *name; } t[] = {
		{ALIGN_U8, 1, "u8"}, {ALIGN_U16, 2, "u16"},
		{ALIGN_I16, 2, "i16"}, {ALIGN_F32, 4, "f32"},
	};
	for (size_t i = 0; i < 4; i++) {
		int ty = 0;
		assert_int_equal(align_type_size(t[i].type), t[i].size);
		assert_string_equal(align_type_name(t[i].type), t[i].name);
		AOK(align_type_parse(t[i].name, &ty));
		assert_int_equal(ty, t[i].type);
	}
	assert_int_equal(align_type_size(0), 0);
	assert_int_equal(align_type_size(5), 0);
	assert_null(align_type_name(0));
	assert_null(align_type_name(99));
}

static void test_type_parse_nrrd(void **state)
{
	(void)state;
	static const struct { const char *s; int type; } ok[] = {
		{"uchar", ALIGN_U8}, {"unsigned char", ALIGN_U8},
		{"  Unsigned   CHAR ", ALIGN_U8}, {"uint8", ALIGN_U8},
		{"uint8_t", ALIGN_U8}, {"ushort", ALIGN_U16},
		{"unsigned short", ALIGN_U16}, {"unsigned short int", ALIGN_U16},
		{"uint16", ALIGN_U16}, {"uint16_t", ALIGN_U16},
		{"short", ALIGN_I16}, {"short int", ALIGN_I16},
		{"signed short", ALIGN_I16}, {"signed short int", ALIGN_I16},
		{"int16", ALIGN_I16}, {"int16_t", ALIGN_I16}, {"float", ALIGN_F32},
	};
	for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
		int ty = -1;
		AOK(align_type_parse(ok[i].s, &ty));
		assert_int_equal(ty, ok[i].type);
	}
	static const char *const unsup[] = {
		"double", "int", "uint32", "signed char", "int8", "long long",
		"uint64", "block",
	};
	for (size_t i = 0; i < sizeof unsup / sizeof unsup[0]; i++) {
		int ty = -1;
		assert_int_equal(align_type_parse(unsup[i], &ty), ALIGN_EUNSUPPORTED);
		assert_int_equal(ty, -1);
	}
	int ty = -1;
	assert_int_equal(align_type_parse("u9", &ty), ALIGN_EINVAL);
	assert_int_equal(align_type_parse("", &ty), ALIGN_EINVAL);
	assert_int_equal(align_type_parse("unsigned chars", &ty), ALIGN_EINVAL);
	assert_int_equal(align_type_parse(
		"a very long name that does not fit any buffer at all", &ty),
		ALIGN_EINVAL);
	assert_int_equal(align_type_parse(NULL, &ty), ALIGN_EINVAL);
	assert_int_equal(align_type_parse("u8", NULL), ALIGN_EINVAL);
	assert_int_equal(ty, -1);
}

static void test_create(void **state)
{
	(void)state;
	align_volume *v = NULL;
	AOK(align_volume_create(&v, 3, 4, 5, ALIGN_I16));
	assert_int_equal(v->nx, 3);
	assert_int_equal(v->ny, 4);
	assert_int_equal(v->nz, 5);
	assert_int_equal(v->type, ALIGN_I16);
	assert_true(v->sx == 1.0 && v->sy == 1.0 && v->sz == 1.0);
	assert_int_equal(align_volume_bytes(v), 3 * 4 * 5 * 2);
	const unsigned char *b = v->data;
	for (size_t i = 0; i < align_volume_bytes(v); i++)
		assert_int_equal(b[i], 0);
	align_volume_destroy(v);
	align_volume_destroy(NULL);
	assert_int_equal(align_volume_bytes(NULL), 0);
}

static void test_create_errors(void **state)
{
	(void)state;
	align_volume *v = (align_volume *)&v; /* must stay untouched */
	align_volume *const sentinel = v;
	assert_int_equal(align_volume_create(NULL, 1, 1, 1, ALIGN_U8), ALIGN_EINVAL);
	assert_int_equal(align_volume_create(&v, 1, 1, 1, 0), ALIGN_EINVAL);
	assert_int_equal(align_volume_create(&v, 1, 1, 1, 7), ALIGN_EINVAL);
	assert_int_equal(align_volume_create(&v, 0, 1, 1, ALIGN_U8), ALIGN_EDIMS);
	assert_int_equal(align_volume_create(&v, 1, 0, 1, ALIGN_U8), ALIGN_EDIMS);
	assert_int_equal(align_volume_create(&v, 1, 1, 0, ALIGN_U8), ALIGN_EDIMS);
	assert_int_equal(align_volume_create(&v, ((size_t)1 << 30) + 1, 1, 1,
	                                     ALIGN_U8), ALIGN_EDIMS);
	assert_int_equal(align_volume_create(&v, SIZE_MAX, SIZE_MAX, 2, ALIGN_U8),
	                 ALIGN_EOVERFLOW);
	if (sizeof(size_t) >= 8) {
		size_t m = (size_t)1 << 30; /* 2^90 voxels */
		assert_int_equal(align_volume_create(&v, m, m, m, ALIGN_U8),
		                 ALIGN_EOVERFLOW);
	}
	assert_ptr_equal(v, sentinel);
}

static void test_get_set(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_volume_create(&v, 2, 3, 4, ALIGN_U8));
	align_volume_set(v, 1, 2, 3, 7);
	assert_int_equal(((uint8_t *)v->data)[1 + 2 * (2 + 3 * 3)], 7);
	assert_true(align_volume_get(v, 1, 2, 3) == 7.0);
	align_volume_set(v, 0, 0, 0, 300);
	assert_true(align_volume_get(v, 0, 0, 0) == 255.0);
	align_volume_set(v, 0, 0, 0, -3);
	assert_true(align_volume_get(v, 0, 0, 0) == 0.0);
	align_volume_set(v, 0, 0, 0, 2.5);
	assert_true(align_volume_get(v, 0, 0, 0) == 3.0);
	align_volume_set(v, 0, 0, 0, 2.49);
	assert_true(align_volume_get(v, 0, 0, 0) == 2.0);
	align_volume_set(v, 0, 0, 0, NAN);
	assert_true(align_volume_get(v, 0, 0, 0) == 0.0);
	align_volume_set(v, 0, 0, 0, INFINITY);
	assert_true(align_volume_get(v, 0, 0, 0) == 255.0);
	align_volume_set(v, 2, 0, 0, 9); /* out of range: ignored */
	assert_true(isnan(align_volume_get(v, 2, 0, 0)));
	assert_true(isnan(align_volume_get(v, 0, 3, 0)));
	assert_true(isnan(align_volume_get(v, 0, 0, 4)));
	assert_true(isnan(align_volume_get(NULL, 0, 0, 0)));
	align_volume_set(NULL, 0, 0, 0, 1);
	align_volume_destroy(v);

	AOK(align_volume_create(&v, 2, 2, 2, ALIGN_I16));
	align_volume_set(v, 1, 1, 1, -40000);
	assert_true(align_volume_get(v, 1, 1, 1) == -32768.0);
	align_volume_set(v, 1, 1, 1, 40000);
	assert_true(align_volume_get(v, 1, 1, 1) == 32767.0);
	align_volume_set(v, 1, 1, 1, -2.5);
	assert_true(align_volume_get(v, 1, 1, 1) == -3.0);
	align_volume_set(v, 1, 1, 1, -1e300);
	assert_true(align_volume_get(v, 1, 1, 1) == -32768.0);
	align_volume_destroy(v);

	AOK(align_volume_create(&v, 2, 2, 2, ALIGN_U16));
	align_volume_set(v, 0, 1, 0, 65535.4);
	assert_true(align_volume_get(v, 0, 1, 0) == 65535.0);
	align_volume_set(v, 0, 1, 0, 1e9);
	assert_true(align_volume_get(v, 0, 1, 0) == 65535.0);
	align_volume_destroy(v);

	AOK(align_volume_create(&v, 2, 2, 2, ALIGN_F32));
	align_volume_set(v, 1, 0, 1, 0.1);
	assert_true(align_volume_get(v, 1, 0, 1) == (double)0.1f);
	align_volume_set(v, 1, 0, 1, -1e300);
	assert_true(isinf(align_volume_get(v, 1, 0, 1)));
	align_volume_set(v, 1, 0, 1, NAN);
	assert_true(isnan(align_volume_get(v, 1, 0, 1)));
	align_volume_destroy(v);
}

static void test_range(void **state)
{
	(void)state;
	align_volume *v;
	double lo = 0, hi = 0;
	AOK(align_volume_create(&v, 4, 1, 1, ALIGN_F32));
	float *f = v->data;
	f[0] = NAN;
	f[1] = -2.5f;
	f[2] = INFINITY;
	f[3] = 7.0f;
	AOK(align_volume_range(v, &lo, &hi));
	assert_true(lo == -2.5 && hi == 7.0);
	AOK(align_volume_range(v, NULL, NULL));
	f[1] = f[3] = NAN;
	lo = hi = 42;
	assert_int_equal(align_volume_range(v, &lo, &hi), ALIGN_ERANGE);
	assert_true(lo == 42 && hi == 42);
	align_volume_destroy(v);
	assert_int_equal(align_volume_range(NULL, &lo, &hi), ALIGN_EINVAL);

	AOK(align_volume_create(&v, 3, 1, 1, ALIGN_I16));
	((int16_t *)v->data)[1] = -5;
	((int16_t *)v->data)[2] = 9;
	AOK(align_volume_range(v, &lo, &hi));
	assert_true(lo == -5 && hi == 9);
	align_volume_destroy(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_types),
		cmocka_unit_test(test_type_parse_nrrd),
		cmocka_unit_test(test_create),
		cmocka_unit_test(test_create_errors),
		cmocka_unit_test(test_get_set),
		cmocka_unit_test(test_range),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
