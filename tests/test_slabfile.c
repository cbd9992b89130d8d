/* Slab files: a node's slab survives a restart, and a bad file never
 * becomes a slab. */
#include <unistd.h>
#include "dvtest.h"

static char dir[64];

static int setup(void **state)
{
	(void)state;
	strcpy(dir, "/tmp/test_slabfile.XXXXXX");
	return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
	(void)state;
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	return system(cmd) == 0 ? 0 : -1;
}

static void path(char *buf, const char *name)
{
	snprintf(buf, 128, "%s/%s", dir, name);
}

static void spit(const char *p, const unsigned char *b, size_t n)
{
	FILE *f = fopen(p, "wb");
	assert_non_null(f);
	assert_int_equal(fwrite(b, 1, n, f), n);
	fclose(f);
}

static void test_round_trip(void **state)
{
	(void)state;
	dvt a, b;
	dvt_open(&a, 14, 3, 11, 3, ALIGN_PART_SLAB, 2);
	dvt_open(&b, 14, 3, 11, 3, ALIGN_PART_SLAB, 2);
	char p[128];
	for (unsigned q = 0; q < 3; q++) {
		char name[16];
		snprintf(name, sizeof name, "n%u.slab", q);
		path(p, name);
		AOK(align_slab_save(align_dvol_slab_c(a.d, q), p, NULL));
	}
	/* b's slabs, emptied and moved, come back from the files. */
	AOK(align_dvol_align(b.d, 70, 0, NULL));
	for (unsigned q = 0; q < 3; q++) {
		align_slab_reset(align_dvol_slab(b.d, q));
		char name[16];
		snprintf(name, sizeof name, "n%u.slab", q);
		path(p, name);
		AOK(align_slab_restore(align_dvol_slab(b.d, q), p, NULL));
	}
	dvt_assert_same(&a, &b);
	/* and align like the original: the restored ring is whole */
	struct { dvt *t; } both[2] = {{&a}, {&b}};
	for (int i = 0; i < 2; i++) {
		align_plan *pl;
		AOK(align_plan_create_for(&pl, both[i].t->l, 0, 200, 0));
		AOK(align_dvol_execute(both[i].t->d, pl, NULL));
		align_plan_destroy(pl);
	}
	dvt_assert_same(&a, &b);
	dvt_check_mapping(&b);
	/* Only the initial state is saved. */
	align_error err;
	assert_int_equal(align_slab_save(align_dvol_slab_c(a.d, 0), p, &err), ALIGN_ESTATE);
	dvt_close(&a);
	dvt_close(&b);
}

static void test_bad_files(void **state)
{
	(void)state;
	dvt a;
	dvt_open(&a, 12, 2, 12, 2, ALIGN_PART_SLAB, 1);
	align_slab *s = align_dvol_slab(a.d, 1);
	char good[128], bad[128];
	path(good, "good.slab");
	path(bad, "bad.slab");
	AOK(align_slab_save(s, good, NULL));
	AOK(align_dvol_align(a.d, 33, 0, NULL));
	size_t n;
	unsigned char *b = tu_slurp(good, &n);
	align_error err;
	struct { size_t at; int code; const char *word; size_t len; } cases[] = {
		{100, ALIGN_ECHECKSUM, "data checksum", 0},  /* a flipped data bit */
		{20, ALIGN_ECHECKSUM, "header checksum", 0}, /* a flipped header bit */
		{0, ALIGN_EFORMAT, "not a slab", 0},         /* foreign file */
		{0, ALIGN_ETRUNCATED, "data bytes", 1},      /* cut short */
		{0, ALIGN_ETRUNCATED, "header", 2},          /* cut in the header */
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		unsigned char *c = malloc(n);
		memcpy(c, b, n);
		size_t len = n;
		if (cases[i].len == 1)
			len = n - 7;
		else if (cases[i].len == 2)
			len = 40;
		else if (cases[i].code == ALIGN_EFORMAT)
			memcpy(c, "P6\n1 1\n", 7);
		else
			c[cases[i].at] ^= 4;
		spit(bad, c, len);
		free(c);
		memset(&err, 0, sizeof err);
		assert_int_equal(align_slab_restore(s, bad, &err), cases[i].code);
		if (!strstr(err.msg, cases[i].word))
			fail_msg("case %zu: message '%s' lacks '%s'", i, err.msg, cases[i].word);
		/* The slab is as it was: still aligned to 33 degrees, intact. */
		dvt_check_mapping(&a);
	}
	/* Another node's file, and another layout's. */
	char other[128];
	path(other, "other.slab");
	assert_int_equal(align_slab_save(align_dvol_slab_c(a.d, 0), other, NULL), ALIGN_ESTATE);
	dvt o;
	dvt_open(&o, 12, 2, 12, 2, ALIGN_PART_SLAB, 1);
	AOK(align_slab_save(align_dvol_slab_c(o.d, 0), other, NULL));
	assert_int_equal(align_slab_restore(s, other, &err), ALIGN_EMISMATCH);
	assert_non_null(strstr(err.msg, "node 0"));
	dvt w;
	dvt_open(&w, 13, 2, 12, 2, ALIGN_PART_SLAB, 1);
	assert_int_equal(align_slab_restore(align_dvol_slab(w.d, 1), good, &err), ALIGN_EMISMATCH);
	path(other, "missing.slab");
	assert_int_equal(align_slab_restore(s, other, &err), ALIGN_EIO);
	assert_non_null(strstr(err.msg, "missing.slab"));
	dvt_check_mapping(&a);
	free(b);
	dvt_close(&a);
	dvt_close(&o);
	dvt_close(&w);
}

static int exists(const char *p)
{
	return access(p, F_OK) == 0;
}

/* A slab filled a few planes at a time, as a submit fills it, and written
 * as it fills: after each save_planes the temporary file holds those
 * planes as the whole save writes them and the real name is untouched;
 * save_end leaves the very file align_slab_save writes. */
static void fill_and_save(int part, unsigned q)
{
	dvt a;
	dvt_open(&a, 14, 3, 11, 3, part, 2); /* side 14: planes 11..13 stay zero */
	const align_slab *ref = align_dvol_slab_c(a.d, q);
	char rp[128], fp[128], tp[128];
	path(rp, "ref.slab");
	path(fp, "fill.slab");
	path(tp, "fill.slab.tmp");
	remove(fp);
	AOK(align_slab_save(ref, rp, NULL));
	size_t rn;
	unsigned char *want = tu_slurp(rp, &rn);
	size_t row = (rn - 80) / a.n;
	align_slab *s;
	align_slab_file *f;
	AOK(align_slab_create(&s, a.l, q));
	AOK(align_slab_save_begin(&f, s, fp, NULL));
	uint32_t buf[4 * 3];
	for (size_t z0 = 0; z0 < a.nz; z0 += 4) {
		size_t k = a.nz - z0 < 4 ? a.nz - z0 : 4;
		for (size_t x = 0; x < a.nx; x++) {
			for (size_t i = 0; i < k * a.ny; i++)
				buf[i] = (uint32_t)(x + a.nx * (i % a.ny + a.ny * (z0 + i / a.ny))) + 1;
			AOK(align_slab_load_rows(s, x, z0, k, buf, k * a.ny * sizeof *buf));
		}
		AOK(align_slab_save_planes(f, z0 + k, NULL));
		AOK(align_slab_save_planes(f, z0, NULL)); /* done already: nothing */
		size_t n;
		unsigned char *got = tu_slurp(tp, &n);
		assert_int_equal(n, 80 + (z0 + k) * row);
		assert_memory_equal(got + 80, want + 80, n - 80);
		free(got);
		assert_false(exists(fp));
	}
	AOK(align_slab_save_end(f, NULL));
	size_t n;
	unsigned char *got = tu_slurp(fp, &n);
	assert_int_equal(n, rn);
	assert_memory_equal(got, want, n);
	assert_false(exists(tp));
	free(got);
	free(want);
	align_slab_destroy(s);
	dvt_close(&a);
}

static void test_save_as_it_fills(void **state)
{
	(void)state;
	for (unsigned q = 0; q < 3; q++) {
		fill_and_save(ALIGN_PART_SLAB, q);
		fill_and_save(ALIGN_PART_CYCLIC, q);
	}
}

/* A file given up, or failed, leaves nothing; a bad call says what. */
static void test_save_cancelled(void **state)
{
	(void)state;
	dvt a;
	dvt_open(&a, 12, 2, 12, 2, ALIGN_PART_SLAB, 1);
	const align_slab *s = align_dvol_slab_c(a.d, 1);
	char fp[128], tp[128];
	path(fp, "gone.slab");
	path(tp, "gone.slab.tmp");
	align_slab_file *f;
	align_error err;
	AOK(align_slab_save_begin(&f, s, fp, NULL));
	AOK(align_slab_save_planes(f, 5, NULL));
	assert_true(exists(tp));
	align_slab_save_cancel(f);
	assert_false(exists(tp) || exists(fp));
	AOK(align_slab_save_begin(&f, s, fp, NULL));
	assert_int_equal(align_slab_save_planes(f, a.n + 1, &err), ALIGN_EINVAL);
	assert_non_null(strstr(err.msg, "plane 13 of 12"));
	assert_false(exists(tp) || exists(fp));
	/* The slab moved before the end: no file, the old one untouched. */
	spit(fp, (const unsigned char *)"old", 3);
	AOK(align_slab_save_begin(&f, s, fp, NULL));
	AOK(align_dvol_align(a.d, 20, 0, NULL));
	assert_int_equal(align_slab_save_end(f, &err), ALIGN_ESTATE);
	assert_false(exists(tp));
	size_t n;
	unsigned char *b = tu_slurp(fp, &n);
	assert_true(n == 3 && !memcmp(b, "old", 3));
	free(b);
	assert_int_equal(align_slab_save_begin(&f, s, fp, &err), ALIGN_ESTATE);
	assert_null(f);
	align_slab_save_cancel(NULL);
	path(fp, "no/such/dir.slab");
	AOK(align_dvol_align(a.d, 0, 0, NULL));
	assert_int_equal(align_slab_save_begin(&f, s, fp, &err), ALIGN_EIO);
	assert_non_null(strstr(err.msg, "no/such/dir.slab.tmp"));
	dvt_close(&a);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_round_trip),
		cmocka_unit_test(test_bad_files),
		cmocka_unit_test(test_save_as_it_fills),
		cmocka_unit_test(test_save_cancelled),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
