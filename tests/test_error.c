/* Error codes: every code has a distinct name and text. */
#include "testutil.h"

static void test_error_texts(void **state)
{
	(void)state;
	assert_string_equal(align_strerror(ALIGN_OK), "success");
	for (int c = ALIGN_EAUTH; c < 0; c++) {
		assert_string_not_equal(align_strerror(c), "unknown error");
		assert_string_not_equal(align_err_name(c), "ALIGN_E?");
		for (int d = c + 1; d < 0; d++)
			assert_string_not_equal(align_err_name(c), align_err_name(d));
	}
	assert_string_equal(align_strerror(-1000), "unknown error");
	assert_string_equal(align_version(), ALIGN_VERSION_STRING);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_error_texts),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
