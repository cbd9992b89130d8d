/* Error codes: every code has its own name and a distinct text. */
#include <errno.h>
#include "testutil.h"
#include "../lib/core_int.h"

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

/* A message longer than align_error's buffer keeps its start and its end,
 * where the reason is, and cuts between UTF-8 characters: a deep path of
 * two-byte characters, as the client nests library messages in its own. */
static void test_long_message_keeps_reason(void **state)
{
	(void)state;
	char path[700] = "/start/";
	for (size_t n = strlen(path); n + 3 < sizeof path; n += 2)
		memcpy(path + n, "\xc3\xa9", 3); /* e acute, and the NUL */
	for (size_t odd = 0; odd < 2; odd++) { /* both parities of the cut */
		align_error e = {0, ""};
		assert_int_equal(align__fail(&e, ALIGN_EIO, "frame %d: %s: %s", odd ? 10 : 1, path,
		                             strerror(ENOENT)),
		                 ALIGN_EIO);
		size_t len = strlen(e.msg);
		assert_true(len < sizeof e.msg && len > sizeof e.msg / 2);
		assert_memory_equal(e.msg, odd ? "frame 10: /start/" : "frame 1: /start/",
		                    odd ? 17 : 16);
		const char *reason = strerror(ENOENT), *dots = strstr(e.msg, "...");
		assert_string_equal(e.msg + len - strlen(reason), reason);
		assert_non_null(dots);
		/* No character cut in two: "..." neither follows a lead byte nor
		 * comes before a continuation byte. */
		assert_true((dots[-1] & 0xe0) != 0xc0);
		assert_true((dots[3] & 0xc0) != 0x80);
	}
	/* Longer than any buffer of the library's own (a 6000-byte path): the
	 * reason still ends it. */
	char *deep = malloc(6001);
	assert_non_null(deep);
	memset(deep, 'd', 6000);
	deep[6000] = '\0';
	align_error d = {0, ""};
	align__fail(&d, ALIGN_EIO, "%s: cannot write: %s", deep, strerror(EACCES));
	const char *why = strerror(EACCES);
	assert_string_equal(d.msg + strlen(d.msg) - strlen(why), why);
	assert_memory_equal(d.msg, "dddd", 4);
	free(deep);
	/* One that fits is as printf makes it. */
	align_error e = {0, ""};
	align__fail(&e, ALIGN_EIO, "%s: %d", "short", 5);
	assert_string_equal(e.msg, "short: 5");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_error_names),
		cmocka_unit_test(test_error_texts),
		cmocka_unit_test(test_long_message_keeps_reason),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
