/*
 * Hostile input files: what a header claims must not decide how much
 * memory a reader takes, and a FIFO or a device where a file belongs is
 * refused at once -- never read from, never waited on.  Angle lines with a
 * NUL or without end are errors, not shorter lines.
 */
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#include "testutil.h"
#include "wire.h"

static char dir[] = "/tmp/align-inputs-XXXXXX";

static const char *tpath(const char *name)
{
	static char p[2][128];
	static int i;
	i ^= 1;
	snprintf(p[i], sizeof p[i], "%s/%s", dir, name);
	return p[i];
}

static void put(const char *name, const char *text)
{
	FILE *f = fopen(tpath(name), "wb");
	assert_non_null(f);
	assert_int_equal(fputs(text, f) >= 0, 1);
	assert_int_equal(fclose(f), 0);
}

static int setup(void **state)
{
	(void)state;
	if (!mkdtemp(dir))
		return -1;
	return mkfifo(tpath("fifo"), 0600);
}

static int teardown(void **state)
{
	(void)state;
	static const char *const names[] = {"fifo", "f.nhdr", "z.nhdr", "big.nrrd", "key", NULL};
	for (int i = 0; names[i]; i++)
		unlink(tpath(names[i]));
	return rmdir(dir);
}

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* rc, at once, with what in the message. */
static void refused(int got, const align_error *e, int rc, const char *what, double t0)
{
	if (got != rc)
		fail_msg("got %s (%s), want %s", align_err_name(got), e->msg, align_err_name(rc));
	if (!strstr(e->msg, what))
		fail_msg("message '%s' does not say '%s'", e->msg, what);
	assert_true(now() - t0 < 2);
}

static void test_not_regular(void **state)
{
	(void)state;
	align_volume *v = NULL;
	align_tf *tf = NULL;
	align_auth_key key;
	align_error e;
	double t0 = now();
	refused(align_nrrd_read(tpath("fifo"), &v, &e), &e, ALIGN_EUNSUPPORTED, "is a FIFO", t0);
	put("f.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n"
	              "data file: fifo\n");
	refused(align_nrrd_read(tpath("f.nhdr"), &v, &e), &e, ALIGN_EUNSUPPORTED, "is a FIFO", t0);
	put("z.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1024 1024 1024\n"
	              "encoding: raw\ndata file: /dev/zero\n");
	refused(align_nrrd_read(tpath("z.nhdr"), &v, &e), &e, ALIGN_EUNSUPPORTED,
	        "is a character device", t0);
	refused(align_nrrd_read(dir, &v, &e), &e, ALIGN_EUNSUPPORTED, "is a directory", t0);
	assert_null(v);
	refused(align_raw_read("/dev/zero", 4, 4, 4, ALIGN_U8, 0, &v, &e), &e,
	        ALIGN_EUNSUPPORTED, "is a character device", t0);
	refused(align_tf_read(tpath("fifo"), &tf, &e), &e, ALIGN_EUNSUPPORTED, "is a FIFO", t0);
	assert_null(tf);
	refused(align_auth_key_load(&key, tpath("fifo"), &e), &e, ALIGN_EFORMAT,
	        "not a regular file", t0);
}

static void test_nrrd_limit(void **state)
{
	(void)state;
	align_volume *v = NULL;
	align_error e;
	/* A small file claiming 1.5 GiB: refused before allocating. */
	put("big.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1024 1024 1536\n"
	                "encoding: gzip\n\nnot even gzip");
	double t0 = now();
	refused(align_nrrd_read_max(tpath("big.nrrd"), (size_t)1 << 30, &v, &e), &e, ALIGN_ELIMIT,
	        "1024x1024x1536 of u8 need 1610612736 bytes", t0);
	assert_null(v);
	/* Within the limit it goes on to the data (and finds them bad). */
	assert_int_equal(align_nrrd_read_max(tpath("big.nrrd"), SIZE_MAX, &v, &e),
	                 ALIGN_ETRUNCATED);
	put("big.nrrd", "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2 2 2\nendian: little\n"
	                "encoding: raw\n\n"
	                "0123456789abcdef");
	assert_int_equal(align_nrrd_read_max(tpath("big.nrrd"), 15, &v, &e), ALIGN_ELIMIT);
	AOK(align_nrrd_read_max(tpath("big.nrrd"), 16, &v, &e));
	align_volume_destroy(v);
}

static void test_angle_buf(void **state)
{
	(void)state;
	align_view_angles a = {0, 0, 0};
	align_error e;
	static const char nul[] = "10 20\0 30\n";
	assert_int_equal(align_angles_parse_buf(nul, sizeof nul - 1, &a, &e), ALIGN_EFORMAT);
	assert_non_null(strstr(e.msg, "column 6: a NUL byte"));
	assert_int_equal(a.yaw, 0);
	assert_int_equal(align_angles_parse_buf("10 20 30\n", 9, &a, &e), 1);
	assert_true(a.yaw == 10 && a.pitch == 20 && a.roll == 30);
	assert_int_equal(align_angles_parse_buf("# note", 6, &a, &e), 0);
	assert_int_equal(align_angles_parse_buf("", 0, &a, &e), 0);
	char *long_line = malloc(ALIGN_ANGLE_LINE_MAX + 2);
	assert_non_null(long_line);
	memset(long_line, ' ', ALIGN_ANGLE_LINE_MAX + 2);
	long_line[0] = '5';
	long_line[ALIGN_ANGLE_LINE_MAX] = '\n';
	assert_int_equal(align_angles_parse_buf(long_line, ALIGN_ANGLE_LINE_MAX + 1, &a, &e), 1);
	long_line[ALIGN_ANGLE_LINE_MAX] = ' ';
	assert_int_equal(align_angles_parse_buf(long_line, ALIGN_ANGLE_LINE_MAX + 1, &a, &e),
	                 ALIGN_ELIMIT);
	free(long_line);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_not_regular),
		cmocka_unit_test(test_nrrd_limit),
		cmocka_unit_test(test_angle_buf),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
