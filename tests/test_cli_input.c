/*
 * The value parsers every alignctl option and scene setting goes through
 * (client/input.c): the whole text is the number, or it is refused.
 */
#include "testutil.h"
#include "cli.h"

static void test_size(void **state)
{
	(void)state;
	size_t v = 7;
	assert_int_equal(cli_parse_size("0", &v), 0);
	assert_int_equal(v, 0);
	assert_int_equal(cli_parse_size("18446744073709551615", &v), 0);
	assert_true(v == SIZE_MAX);
	static const char *const bad[] = {"", " 5", "5 ", "+5", "-1", "5k", "0x10", "1e3",
	                                  "18446744073709551616", "10x12junk", NULL};
	for (int i = 0; bad[i]; i++) {
		v = 7;
		if (cli_parse_size(bad[i], &v) == 0)
			fail_msg("'%s' taken as %zu", bad[i], v);
		assert_int_equal(v, 7);
	}
	assert_int_equal(cli_parse_size(NULL, &v), -1);
}

static void test_double(void **state)
{
	(void)state;
	static const struct { const char *s; double v; } good[] = {
		{"0.5", 0.5}, {"-2", -2}, {"+1.25", 1.25}, {".5", 0.5}, {"1e3", 1000}, {"-0", 0},
	};
	for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
		double v;
		assert_int_equal(cli_parse_double(good[i].s, &v), 0);
		assert_true(v == good[i].v);
	}
	static const char *const bad[] = {"", " 1", "1 ", "1.5mm", "0x10", "0X1p3", "nan", "-inf",
	                                  "1e999", "1,5", "--1", "+", ".", "1e", NULL};
	for (int i = 0; bad[i]; i++) {
		double v = 7;
		if (cli_parse_double(bad[i], &v) == 0)
			fail_msg("'%s' taken as %g", bad[i], v);
		assert_true(v == 7);
	}
}

static void test_reals(void **state)
{
	(void)state;
	double d[3];
	assert_int_equal(cli_parse_reals("1,2.5,-3", d, 3), 3);
	assert_true(d[0] == 1 && d[1] == 2.5 && d[2] == -3);
	assert_int_equal(cli_parse_reals(" 1 2\t3 ", d, 3), 3);
	assert_int_equal(cli_parse_reals("1, 2 ,3", d, 3), 3);
	assert_true(d[2] == 3);
	assert_int_equal(cli_parse_reals("", d, 3), 0);
	assert_int_equal(cli_parse_reals("0.5", d, 1), 1);
	static const char *const bad[] = {"1,2,3,4", "1,,2", ",1", "1,", "1,2,3junk", "1 2 x",
	                                  "0.5mm", "1,0x2", "1 nan", NULL};
	for (int i = 0; bad[i]; i++)
		if (cli_parse_reals(bad[i], d, 3) != -1)
			fail_msg("'%s' taken", bad[i]);
}

static void test_wxh(void **state)
{
	(void)state;
	size_t w = 0, h = 0;
	assert_int_equal(cli_parse_wxh("640x480", &w, &h), 0);
	assert_true(w == 640 && h == 480);
	assert_int_equal(cli_parse_wxh("10X12", &w, &h), 0);
	assert_true(w == 10 && h == 12);
	static const char *const bad[] = {"10x12junk", "10x", "x12", "10", "-1x5", "10x-1",
	                                  " 10x12", "10 x12", "10x12x3", "1e3x2", NULL};
	for (int i = 0; bad[i]; i++)
		if (cli_parse_wxh(bad[i], &w, &h) == 0)
			fail_msg("'%s' taken as %zu x %zu", bad[i], w, h);
}

/* Addresses as ring files and alignd.conf give them: IPv6 in brackets. */
static void test_hostport(void **state)
{
	(void)state;
	char host[64];
	unsigned port;
	assert_int_equal(align__parse_hostport("node1:7070", host, sizeof host, &port, 0), 0);
	assert_string_equal(host, "node1");
	assert_int_equal(port, 7070);
	assert_int_equal(align__parse_hostport("[::1]:80", host, sizeof host, &port, 0), 0);
	assert_string_equal(host, "::1");
	assert_int_equal(port, 80);
	assert_int_equal(align__parse_hostport("127.0.0.1:0", host, sizeof host, &port, 1), 0);
	assert_int_equal(port, 0);
	static const char *const bad[] = {"", "node", ":80", "node:", "::1:80", "[::1]80",
	                                  "[::1:80", "[]:80", "node:+80", "node:80x",
	                                  "node:65536", "node:0", NULL};
	for (int i = 0; bad[i]; i++)
		if (align__parse_hostport(bad[i], host, sizeof host, &port, 0) == 0)
			fail_msg("'%s' taken as %s port %u", bad[i], host, port);
	assert_int_equal(align__parse_hostport("a-host-name-too-long:1", host, 8, &port, 0), -1);
}

static void test_bytes(void **state)
{
	(void)state;
	size_t v;
	assert_int_equal(align__parse_bytes("4K", &v), 0);
	assert_int_equal(v, 4096);
	assert_int_equal(align__parse_bytes("2g", &v), 0);
	assert_true(v == (size_t)2 << 30);
	static const char *const bad[] = {"", "4KB", "4 K", "-4K", "K", "4Kjunk", " 4", NULL};
	for (int i = 0; bad[i]; i++)
		if (align__parse_bytes(bad[i], &v) == 0)
			fail_msg("'%s' taken as %zu", bad[i], v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_size),
		cmocka_unit_test(test_double),
		cmocka_unit_test(test_reals),
		cmocka_unit_test(test_wxh),
		cmocka_unit_test(test_hostport),
		cmocka_unit_test(test_bytes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
