/* Error codes: every code has its own name and a distinct text. */
#include "testutil.h"

#define CODE(c) {c, #c}
static const struct {
	int code;
	const char *name;
} codes[] = {
	CODE(ALIGN_OK), CODE(ALIGN_EINVAL), CODE(ALIGN_ENOMEM), CODE(ALIGN_EANGLE),
	CODE(ALIGN_EDIMS), CODE(ALIGN_EOVERFLOW), CODE(ALIGN_ENODES), CODE(ALIGN_EMISMATCH),
	CODE(ALIGN_ESTATE), CODE(ALIGN_EIO), CODE(ALIGN_EFORMAT), CODE(ALIGN_EUNSUPPORTED),
	CODE(ALIGN_ETRUNCATED), CODE(ALIGN_ECHECKSUM), CODE(ALIGN_EPROTO), CODE(ALIGN_ERANGE),
	CODE(ALIGN_ELIMIT), CODE(ALIGN_ETIMEDOUT), CODE(ALIGN_ECONN), CODE(ALIGN_EAUTH),
};
#define NCODES (sizeof codes / sizeof codes[0])

/* Each name is the identifier of its code; a code added to align.h (which
 * moves ALIGN_ELAST) fails here until it is named above. */
static void test_error_names(void **state)
{
	(void)state;
	assert_int_equal(NCODES, 1 - ALIGN_ELAST);
	for (size_t i = 0; i < NCODES; i++) {
		assert_int_equal(codes[i].code, -(int)i);
		assert_string_equal(align_err_name(codes[i].code), codes[i].name);
	}
}

/* Every code down to the last one has a text, no two the same. */
static void test_error_texts(void **state)
{
	(void)state;
	assert_string_equal(align_strerror(ALIGN_OK), "success");
	for (int c = 0; c >= ALIGN_ELAST; c--) {
		const char *t = align_strerror(c);
		assert_string_not_equal(t, "unknown error");
		assert_true(strlen(t) > 0);
		for (int d = c - 1; d >= ALIGN_ELAST; d--) {
			assert_string_not_equal(t, align_strerror(d));
			assert_string_not_equal(align_err_name(c), align_err_name(d));
		}
	}
	/* Past the last code and above ALIGN_OK: unknown. */
	static const int unknown[] = {ALIGN_ELAST - 1, 1, -1000, 1000};
	for (size_t i = 0; i < sizeof unknown / sizeof unknown[0]; i++) {
		assert_string_equal(align_strerror(unknown[i]), "unknown error");
		assert_string_equal(align_err_name(unknown[i]), "ALIGN_E?");
	}
	assert_string_equal(align_version(), ALIGN_VERSION_STRING);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_error_names),
		cmocka_unit_test(test_error_texts),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
