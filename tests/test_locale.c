/*
 * A host program in a decimal-comma locale (de_DE.UTF-8) reads and writes
 * the same numbers as in the C locale: NRRD headers, transfer functions,
 * angle lines and the library's messages.  The locale comes from the
 * system, or is generated into a scratch directory with localedef (the
 * definitions are Debian's `locales` package) and found through LOCPATH,
 * so that nothing on the machine changes; without either the tests skip.
 */
#include <dirent.h>
#include <locale.h>
#include <sys/stat.h>
#include <unistd.h>
#include "testutil.h"

#define LOCALE "de_DE.UTF-8"

static char locdir[64], tmpdir[64];
static int have_locale;

/* Remove dir and everything under it (localedef makes one level more). */
static void remove_tree(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	char p[512];
	struct stat st;
	if (!d)
		return;
	while ((e = readdir(d)) != NULL) {
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
		if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode))
			remove_tree(p);
		else
			unlink(p);
	}
	closedir(d);
	rmdir(dir);
}

static int setup(void **state)
{
	(void)state;
	strcpy(tmpdir, "/tmp/align-locale-XXXXXX");
	if (!mkdtemp(tmpdir))
		return -1;
	if (setlocale(LC_ALL, LOCALE)) {
		have_locale = 1;
		return 0;
	}
	strcpy(locdir, "/tmp/align-locpath-XXXXXX");
	if (!mkdtemp(locdir))
		return -1;
	char cmd[256];
	snprintf(cmd, sizeof cmd, "localedef -c -i de_DE -f UTF-8 %s/%s >/dev/null 2>&1",
	         locdir, LOCALE);
	if (system(cmd) == 0 && setenv("LOCPATH", locdir, 1) == 0 && setlocale(LC_ALL, LOCALE))
		have_locale = 1;
	else
		fprintf(stderr, "test_locale: no %s and localedef cannot make it (Debian: "
		        "apt-get install locales): skipped\n", LOCALE);
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	setlocale(LC_ALL, "C");
	if (locdir[0])
		remove_tree(locdir);
	remove_tree(tmpdir);
	return 0;
}

/* The locale is what the tests need: strtod and printf use a comma. */
static void test_locale_is_comma(void **state)
{
	(void)state;
	if (!have_locale)
		skip();
	char buf[16];
	snprintf(buf, sizeof buf, "%g", 0.5);
	assert_string_equal(buf, "0,5");
	assert_string_equal(localeconv()->decimal_point, ",");
	assert_true(strtod("0.5", NULL) == 0);
}

static const char nrrd_spacings[] =
	"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
	"spacings: 0.5 1.25 2.75\nencoding: raw\n\n\1\2\3\4\5\6\7\10";

static const char nrrd_dirs[] =
	"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace: RAS\n"
	"space directions: (0.5,0,0) (0, 0.25, 0) (0,0,1.5)\n"
	"space origin: (1.5,2.5,-0.125)\nencoding: raw\n\n\1\2\3\4\5\6\7\10";

static void test_locale_nrrd_read(void **state)
{
	(void)state;
	if (!have_locale)
		skip();
	align_volume *v;
	align_error err;
	AOK(align_nrrd_read_mem(nrrd_spacings, sizeof nrrd_spacings - 1, NULL, &v, &err));
	assert_true(v->sx == 0.5 && v->sy == 1.25 && v->sz == 2.75);
	align_volume_destroy(v);
	AOK(align_nrrd_read_mem(nrrd_dirs, sizeof nrrd_dirs - 1, NULL, &v, &err));
	assert_true(v->sx == 0.5 && v->sy == 0.25 && v->sz == 1.5);
	/* RAS to our right-handed world: x and y keep their sign. */
	assert_true(v->ox == 1.5 && v->oy == 2.5 && v->oz == -0.125);
	align_volume_destroy(v);
}

/* What the writer says reads back bit for bit, with points, in any locale. */
static void test_locale_nrrd_write(void **state)
{
	(void)state;
	if (!have_locale)
		skip();
	align_volume *v, *back;
	align_error err;
	char path[128], text[1024];
	AOK(align_volume_create(&v, 3, 2, 2, ALIGN_U8));
	v->sx = 0.5, v->sy = 0.1, v->sz = 2.75;
	v->ox = -1.5, v->oy = 1e-3, v->oz = 0.25;
	snprintf(path, sizeof path, "%s/v.nrrd", tmpdir);
	AOK(align_nrrd_write(v, path, ALIGN_NRRD_RAW, 0, &err));
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	size_t n = fread(text, 1, sizeof text - 1, f);
	fclose(f);
	text[n] = '\0';
	assert_non_null(strstr(text, "space directions: (0.5,0,0) (0,0.10000000000000001,0) "
	                             "(0,0,2.75)\n"));
	assert_non_null(strstr(text, "space origin: (-1.5,0.001,0.25)\n"));
	AOK(align_nrrd_read(path, &back, &err));
	assert_true(back->sx == v->sx && back->sy == v->sy && back->sz == v->sz);
	assert_true(back->ox == v->ox && back->oy == v->oy && back->oz == v->oz);
	align_volume_destroy(back);
	align_volume_destroy(v);
}

static void test_locale_tf(void **state)
{
	(void)state;
	if (!have_locale)
		skip();
	static const char text[] = "0 0 0 0 0\n0.5 1 0.25 0.125 0.75\n1.5 1 1 1 1\n";
	align_tf *tf;
	align_error err;
	double value;
	float rgba[4];
	AOK(align_tf_parse(text, sizeof text - 1, &tf, &err));
	assert_int_equal(align_tf_points(tf), 3);
	AOK(align_tf_point(tf, 1, &value, rgba));
	assert_true(value == 0.5 && rgba[0] == 1 && rgba[1] == 0.25f && rgba[2] == 0.125f &&
	            rgba[3] == 0.75f);
	AOK(align_tf_point(tf, 2, &value, NULL));
	assert_true(value == 1.5);
	align_tf_destroy(tf);
	/* "0,5" is not a number here either: commas never are. */
	assert_int_equal(align_tf_parse("0,5 1 1 1 1\n", 12, &tf, &err), ALIGN_EFORMAT);
}

static void test_locale_angles(void **state)
{
	(void)state;
	if (!have_locale)
		skip();
	align_view_angles a;
	align_error err;
	assert_int_equal(align_angles_parse_line("12.5 -3.25 0.125", &a, &err), 1);
	assert_true(a.yaw == 12.5 && a.pitch == -3.25 && a.roll == 0.125);
	assert_int_equal(align_angles_parse_line("0,5", &a, &err), ALIGN_EFORMAT);
}

/* The library's messages print numbers as its files do. */
static void test_locale_messages(void **state)
{
	(void)state;
	if (!have_locale)
		skip();
	align_view_angles a;
	align_error err;
	assert_int_equal(align_angles_parse_line("0 95.5", &a, &err), ALIGN_ERANGE);
	assert_non_null(strstr(err.msg, "95.5"));
	assert_int_equal(align_tf_parse("0.5 1 1 1 1.5\n", 14, &(align_tf *){NULL}, &err),
	                 ALIGN_ERANGE);
	assert_non_null(strstr(err.msg, "1.5"));
	assert_null(strstr(err.msg, "1,5"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_locale_is_comma),
		cmocka_unit_test(test_locale_nrrd_read),
		cmocka_unit_test(test_locale_nrrd_write),
		cmocka_unit_test(test_locale_tf),
		cmocka_unit_test(test_locale_angles),
		cmocka_unit_test(test_locale_messages),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
