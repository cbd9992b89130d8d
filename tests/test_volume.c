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
	/* File sample types have names but are no volume's type. */
	static const struct { int type; const char *name; } f[] = {
		{ALIGN_I8, "i8"}, {ALIGN_I32, "i32"}, {ALIGN_U32, "u32"}, {ALIGN_F64, "f64"},
	};
	for (size_t i = 0; i < 4; i++) {
		int ty = -1;
		assert_string_equal(align_type_name(f[i].type), f[i].name);
		assert_int_equal(align_type_size(f[i].type), 0);
		assert_int_equal(align_type_parse(f[i].name, &ty), ALIGN_EUNSUPPORTED);
		assert_int_equal(ty, -1);
	}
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
	assert_true(v->ox == 0.0 && v->oy == 0.0 && v->oz == 0.0);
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


static void test_from_samples(void **state)
{
	(void)state;
	align_volume *v = (align_volume *)&v, *const sentinel = v;
	align_error e;

	static const uint16_t u16[4] = {0, 1, 65535, 7};
	AOK(align_volume_from_samples(&v, 2, 2, 1, ALIGN_U16, u16, 1, 0, &e));
	assert_int_equal(v->type, ALIGN_U16);
	assert_memory_equal(v->data, u16, sizeof u16);
	assert_int_equal(e.code, 0);
	assert_string_equal(e.msg, "");
	align_volume_destroy(v);

	static const int8_t i8[2] = {-128, 127};
	AOK(align_volume_from_samples(&v, 1, 2, 1, ALIGN_I8, i8, 1, 0, &e));
	assert_int_equal(v->type, ALIGN_I16);
	assert_true(align_volume_get(v, 0, 0, 0) == -128 && align_volume_get(v, 0, 1, 0) == 127);
	assert_string_equal(e.msg, "i8 -> i16: exact");
	align_volume_destroy(v);

	static const int32_t i32[2] = {16777217, -16777216};
	AOK(align_volume_from_samples(&v, 2, 1, 1, ALIGN_I32, i32, 1, 0, &e));
	assert_int_equal(v->type, ALIGN_F32);
	assert_true(align_volume_get(v, 0, 0, 0) == 16777216.0);
	assert_string_equal(e.msg, "i32 -> f32: 1 of 2 values rounded");
	align_volume_destroy(v);

	/* A slope makes f32, computed in double and rounded once. */
	static const int16_t i16[3] = {-2, 0, 1000};
	AOK(align_volume_from_samples(&v, 3, 1, 1, ALIGN_I16, i16, 0.5, 10, &e));
	assert_int_equal(v->type, ALIGN_F32);
	assert_true(align_volume_get(v, 0, 0, 0) == 9 && align_volume_get(v, 2, 0, 0) == 510);
	assert_string_equal(e.msg, "i16 * 0.5 + 10 -> f32: exact");
	align_volume_destroy(v);

	static const double f64[2] = {0.1, 3e38 * 10};
	AOK(align_volume_from_samples(&v, 1, 1, 2, ALIGN_F64, f64, 1, 0, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == (double)0.1f);
	assert_true(isinf(align_volume_get(v, 0, 0, 1)));
	align_volume_destroy(v);

	v = sentinel;
	assert_int_equal(align_volume_from_samples(&v, 1, 1, 1, 99, f64, 1, 0, &e), ALIGN_EINVAL);
	assert_int_equal(align_volume_from_samples(&v, 1, 1, 1, ALIGN_F64, NULL, 1, 0, &e),
	                 ALIGN_EINVAL);
	assert_int_equal(align_volume_from_samples(&v, 1, 1, 1, ALIGN_F64, f64, NAN, 0, &e),
	                 ALIGN_EINVAL);
	assert_non_null(strstr(e.msg, "finite"));
	assert_int_equal(align_volume_from_samples(&v, 0, 1, 1, ALIGN_F64, f64, 1, 0, &e),
	                 ALIGN_EDIMS);
	assert_ptr_equal(v, sentinel);
}

static void test_orient(void **state)
{
	(void)state;
	align_volume *v;
	align_error e;
	/* 2 x 3 x 1, index x along world -y (spacing 2), index y along +x
	 * (spacing 0.5), z along +z. */
	AOK(align_volume_create(&v, 2, 3, 1, ALIGN_U8));
	for (size_t i = 0; i < 6; i++)
		((uint8_t *)v->data)[i] = (uint8_t)(i + 1);
	const double dir[9] = {0, -2, 0, 0.5, 0, 0, 0, 0, 3};
	const double origin[3] = {10, 20, 30};
	AOK(align_volume_orient(v, dir, origin, 0, &e));
	assert_string_equal(e.msg, "");
	assert_int_equal(v->nx, 3);
	assert_int_equal(v->ny, 2);
	assert_true(v->sx == 0.5 && v->sy == 2 && v->sz == 3);
	assert_true(v->ox == 10 && v->oy == 18 && v->oz == 30);
	/* New (x, y) is old (y, 1 - x). */
	for (size_t x = 0; x < 3; x++)
		for (size_t y = 0; y < 2; y++)
			assert_true(align_volume_get(v, x, y, 0) == (double)(1 + (1 - y) + 2 * x));

	/* Errors leave the volume as it was. */
	align_volume before = *v;
	const double zero[9] = {1, 0, 0, 0, 0, 0, 0, 0, 1};
	const double tilt[9] = {1, 0, 0, 0, 1, 0, 0, 0.1, 1};
	const double bad_origin[3] = {0, NAN, 0};
	assert_int_equal(align_volume_orient(v, zero, NULL, 0, &e), ALIGN_EINVAL);
	assert_non_null(strstr(e.msg, "axis 1: direction (0,0,0) is zero"));
	assert_int_equal(align_volume_orient(v, tilt, NULL, 0, &e), ALIGN_EUNSUPPORTED);
	assert_non_null(strstr(e.msg, "axis 2: direction (0,0.1,1) is oblique"));
	assert_int_equal(align_volume_orient(v, dir, bad_origin, 0, &e), ALIGN_EINVAL);
	assert_int_equal(align_volume_orient(NULL, dir, NULL, 0, &e), ALIGN_EINVAL);
	assert_int_equal(align_volume_orient(v, NULL, NULL, 0, &e), ALIGN_EINVAL);
	assert_memory_equal(v, &before, sizeof before);

	/* Ignored: lengths, stored order, the origin as given, a note. */
	AOK(align_volume_orient(v, tilt, NULL, ALIGN_IGNORE_ORIENTATION, &e));
	assert_true(v->sx == 1 && v->sz == sqrt(1.01) && v->ox == 0);
	assert_ptr_equal(v->data, before.data);
	assert_non_null(strstr(e.msg, "lengths only"));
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
		cmocka_unit_test(test_from_samples),
		cmocka_unit_test(test_orient),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
