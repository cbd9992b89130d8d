/* NRRD orientation and origin, converted types, ascii, caller decoders. */
#include <math.h>
#include <unistd.h>
#include "nrrdutil.h"

static int host_big(void)
{
	const uint16_t one = 1;
	unsigned char b;
	memcpy(&b, &one, 1);
	return b == 0;
}

/* Read buf (with opts), which must succeed; the note in *note. */
static align_volume *read_ok(const void *buf, size_t len, const align_nrrd_opts *opts,
                             char *note)
{
	align_volume *v = NULL;
	align_error e = {-99, "untouched"};
	if (align_nrrd_read_mem_opts(buf, len, NULL, opts, &v, &e) != 0)
		fail_msg("read failed: %s\n%.400s", e.msg, (const char *)buf);
	assert_int_equal(e.code, 0);
	if (note)
		strcpy(note, e.msg);
	return v;
}

/* The plain volume every stored form is compared with: u16, 3 x 4 x 5,
 * spacings and origin exact in binary so that any order gives them back. */
static align_volume *plain_volume(void)
{
	align_volume *v;
	AOK(align_volume_create(&v, 3, 4, 5, ALIGN_U16));
	fill_random(v, 99);
	v->sx = 0.5, v->sy = 2, v->sz = 0.25;
	v->ox = 1.5, v->oy = -2, v->oz = 3;
	return v;
}

/*
 * p stored as a file whose index axis a runs along world axis perm[a],
 * reversed where flip[a], as `unu permute` and `unu flip` write it (a
 * flipped vector's zeros as -0, the origin at the far end); extra lines
 * go into the header.
 */
static unsigned char *stored_as(const align_volume *p, const int perm[3],
                                const int flip[3], const char *extra, size_t *len)
{
	const size_t N[3] = {p->nx, p->ny, p->nz};
	const double sp[3] = {p->sx, p->sy, p->sz};
	double o[3] = {p->ox, p->oy, p->oz};
	size_t m[3], total = align_volume_bytes(p);
	char hdr[2048], dirs[3][160];
	for (int a = 0; a < 3; a++) {
		double c[3];
		m[a] = N[perm[a]];
		for (int w = 0; w < 3; w++)
			c[w] = w != perm[a] ? (flip[a] ? -0.0 : 0.0) : flip[a] ? -sp[w] : sp[w];
		snprintf(dirs[a], sizeof dirs[a], "(%.17g,%.17g,%.17g)", c[0], c[1], c[2]);
		if (flip[a])
			o[perm[a]] += (double)(m[a] - 1) * sp[perm[a]];
	}
	int n = snprintf(hdr, sizeof hdr,
	                 "NRRD0004\ntype: ushort\ndimension: 3\nspace: left-posterior-superior\n"
	                 "sizes: %zu %zu %zu\nspace directions: %s %s %s\n"
	                 "space origin: (%.17g,%.17g,%.17g)\n%sendian: %s\nencoding: raw\n\n",
	                 m[0], m[1], m[2], dirs[0], dirs[1], dirs[2], o[0], o[1], o[2],
	                 extra, host_big() ? "big" : "little");
	assert_true(n > 0 && (size_t)n < sizeof hdr);
	unsigned char *b = malloc((size_t)n + total);
	assert_non_null(b);
	memcpy(b, hdr, (size_t)n);
	const uint16_t *src = p->data;
	uint16_t *dst = (uint16_t *)(void *)(b + n), val;
	size_t i[3];
	for (i[2] = 0; i[2] < m[2]; i[2]++)
		for (i[1] = 0; i[1] < m[1]; i[1]++)
			for (i[0] = 0; i[0] < m[0]; i[0]++) {
				size_t j[3];
				for (int a = 0; a < 3; a++)
					j[perm[a]] = flip[a] ? m[a] - 1 - i[a] : i[a];
				val = src[j[0] + N[0] * (j[1] + N[1] * j[2])];
				memcpy((unsigned char *)dst + 2 * (i[0] + m[0] * (i[1] + m[1] * i[2])),
				       &val, 2);
			}
	*len = (size_t)n + total;
	return b;
}

static const int perms[6][3] = {
	{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0},
};

static void test_permuted_and_flipped(void **state)
{
	(void)state;
	align_volume *p = plain_volume();
	for (int k = 0; k < 6; k++)
		for (int f = 0; f < 8; f++) {
			const int flip[3] = {f & 1, (f >> 1) & 1, (f >> 2) & 1};
			size_t len;
			char note[256];
			unsigned char *b = stored_as(p, perms[k], flip, "", &len);
			align_volume *v = read_ok(b, len, NULL, note);
			assert_same(p, v);
			assert_string_equal(note, "");
			align_volume_destroy(v);
			free(b);
		}
	align_volume_destroy(p);
}

static void test_ignore_orientation(void **state)
{
	(void)state;
	align_volume *p = plain_volume();
	const int flip[3] = {0, 1, 0};
	const align_nrrd_opts ign = {ALIGN_IGNORE_ORIENTATION, NULL, NULL, 0};
	size_t len;
	char note[256];

	/* Stored order and lengths, as before orientation was read: a note. */
	unsigned char *b = stored_as(p, perms[3], flip, "", &len);
	align_volume *v = read_ok(b, len, &ign, note);
	assert_int_equal(v->nx, p->ny);
	assert_int_equal(v->ny, p->nz);
	assert_int_equal(v->nz, p->nx);
	assert_true(v->sx == 2 && v->sy == 0.25 && v->sz == 0.5);
	assert_true(v->ox == 1.5 && v->oy == -2 && v->oz == 3 + 4 * 0.25); /* as the file says */
	assert_memory_equal(v->data, b + len - align_volume_bytes(p), align_volume_bytes(p));
	assert_non_null(strstr(note, "line 6: space directions taken as lengths only"));
	align_volume_destroy(v);
	free(b);

	/* Plain directions: nothing dropped, nothing said. */
	b = stored_as(p, perms[0], (const int[3]){0, 0, 0}, "", &len);
	v = read_ok(b, len, &ign, note);
	assert_same(p, v);
	assert_string_equal(note, "");
	align_volume_destroy(v);
	free(b);
	align_volume_destroy(p);
}

#define HDR3 "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace: RAS\n"

static void test_oblique(void **state)
{
	(void)state;
	static const unsigned char d8[8] = {1, 2, 3, 4, 5, 6, 7, 8};
	const align_nrrd_opts ign = {ALIGN_IGNORE_ORIENTATION, NULL, NULL, 0};
	static const struct {
		const char *dirs;
		int rc;
		const char *key;
		double sp[3]; /* with the flag */
	} cases[] = {
		{"(0.6,0.8,0) (-0.8,0.6,0) (0,0,2)", ALIGN_EUNSUPPORTED,
		 "line 6: space directions: axis 0: direction (0.6,0.8,0) is oblique: "
		 "only axis-aligned orientations are honoured (ALIGN_IGNORE_ORIENTATION, "
		 "alignctl --ignore-orientation: lengths only)", {1, 1, 2}},
		{"(1,0,0) (2,0,0) (0,0,1)", ALIGN_EUNSUPPORTED,
		 "line 6: space directions: axes 0 and 1: directions both along world x",
		 {1, 2, 1}},
		{"(1,0,0) none (0,0,1)", ALIGN_EUNSUPPORTED,
		 "line 6: space directions: spatial axis 1 has none while others have one",
		 {1, 1, 1}},
		{"(1,0) (0,1) (1,1)", ALIGN_EUNSUPPORTED,
		 "line 6: space directions of 2 components: only 3-D spaces are honoured",
		 {1, 1, M_SQRT2}},
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char hdr[256], note[256];
		size_t n;
		snprintf(hdr, sizeof hdr, HDR3 "space directions: %s\nencoding: raw\n\n",
		         cases[i].dirs);
		unsigned char *b = cat(hdr, d8, 8, &n);
		expect_mem(b, n, NULL, cases[i].rc, cases[i].key);
		align_volume *v = read_ok(b, n, &ign, note);
		assert_true(fabs(v->sx - cases[i].sp[0]) < 1e-15);
		assert_true(fabs(v->sy - cases[i].sp[1]) < 1e-15);
		assert_true(fabs(v->sz - cases[i].sp[2]) < 1e-15);
		assert_memory_equal(v->data, d8, 8);
		assert_non_null(strstr(note, "taken as lengths only"));
		align_volume_destroy(v);
		free(b);
	}
}

static void test_direction_forms(void **state)
{
	(void)state;
	static const unsigned char d8[8] = {1, 2, 3, 4, 5, 6, 7, 8};
	static const struct {
		const char *hdr;
		double sp[3], o[3];
		const char *note;
	} cases[] = {
		/* Off-axis terms of a float qform (below 1e-6 of the length)
		 * count as zero: axis-aligned, spacing the main component. */
		{HDR3 "space directions: (1,1e-9,0) (0,1,-2e-8) (0,0,3)\n",
		 {1, 1, 3}, {0, 0, 0}, ""},
		/* Dimension 4: the first axis "none", z reversed. */
		{"NRRD0004\ntype: uint8\ndimension: 4\nsizes: 1 2 2 2\n"
		 "space directions: none (1,0,0) (0,1,0) (0,0,-1)\nspace origin: (0,0,10)\n",
		 {1, 1, 1}, {0, 0, 9}, ""},
		/* NaN vectors are "none"; all three none: spacing 1, as no field.
		 * An all-NaN origin is unknown: 0 (a partly NaN one is refused,
		 * test_nrrd). */
		{HDR3 "space directions: none (nan,nan,nan) none\nspace origin: (nan,nan,nan)\n",
		 {1, 1, 1}, {0, 0, 0}, ""},
		/* spacings of nan besides space directions are no conflict. */
		{HDR3 "spacings: nan nan nan\nspace directions: (2,0,0) (0,2,0) (0,0,2)\n",
		 {2, 2, 2}, {0, 0, 0}, ""},
		/* An origin without directions is kept; one in a 2-D space is not. */
		{HDR3 "spacings: 1 1 1\nspace origin: (-1,-2,-3)\n", {1, 1, 1}, {-1, -2, -3}, ""},
		{HDR3 "space origin: (-1,-2)\n", {1, 1, 1}, {0, 0, 0},
		 "line 6: space origin of 2 components not kept"},
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		char hdr[512], note[256];
		size_t n;
		snprintf(hdr, sizeof hdr, "%sencoding: raw\n\n", cases[i].hdr);
		unsigned char *b = cat(hdr, d8, 8, &n);
		align_volume *v = read_ok(b, n, NULL, note);
		assert_true(v->sx == cases[i].sp[0] && v->sy == cases[i].sp[1] &&
		            v->sz == cases[i].sp[2]);
		assert_true(v->ox == cases[i].o[0] && v->oy == cases[i].o[1] &&
		            v->oz == cases[i].o[2]);
		assert_string_equal(note, cases[i].note);
		if (i == 1) /* z reversed */
			assert_true(align_volume_get(v, 0, 0, 0) == 5 &&
			            align_volume_get(v, 1, 1, 1) == 4);
		align_volume_destroy(v);
		free(b);
	}
}

/* The origin survives a write and a read; a flipped file of ours and the
 * plain one write the same bytes. */
static void test_origin_roundtrip(void **state)
{
	(void)state;
	char dir[] = "/tmp/align-orient-XXXXXX", path[64], path2[64];
	assert_non_null(mkdtemp(dir));
	snprintf(path, sizeof path, "%s/o.nrrd", dir);
	snprintf(path2, sizeof path2, "%s/o2.nrrd", dir);
	align_volume *p = plain_volume(), *v, *w;
	align_error e;
	p->ox = -123.456789012345678;
	AOK(align_nrrd_write(p, path, ALIGN_NRRD_GZIP, 0, &e));
	AOK(align_nrrd_read(path, &v, &e));
	assert_same(p, v);
	size_t len;
	unsigned char *b = stored_as(p, perms[5], (const int[3]){1, 0, 1}, "", &len);
	w = read_ok(b, len, NULL, NULL);
	AOK(align_nrrd_write(w, path2, ALIGN_NRRD_GZIP, 0, &e));
	align_volume_destroy(w);
	AOK(align_nrrd_read(path2, &w, &e));
	assert_same(v, w);
	free(b);
	align_volume_destroy(v);
	align_volume_destroy(w);
	align_volume_destroy(p);
	unlink(path);
	unlink(path2);
	rmdir(dir);
}

/* Header of a 3-D file of n x 1 x 1 voxels. */
static unsigned char *typed(const char *type, const char *endian, const void *d,
                            size_t n, size_t bytes, size_t *len)
{
	char hdr[256];
	snprintf(hdr, sizeof hdr,
	         "NRRD0004\ntype: %s\ndimension: 3\nsizes: %zu 1 1\nendian: %s\n"
	         "encoding: raw\n\n", type, n, endian);
	return cat(hdr, d, bytes, len);
}

static void test_types(void **state)
{
	(void)state;
	size_t n;
	char note[256];
	align_volume *v;

	static const int8_t i8[4] = {-128, -1, 0, 127};
	unsigned char *b = typed("signed char", "little", i8, 4, 4, &n);
	v = read_ok(b, n, NULL, note);
	assert_int_equal(v->type, ALIGN_I16);
	for (size_t i = 0; i < 4; i++)
		assert_true(align_volume_get(v, i, 0, 0) == i8[i]);
	assert_string_equal(note, "line 2: type 'signed char' -> i16: exact");
	align_volume_destroy(v);
	free(b);

	/* int, big-endian: 2^24 + 1 is the first integer a float lacks. */
	static const unsigned char i32be[8] = {0x01, 0x00, 0x00, 0x01, 0xff, 0xff, 0xff, 0xfb};
	b = typed("int", "big", i32be, 2, 8, &n);
	v = read_ok(b, n, NULL, note);
	assert_int_equal(v->type, ALIGN_F32);
	assert_true(align_volume_get(v, 0, 0, 0) == 16777216.0);
	assert_true(align_volume_get(v, 1, 0, 0) == -5.0);
	assert_string_equal(note, "line 2: type 'int' -> f32: 1 of 2 values rounded");
	align_volume_destroy(v);
	free(b);

	uint32_t u32[2] = {4294967295u, 7};
	b = typed("uint32", host_big() ? "big" : "little", u32, 2, 8, &n);
	v = read_ok(b, n, NULL, note);
	assert_true(align_volume_get(v, 0, 0, 0) == 4294967296.0);
	assert_true(align_volume_get(v, 1, 0, 0) == 7.0);
	align_volume_destroy(v);
	free(b);

	/* double, gzip: beyond the float range is infinity. */
	double f64[3] = {0.5, 1e300, -0.1};
	size_t zl;
	unsigned char *z = zip(f64, sizeof f64, 31, &zl);
	char hdr[256];
	snprintf(hdr, sizeof hdr, "NRRD0005\ntype: double\ndimension: 3\nsizes: 1 3 1\n"
	         "endian: %s\nencoding: gzip\n\n", host_big() ? "big" : "little");
	b = cat(hdr, z, zl, &n);
	v = read_ok(b, n, NULL, note);
	assert_true(align_volume_get(v, 0, 0, 0) == 0.5);
	assert_true(isinf(align_volume_get(v, 0, 1, 0)));
	assert_true(align_volume_get(v, 0, 2, 0) == (double)-0.1f);
	assert_string_equal(note, "line 2: type 'double' -> f32: 2 of 3 values rounded");
	align_volume_destroy(v);
	free(b);
	free(z);

	/* A short file of a wider type is still caught before allocating. */
	b = typed("double", "little", f64, 100, 8, &n);
	expect_mem(b, n, NULL, ALIGN_ETRUNCATED, "expected 800 bytes, got 8");
	free(b);
}

static void expect_ascii(const char *type, const char *text, int rc, const char *key)
{
	char hdr[256];
	size_t n;
	snprintf(hdr, sizeof hdr, "NRRD0004\ntype: %s\ndimension: 3\nsizes: 3 1 1\n"
	         "encoding: ascii\n\n", type);
	unsigned char *b = cat(hdr, text, strlen(text), &n);
	expect_mem(b, n, NULL, rc, key);
	free(b);
}

static void test_ascii(void **state)
{
	(void)state;
	size_t n;
	char note[256];
	align_volume *v;

	/* As unu writes it, commas and CRLF too; what follows is not read. */
	static const char six[] = "skipped line\n1 2 3\r\n4,5,\t6\nnot read";
	unsigned char *b = cat("NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: 3 2 1\n"
	                       "encoding: ASCII\nline skip: 1\n\n", six, sizeof six - 1, &n);
	v = read_ok(b, n, NULL, note);
	for (size_t i = 0; i < 6; i++)
		assert_true(align_volume_get(v, i % 3, i / 3, 0) == (double)(i + 1));
	assert_string_equal(note, "");
	align_volume_destroy(v);
	free(b);

	static const char dbl[] = "0.5 -1e-3\nnan";
	b = cat("NRRD0004\ntype: double\ndimension: 3\nsizes: 3 1 1\nencoding: text\n\n",
	        dbl, sizeof dbl - 1, &n);
	v = read_ok(b, n, NULL, note);
	assert_true(align_volume_get(v, 0, 0, 0) == 0.5);
	assert_true(align_volume_get(v, 1, 0, 0) == (double)-1e-3f);
	assert_true(isnan(align_volume_get(v, 2, 0, 0)));
	assert_string_equal(note, "line 2: type 'double' -> f32: 1 of 3 values rounded");
	align_volume_destroy(v);
	free(b);

	/* Across the reader's buffer: 3000 values of up to 5 digits. */
	char *text = malloc(3000 * 6 + 1), hdr[128];
	size_t o = 0;
	for (int i = 0; i < 3000; i++)
		o += (size_t)sprintf(text + o, "%d ", i * 21);
	snprintf(hdr, sizeof hdr, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 1 1 3000\n"
	         "encoding: txt\n\n");
	b = cat(hdr, text, o, &n);
	v = read_ok(b, n, NULL, note);
	for (size_t i = 0; i < 3000; i++)
		assert_true(align_volume_get(v, 0, 0, i) == (double)(i * 21));
	align_volume_destroy(v);
	free(b);
	free(text);

	expect_ascii("int", "1 1.5 2", ALIGN_EFORMAT,
	             "data line 1: '1.5' is not a whole number in the range of type 'int'");
	expect_ascii("uchar", "1\n2\n300", ALIGN_EFORMAT,
	             "data line 3: '300' is not a whole number in the range of type 'uchar'");
	expect_ascii("int8", "-128 127 -129", ALIGN_EFORMAT, "'-129' is not a whole");
	expect_ascii("float", "1 two 3", ALIGN_EFORMAT, "data line 1: 'two' is not a number");
	expect_ascii("float", "1 0x10 3", ALIGN_EFORMAT, "'0x10' is not a number");
	expect_ascii("float", "1    2", ALIGN_ETRUNCATED, "ascii data end after 2 of 3 values");
	expect_ascii("float", "1", ALIGN_ETRUNCATED, "3 values need at least 3 bytes of text");
	expect_ascii("float", "1 2 3333333333333333333333333333333333333333333333333333333"
	             "33333333333333333333333", ALIGN_EFORMAT, "is too long");
}

/* A "bzip2" decoder for the tests: the stream is the data itself. */
static int copy_decoder(void *ctx, const void *in, size_t in_len, uint64_t skip,
                        void *out, size_t out_len, align_error *err)
{
	int *calls = ctx;
	++*calls;
	if (in_len < skip + out_len) {
		snprintf(err->msg, sizeof err->msg, "stream ends after %zu bytes", in_len);
		return ALIGN_ETRUNCATED;
	}
	if (in_len > skip + out_len) {
		snprintf(err->msg, sizeof err->msg, "holds more");
		return ALIGN_EFORMAT;
	}
	memcpy(out, (const unsigned char *)in + skip, out_len);
	return 0;
}

static void test_decoder(void **state)
{
	(void)state;
	int calls = 0;
	const align_nrrd_opts bz = {0, copy_decoder, &calls, 0};
	static const unsigned char d[10] = {9, 9, 1, 2, 3, 4, 5, 6, 7, 8};
	size_t n;

	/* The byte skip counts decoded bytes. */
	unsigned char *b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
	                       "encoding: bzip2\nbyte skip: 2\n\n", d, 10, &n);
	align_volume *v = read_ok(b, n, &bz, NULL);
	assert_memory_equal(v->data, d + 2, 8);
	assert_int_equal(calls, 1);
	align_volume_destroy(v);
	free(b);

	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: bz2\n\n", d, 9, &n);
	expect_mem_opts(b, n, NULL, &bz, ALIGN_EFORMAT, "data: holds more");
	expect_mem_opts(b, n - 2, NULL, &bz, ALIGN_ETRUNCATED, "data: stream ends after 7 bytes");
	expect_mem(b, n, NULL, ALIGN_EUNSUPPORTED, "alignctl reads it");
	free(b);

	/* From a detached file, after a line skip, converting its type. */
	char dir[] = "/tmp/align-bz-XXXXXX", path[64];
	assert_non_null(mkdtemp(dir));
	snprintf(path, sizeof path, "%s/d.raw.bz2", dir);
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	fputs("line\n", f);
	int8_t s8[8] = {-1, -2, -3, -4, 5, 6, 7, 8};
	assert_int_equal(fwrite(s8, 1, 8, f), 8);
	assert_int_equal(fclose(f), 0);
	static const char h[] = "NRRD0004\ntype: int8\ndimension: 3\nsizes: 2 2 2\n"
	                        "encoding: bzip2\nline skip: 1\ndata file: d.raw.bz2\n";
	align_error e;
	AOK(align_nrrd_read_mem_opts(h, sizeof h - 1, dir, &bz, &v, &e));
	assert_true(align_volume_get(v, 1, 1, 0) == -4 && align_volume_get(v, 1, 1, 1) == 8);
	assert_string_equal(e.msg, "line 2: type 'int8' -> i16: exact");
	align_volume_destroy(v);
	unlink(path);
	rmdir(dir);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_permuted_and_flipped),
		cmocka_unit_test(test_ignore_orientation),
		cmocka_unit_test(test_oblique),
		cmocka_unit_test(test_direction_forms),
		cmocka_unit_test(test_origin_roundtrip),
		cmocka_unit_test(test_types),
		cmocka_unit_test(test_ascii),
		cmocka_unit_test(test_decoder),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
