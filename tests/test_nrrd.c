/* NRRD and raw files: round trips, hand-written headers, errors, fuzzing. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include "nrrdutil.h"

static char tmpdir[64];

static int make_dir(void **state)
{
	(void)state;
	strcpy(tmpdir, "/tmp/align-nrrd-XXXXXX");
	return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_dir(void **state)
{
	(void)state;
	DIR *d = opendir(tmpdir);
	struct dirent *e;
	char p[sizeof tmpdir + 258];
	if (!d)
		return -1;
	while ((e = readdir(d)) != NULL) {
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
		unlink(p);
	}
	closedir(d);
	return rmdir(tmpdir);
}

static const char *tpath(const char *name)
{
	static char p[256];
	snprintf(p, sizeof p, "%s/%s", tmpdir, name);
	return p;
}

static void write_file(const char *path, const void *buf, size_t len)
{
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	assert_int_equal(fwrite(buf, 1, len, f), len);
	assert_int_equal(fclose(f), 0);
}

static int file_exists(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0;
}


static void expect_text(const char *hdr, size_t data_len, int rc,
                        const char *key)
{
	size_t n;
	unsigned char *zeros = calloc(data_len + 1, 1);
	unsigned char *b = cat(hdr, zeros, data_len, &n);
	expect_mem(b, n, NULL, rc, key);
	free(b);
	free(zeros);
}

static unsigned char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	assert_int_equal(fseek(f, 0, SEEK_END), 0);
	long n = ftell(f);
	assert_true(n >= 0);
	rewind(f);
	unsigned char *b = malloc((size_t)n + 1);
	assert_non_null(b);
	assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
	fclose(f);
	*len = (size_t)n;
	return b;
}

static void test_roundtrip(void **state)
{
	(void)state;
	static const int types[] = {ALIGN_U8, ALIGN_U16, ALIGN_I16, ALIGN_F32};
	for (int t = 0; t < 4; t++)
	for (int enc = 0; enc < 2; enc++)
	for (int det = 0; det < 2; det++) {
		align_volume *v, *w = NULL;
		align_error e;
		char name[64], data[64];
		size_t len;
		snprintf(name, sizeof name, "rt_%d_%d_%d.%s", t, enc, det,
		         det ? "nhdr" : "nrrd");
		snprintf(data, sizeof data, "rt_%d_%d_%d.raw%s", t, enc, det,
		         enc ? ".gz" : "");
		AOK(align_volume_create(&v, 7, 5, 3, types[t]));
		fill_random(v, 1234 + (uint64_t)t);
		v->sx = 0.1;
		v->sy = 1.0 / 3.0;
		v->sz = 2.5e-7;
		v->ox = -0.1;
		v->oy = 1e300;
		v->oz = -0.0;
		AOK(align_nrrd_write(v, tpath(name), enc, det, &e));
		assert_int_equal(file_exists(tpath(data)), det);
		if (align_nrrd_read(tpath(name), &w, &e) != 0)
			fail_msg("%s: %s", name, e.msg);
		assert_same(v, w);
		align_volume_destroy(w);
		/* The same through memory (the detached data via the directory). */
		unsigned char *b = slurp(tpath(name), &len);
		w = NULL;
		if (align_nrrd_read_mem(b, len, tmpdir, &w, &e) != 0)
			fail_msg("%s (mem): %s", name, e.msg);
		assert_same(v, w);
		align_volume_destroy(w);
		if (det)
			expect_mem(b, len, NULL, ALIGN_EUNSUPPORTED, "data file");
		free(b);
		align_volume_destroy(v);
		unlink(tpath(name));
		unlink(tpath(data));
	}
}

static void test_big_endian(void **state)
{
	(void)state;
	static const unsigned char i16[] = {0x01, 0x02, 0xff, 0xfe};
	static const unsigned char f32[] = {0x3f, 0xc0, 0x00, 0x00,
	                                    0xc1, 0x20, 0x00, 0x00};
	align_volume *v;
	align_error e;
	size_t n;
	unsigned char *b = cat("NRRD0004\ntype: short\ndimension: 3\n"
	                       "sizes: 2 1 1\nendian: big\nencoding: raw\n\n",
	                       i16, sizeof i16, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 258.0);
	assert_true(align_volume_get(v, 1, 0, 0) == -2.0);
	align_volume_destroy(v);
	free(b);

	b = cat("NRRD0005\ntype: unsigned short\ndimension: 3\n"
	        "sizes: 1 1 2\nendian: big\nencoding: raw\n\n", i16, sizeof i16, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 258.0);
	assert_true(align_volume_get(v, 0, 0, 1) == 65534.0);
	align_volume_destroy(v);
	free(b);

	/* big-endian float in a file, gzip-compressed: 1.5 and -10. */
	size_t zl;
	unsigned char *z = zip(f32, sizeof f32, 31, &zl);
	b = cat("NRRD0004\ntype: float\ndimension: 3\nsizes: 1 2 1\n"
	        "endian: big\nencoding: gz\n\n", z, zl, &n);
	write_file(tpath("be.nrrd"), b, n);
	AOK(align_nrrd_read(tpath("be.nrrd"), &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 1.5);
	assert_true(align_volume_get(v, 0, 1, 0) == -10.0);
	align_volume_destroy(v);
	unlink(tpath("be.nrrd"));
	free(b);
	free(z);
}

static void test_bad_headers(void **state)
{
	(void)state;
#define H(body) "NRRD0004\n" body
#define OK3 "type: uint8\ndimension: 3\n"
	static const struct {
		const char *text;
		size_t data;
		int rc;
		const char *key;
	} cases[] = {
		{"NRRX0004\ntype: uint8\n\n", 0, ALIGN_EFORMAT, "magic"},
		{"P5\n2 2\n255\n", 4, ALIGN_EFORMAT, "not a NRRD"},
		{"", 0, ALIGN_EFORMAT, "NRRD"},
		{"NRRD0009\n" OK3 "sizes: 1 1 1\nencoding: raw\n\n", 1,
		 ALIGN_EUNSUPPORTED, "version 9"},
		{H(OK3 "encoding: raw\n\n"), 8, ALIGN_EFORMAT, "missing field 'sizes'"},
		{H("dimension: 3\nsizes: 2 2 2\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "missing field 'type'"},
		{H("type: uint8\nsizes: 2 2 2\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "missing field 'dimension'"},
		{H(OK3 "sizes: 2 2 2\n\n"), 8, ALIGN_EFORMAT, "missing field 'encoding'"},
		{H(OK3 "sizes: 2 2\nencoding: raw\n\n"), 4, ALIGN_EFORMAT,
		 "line 4: sizes has 2 values but dimension is 3"},
		{H(OK3 "sizes: 2 2 2 2\nencoding: raw\n\n"), 16, ALIGN_EFORMAT,
		 "dimension is 3"},
		{H(OK3 "sizes: 2 2 2\nspacings: 1 1\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "spacings has 2 values"},
		{H("dimension: 3\ntype: u9\nsizes: 2 2 2\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "line 3: unknown type 'u9'"},
		{H("dimension: 3\ntype: long long\nsizes: 2 2 2\nencoding: raw\n\n"), 64,
		 ALIGN_EUNSUPPORTED, "line 3: type 'long long' is not supported"},
		{H("dimension: 3\ntype: block\nsizes: 2 2 2\nencoding: raw\n\n"), 64,
		 ALIGN_EUNSUPPORTED, "type 'block' is not supported"},
		{H(OK3 "sizes: 2 2 2\nencoding: bzip2\n\n"), 8, ALIGN_EUNSUPPORTED,
		 "line 5: encoding 'bzip2': libalign links no bzip2; alignctl reads it"},
		{H(OK3 "sizes: 2 2 2\nencoding: hex\n\n"), 8, ALIGN_EUNSUPPORTED,
		 "encoding 'hex' is not supported"},
		{H(OK3 "sizes: 2 2 2\nencoding: ascii\n\n"), 8, ALIGN_EFORMAT,
		 "is not a number"},
		{H(OK3 "sizes: 2 2 2\nencoding: lzma9\n\n"), 8, ALIGN_EFORMAT,
		 "unknown encoding"},
		{H("type: float\ndimension: 3\nsizes: 1073741824 1073741824 1073741824\n"
		   "encoding: raw\n\n"), 0, ALIGN_EOVERFLOW,
		 "sizes 1073741824 1073741824 1073741824 overflow"},
		{H(OK3 "sizes: 99999999999999999999999 1 1\nencoding: raw\n\n"), 0,
		 ALIGN_EOVERFLOW, "overflow"},
		{H(OK3 "sizes: 2 0 2\nencoding: raw\n\n"), 0, ALIGN_EDIMS,
		 "size 0 on axis 1"},
		{H(OK3 "sizes: 2 2 1073741825\nencoding: raw\n\n"), 0, ALIGN_EDIMS,
		 "above 2^30"},
		{H(OK3 "sizes: 2 -2 2\nencoding: raw\n\n"), 0, ALIGN_EFORMAT,
		 "bad size '-2'"},
		{H(OK3 "sizes: 128 128 128\nencoding: raw\n\n"), 1000,
		 ALIGN_ETRUNCATED, "data: expected 2097152 bytes, got 1000"},
		{H("type: uint8\ndimension: 2\nsizes: 2 2\nencoding: raw\n\n"), 4,
		 ALIGN_EUNSUPPORTED, "dimension 2"},
		{H("type: uint8\ndimension: 4\nsizes: 3 2 2 2\nencoding: raw\n\n"), 24,
		 ALIGN_EUNSUPPORTED, "first size of 1"},
		{H("type: uint8\ndimension: 0\nsizes: 2 2 2\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "bad dimension"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\ncolour: red\n\n"), 8,
		 ALIGN_EFORMAT, "line 6: unknown field 'colour'"},
		{H(OK3 "sizes: 2 2 2\nsizes: 2 2 2\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "twice"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\nendian: middle\n\n"), 8,
		 ALIGN_EFORMAT, "unknown endian"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\nno colon here\n\n"), 8,
		 ALIGN_EFORMAT, "line 6: expected 'field: value'"},
		{H(OK3 "sizes: 2 2 2\nspacings: 1 0 1\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "bad spacing '0'"},
		{H(OK3 "sizes: 2 2 2\nspacings: 1 x 1\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "bad spacing 'x'"},
		{H(OK3 "sizes: 2 2 2\nspace directions: (1,0,0) (0,1 (0,0,1)\n"
		   "encoding: raw\n\n"), 8, ALIGN_EFORMAT, "space directions"},
		{H(OK3 "sizes: 2 2 2\nspace directions: (1,0,0) (0,0,0) (0,0,1)\n"
		   "encoding: raw\n\n"), 8, ALIGN_EFORMAT, "a zero vector"},
		{H(OK3 "sizes: 2 2 2\nspace directions: (1,0,0) (0,inf,0) (0,0,1)\n"
		   "encoding: raw\n\n"), 8, ALIGN_EFORMAT, "an infinite vector"},
		{H(OK3 "sizes: 2 2 2\nspace directions: (1,0,0) (0,1) (0,0,1)\n"
		   "encoding: raw\n\n"), 8, ALIGN_EFORMAT, "of 3 and of 2 components"},
		{H(OK3 "sizes: 2 2 2\nspace directions: (1,0,0) (0,1,0)\n"
		   "encoding: raw\n\n"), 8, ALIGN_EFORMAT,
		 "space directions has 2 values but dimension is 3"},
		{H(OK3 "sizes: 2 2 2\nspacings: 1 1 1\nspace directions: (1,0,0) (0,1,0) "
		   "(0,0,1)\nencoding: raw\n\n"), 8, ALIGN_EFORMAT,
		 "line 5: spacings and space directions (line 6) both given"},
		{H(OK3 "sizes: 2 2 2\nspace origin: (1,2)x\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "line 5: bad space origin"},
		{H(OK3 "sizes: 2 2 2\nspace origin: (1,-inf,3)\nencoding: raw\n\n"), 8,
		 ALIGN_EFORMAT, "line 5: space origin '(1,-inf,3)' is not finite"},
		{H(OK3 "sizes: 2 2 2\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n"
		   "space origin: (1,2)\nencoding: raw\n\n"), 8, ALIGN_EFORMAT,
		 "space origin of 2 components, space directions of 3"},
		{H(OK3 "sizes: 2 2 2\nencoding: gzip\nbyte skip: -1\n\n"), 8,
		 ALIGN_EFORMAT, "byte skip -1"},
		{H(OK3 "sizes: 2 2 2\nencoding: ascii\nbyte skip: -1\n\n"), 8,
		 ALIGN_EFORMAT, "byte skip -1 needs encoding raw"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\nbyte skip: -2\n\n"), 8,
		 ALIGN_EFORMAT, "bad byte skip"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\nline skip: 3\n\n"), 8,
		 ALIGN_ETRUNCATED, "line skip 3"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\nbyte skip: 9\n\n"), 8,
		 ALIGN_ETRUNCATED, "byte skip 9"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\nbyte skip: -1\n\n"), 7,
		 ALIGN_ETRUNCATED, "expected 8 bytes, got 7"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\ndata file: LIST\n"), 0,
		 ALIGN_EUNSUPPORTED, "LIST"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\ndata file: s%03d.raw 1 9 1\n"), 0,
		 ALIGN_EUNSUPPORTED, "multi-file"},
		{H(OK3 "sizes: 2 2 2\nencoding: raw\ndata file: v.raw\n"), 0,
		 ALIGN_EUNSUPPORTED, "detached data file 'v.raw'"},
		{H(OK3 "sizes: 2 2 2\nencoding: gzip\n\n"), 8, ALIGN_EFORMAT,
		 "gzip"},
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
		expect_text(cases[i].text, cases[i].data, cases[i].rc, cases[i].key);

	/* NUL inside the header; NULL arguments. */
	static const char nul[] = "NRRD0004\ntype: uint8\0\ndimension: 3\n\n";
	expect_mem(nul, sizeof nul - 1, NULL, ALIGN_EFORMAT, "NUL");
	align_volume *v;
	assert_int_equal(align_nrrd_read_mem(NULL, 0, NULL, &v, NULL), ALIGN_EINVAL);
	assert_int_equal(align_nrrd_read_mem("NRRD0004\n", 9, NULL, NULL, NULL),
	                 ALIGN_EINVAL);
	assert_int_equal(align_nrrd_read(NULL, &v, NULL), ALIGN_EINVAL);
#undef H
#undef OK3
}

#define GZ_HDR "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n\n"

/* GZ_HDR followed by z[0..zl); expect rc with key. */
static void expect_gz(const unsigned char *z, size_t zl, int rc, const char *key)
{
	size_t n;
	unsigned char *b = cat(GZ_HDR, z, zl, &n);
	expect_mem(b, n, NULL, rc, key);
	free(b);
}

/* A gzip member of len bytes of in whose header carries a file name of
 * namelen bytes: its length set to the byte. */
static unsigned char *zip_named(const void *in, size_t len, size_t namelen, size_t *out_len)
{
	z_stream zs;
	memset(&zs, 0, sizeof zs);
	assert_int_equal(deflateInit2(&zs, 9, Z_DEFLATED, 31, 8, Z_DEFAULT_STRATEGY), Z_OK);
	char *name = malloc(namelen + 1);
	memset(name, 'n', namelen);
	name[namelen] = '\0';
	gz_header h;
	memset(&h, 0, sizeof h);
	h.name = (Bytef *)name;
	assert_int_equal(deflateSetHeader(&zs, &h), Z_OK);
	size_t cap = deflateBound(&zs, (uLong)len) + namelen + 64;
	unsigned char *out = malloc(cap);
	zs.next_in = (Bytef *)(uintptr_t)in;
	zs.avail_in = (uInt)len;
	zs.next_out = out;
	zs.avail_out = (uInt)cap;
	assert_int_equal(deflate(&zs, Z_FINISH), Z_STREAM_END);
	*out_len = cap - zs.avail_out;
	deflateEnd(&zs);
	free(name);
	return out;
}

/* A further member whose first byte ends one read of the file and whose
 * second begins the next is found all the same: the data's member padded
 * (by its name) to end one byte short of the reader's 64 KiB, then for
 * each length around it. */
static void test_gzip_member_at_a_read_boundary(void **state)
{
	(void)state;
	unsigned char raw[64] = {0}, one = 7;
	size_t l0, zl2;
	free(zip_named(raw, sizeof raw, 100, &l0));
	unsigned char *z2 = zip_named(&one, 1, 0, &zl2);
	for (size_t want = 65533; want <= 65537; want++) {
		size_t zl;
		unsigned char *z = zip_named(raw, sizeof raw, 100 + want - l0, &zl);
		assert_int_equal(zl, want);
		FILE *f = fopen(tpath("boundary.nrrd"), "wb");
		assert_non_null(f);
		fputs(GZ_HDR, f);
		fwrite(z, 1, zl, f);
		fwrite(z2, 1, zl2, f);
		fclose(f);
		align_volume *v = NULL;
		align_error e = {0, ""};
		int rc = align_nrrd_read(tpath("boundary.nrrd"), &v, &e);
		if (rc != ALIGN_EFORMAT || !strstr(e.msg, "holds more data than sizes say"))
			fail_msg("first member of %zu bytes: %s '%s'", zl, align_err_name(rc), e.msg);
		free(z);
	}
	free(z2);
}

static void test_gzip(void **state)
{
	(void)state;
	unsigned char raw[128], *z, *b;
	size_t zl, n;
	align_volume *v;
	align_error e;
	uint64_t seed = 77;
	for (size_t i = 0; i < sizeof raw; i++)
		raw[i] = (unsigned char)(tu_rand(&seed) >> 60);

	/* Exactly 64 bytes: fine, as gzip, as zlib, and as two members. */
	z = zip(raw, 64, 31, &zl);
	b = cat(GZ_HDR, z, zl, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_memory_equal(v->data, raw, 64);
	align_volume_destroy(v);
	free(b);
	expect_gz(z, zl / 2, ALIGN_ETRUNCATED, "gzip stream ends after");
	expect_gz(z, zl - 4, ALIGN_ETRUNCATED, "truncated");
	z[zl - 5] ^= 0x55; /* the CRC-32 */
	expect_gz(z, zl, ALIGN_ECHECKSUM, "incorrect data check");
	free(z);

	z = zip(raw, 64, 15, &zl);
	b = cat(GZ_HDR, z, zl, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_memory_equal(v->data, raw, 64);
	align_volume_destroy(v);
	free(b);
	free(z);

	size_t z1l, z2l;
	unsigned char *z1 = zip(raw, 40, 31, &z1l), *z2 = zip(raw + 40, 24, 31, &z2l);
	b = malloc(strlen(GZ_HDR) + z1l + z2l);
	memcpy(b, GZ_HDR, strlen(GZ_HDR));
	memcpy(b + strlen(GZ_HDR), z1, z1l);
	memcpy(b + strlen(GZ_HDR) + z1l, z2, z2l);
	AOK(align_nrrd_read_mem(b, strlen(GZ_HDR) + z1l + z2l, NULL, &v, &e));
	assert_memory_equal(v->data, raw, 64);
	align_volume_destroy(v);
	free(b);
	/* After the 64 bytes a further member may add nothing; other bytes
	 * after the stream are not the data's. */
	unsigned char *z0 = zip(raw, 64, 31, &zl), *ze;
	size_t zel;
	ze = zip(raw, 0, 31, &zel);
	const struct { const unsigned char *tail; size_t len; int rc; } after[] = {
		{z2, z2l, ALIGN_EFORMAT}, {ze, zel, 0}, {(const unsigned char *)"\nabc", 4, 0},
	};
	for (size_t i = 0; i < sizeof after / sizeof after[0]; i++) {
		unsigned char *t = malloc(zl + after[i].len);
		memcpy(t, z0, zl);
		memcpy(t + zl, after[i].tail, after[i].len);
		if (after[i].rc) {
			expect_gz(t, zl + after[i].len, after[i].rc, "holds more data than sizes say");
		} else {
			unsigned char *bt = cat(GZ_HDR, t, zl + after[i].len, &n);
			AOK(align_nrrd_read_mem(bt, n, NULL, &v, &e));
			assert_memory_equal(v->data, raw, 64);
			align_volume_destroy(v);
			free(bt);
		}
		free(t);
	}
	free(z0);
	free(ze);
	free(z1);
	free(z2);

	/* Byte skip counts decompressed bytes. */
	z = zip(raw, 70, 31, &zl);
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\n"
	        "encoding: gzip\nbyte skip: 6\n\n", z, zl, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_memory_equal(v->data, raw + 6, 64);
	align_volume_destroy(v);
	free(b);
	free(z);

	/* More data than sizes say; and a bomb (64 MiB of zeros for 64 bytes). */
	z = zip(raw, 65, 31, &zl);
	expect_gz(z, zl, ALIGN_EFORMAT, "more data than sizes say");
	free(z);
	unsigned char *zeros = calloc((size_t)64 << 20, 1);
	assert_non_null(zeros);
	z = zip(zeros, (size_t)64 << 20, 31, &zl);
	free(zeros);
	expect_gz(z, zl, ALIGN_EFORMAT, "more data than sizes say");
	free(z);

	/* Not gzip at all; and sizes no deflate stream of this length can fill. */
	expect_gz(raw, 64, ALIGN_EFORMAT, "corrupt gzip");
	z = zip(raw, 64, 31, &zl);
	b = cat("NRRD0004\ntype: float\ndimension: 3\nsizes: 1024 1024 1024\n"
	        "endian: little\nencoding: gzip\n\n", z, zl, &n);
	expect_mem(b, n, NULL, ALIGN_ETRUNCATED, "cannot hold");
	free(b);
	free(z);
}

static void test_detached(void **state)
{
	(void)state;
	static const char hdr[] = "NRRD0004\ntype: uint8\ndimension: 3\n"
	                          "sizes: 2 2 2\nencoding: raw\ndata file: nothere.raw\n";
	align_volume *v = NULL;
	align_error e;
	write_file(tpath("missing.nhdr"), hdr, sizeof hdr - 1);
	assert_int_equal(align_nrrd_read(tpath("missing.nhdr"), &v, &e), ALIGN_EIO);
	assert_non_null(strstr(e.msg, "nothere.raw"));
	assert_non_null(strstr(e.msg, strerror(ENOENT)));
	assert_null(v);

	/* Found beside the header, with a line skip and a byte skip. */
	static const char data[] = "junk line\nxyz\x01\x02\x03\x04\x05\x06\x07\x08";
	write_file(tpath("d.raw"), data, sizeof data - 1);
	static const char hdr2[] = "NRRD0004\ntype: uint8\ndimension: 3\n"
	                           "sizes: 2 2 2\nencoding: raw\ndata file: d.raw\n"
	                           "line skip: 1\nbyte skip: 3\n\nignored";
	write_file(tpath("d.nhdr"), hdr2, sizeof hdr2 - 1);
	AOK(align_nrrd_read(tpath("d.nhdr"), &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 1.0);
	assert_true(align_volume_get(v, 1, 1, 1) == 8.0);
	align_volume_destroy(v);

	/* byte skip -1: the last bytes of the data file. */
	static const char hdr3[] = "NRRD0004\ntype: uint8\ndimension: 3\n"
	                           "sizes: 2 2 1\nencoding: raw\ndata file: d.raw\n"
	                           "byte skip: -1\n";
	write_file(tpath("d3.nhdr"), hdr3, sizeof hdr3 - 1);
	AOK(align_nrrd_read(tpath("d3.nhdr"), &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 5.0);
	assert_true(align_volume_get(v, 1, 1, 0) == 8.0);
	align_volume_destroy(v);

	assert_int_equal(align_nrrd_read(tpath("no-such.nrrd"), &v, &e), ALIGN_EIO);
	assert_non_null(strstr(e.msg, "no-such.nrrd"));
	unlink(tpath("missing.nhdr"));
	unlink(tpath("d.raw"));
	unlink(tpath("d.nhdr"));
	unlink(tpath("d3.nhdr"));
}

static void test_header_features(void **state)
{
	(void)state;
	static const unsigned char d8[8] = {1, 2, 3, 4, 5, 6, 7, 8};
	align_volume *v;
	align_error e;
	size_t n;
	unsigned char *b;

	/* Comments, key/values, ignored fields, CRLF, nan spacing, 4-D; a
	 * negative spacing is a flipped axis (teem's unu flip writes one). */
	b = cat("NRRD0005\r\n# a comment\r\nContent: test\r\ntype:  UChar \r\n"
	        "dimension: 4\r\nspace: right-anterior-superior\r\n"
	        "sizes: 1 2 2 2\r\nkinds: scalar domain domain domain\r\n"
	        "centers: ??? cell cell cell\r\nspacings: nan 0.5 NaN -3\r\n"
	        "my key:=a: value\r\nendian: big\r\nencoding: raw\r\n\r\n",
	        d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_int_equal(v->nx, 2);
	assert_int_equal(v->type, ALIGN_U8);
	assert_true(v->sx == 0.5 && v->sy == 1.0 && v->sz == 3.0);
	static const unsigned char zflip[8] = {5, 6, 7, 8, 1, 2, 3, 4};
	assert_memory_equal(v->data, zflip, 8);
	assert_true(v->ox == 0 && v->oy == 0 && v->oz == -3);
	align_volume_destroy(v);
	free(b);

	/* space directions give spacing and orientation; origin kept. */
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
	        "space dimension: 3\nspace directions: (0.5,0,0) (0, 2,0) (0,0,1)\n"
	        "space origin: (1,2,3)\nencoding: raw\n\n", d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_true(v->sx == 0.5 && v->sy == 2.0 && v->sz == 1.0);
	assert_true(v->ox == 1.0 && v->oy == 2.0 && v->oz == 3.0);
	assert_memory_equal(v->data, d8, 8);
	assert_int_equal(e.code, 0);
	assert_string_equal(e.msg, "");
	align_volume_destroy(v);
	free(b);

	/* No spacing at all: 1. */
	b = cat("NRRD0001\ntype: uint8\ndimension: 3\nsizes: 1 1 8\nencoding: raw\n\n",
	        d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_true(v->sx == 1.0 && v->sy == 1.0 && v->sz == 1.0);
	assert_true(align_volume_get(v, 0, 0, 3) == 4.0);
	align_volume_destroy(v);
	free(b);

	/* Raw data past the sizes: refused, naming both lengths. */
	b = cat("NRRD0001\ntype: uint8\ndimension: 3\nsizes: 1 1 4\nencoding: raw\n\n",
	        d8, 8, &n);
	v = NULL;
	assert_int_equal(align_nrrd_read_mem(b, n, NULL, &v, &e), ALIGN_EFORMAT);
	assert_null(v);
	assert_non_null(strstr(e.msg, "4 bytes past the 4"));
	free(b);

	/* Attached byte skip -1: the last bytes. */
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 2\nencoding: raw\n"
	        "byte skip: -1\n\n", d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 7.0);
	align_volume_destroy(v);
	free(b);
}

static void test_raw_read(void **state)
{
	(void)state;
	static const unsigned char le[] = {1, 0, 2, 0, 0, 1, 0xff, 0xff, 5, 0, 6, 0};
	align_volume *v = NULL;
	align_error e;
	write_file(tpath("v.raw"), le, sizeof le);
	AOK(align_raw_read(tpath("v.raw"), 3, 2, 1, ALIGN_U16, 0, &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 1.0);
	assert_true(align_volume_get(v, 2, 0, 0) == 256.0);
	assert_true(align_volume_get(v, 0, 1, 0) == 65535.0);
	assert_true(align_volume_get(v, 2, 1, 0) == 6.0);
	assert_true(v->sx == 1.0);
	align_volume_destroy(v);
	AOK(align_raw_read(tpath("v.raw"), 1, 2, 3, ALIGN_I16, 1, &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 256.0);
	assert_true(align_volume_get(v, 0, 1, 0) == 512.0);
	assert_true(align_volume_get(v, 0, 1, 1) == -1.0);
	align_volume_destroy(v);
	v = NULL;
	assert_int_equal(align_raw_read(tpath("v.raw"), 7, 1, 1, ALIGN_U16, 0, &v, &e),
	                 ALIGN_ETRUNCATED);
	assert_non_null(strstr(e.msg, "needs 14"));
	assert_int_equal(align_raw_read(tpath("v.raw"), 5, 1, 1, ALIGN_U16, 0, &v, &e),
	                 ALIGN_EFORMAT);
	assert_int_equal(align_raw_read(tpath("v.raw"), 0, 1, 1, ALIGN_U16, 0, &v, &e),
	                 ALIGN_EDIMS);
	assert_int_equal(align_raw_read(tpath("v.raw"), 1, 1, 1, 9, 0, &v, &e),
	                 ALIGN_EINVAL);
	assert_int_equal(align_raw_read(tpath("none.raw"), 1, 1, 1, ALIGN_U8, 0, &v, &e),
	                 ALIGN_EIO);
	assert_non_null(strstr(e.msg, strerror(ENOENT)));
	assert_int_equal(align_raw_read(NULL, 1, 1, 1, ALIGN_U8, 0, &v, &e),
	                 ALIGN_EINVAL);
	assert_null(v);
	unlink(tpath("v.raw"));
}

static void test_write_errors(void **state)
{
	(void)state;
	align_volume *v;
	align_error e;
	AOK(align_volume_create(&v, 2, 2, 2, ALIGN_U8));
	assert_int_equal(align_nrrd_write(v, tpath("w.nrrd"), 2, 0, &e), ALIGN_EINVAL);
	assert_int_equal(align_nrrd_write(NULL, tpath("w.nrrd"), 0, 0, &e), ALIGN_EINVAL);
	assert_int_equal(align_nrrd_write(v, NULL, 0, 0, &e), ALIGN_EINVAL);
	v->sy = NAN;
	assert_int_equal(align_nrrd_write(v, tpath("w.nrrd"), 0, 0, &e), ALIGN_EINVAL);
	assert_non_null(strstr(e.msg, "spacing"));
	v->sy = -1;
	assert_int_equal(align_nrrd_write(v, tpath("w.nrrd"), 0, 0, &e), ALIGN_EINVAL);
	v->sy = 1;
	v->oz = INFINITY;
	assert_int_equal(align_nrrd_write(v, tpath("w.nrrd"), 0, 0, &e), ALIGN_EINVAL);
	assert_non_null(strstr(e.msg, "origin"));
	v->oz = 0;
	v->type = 0;
	assert_int_equal(align_nrrd_write(v, tpath("w.nrrd"), 0, 0, &e), ALIGN_EINVAL);
	v->type = ALIGN_U8;
	assert_int_equal(align_nrrd_write(v, "/nonexistent-dir/x.nrrd", 0, 0, &e),
	                 ALIGN_EIO);
	assert_non_null(strstr(e.msg, strerror(ENOENT)));
	assert_false(file_exists(tpath("w.nrrd")));
	/* A name without .nhdr gets .raw appended. */
	AOK(align_nrrd_write(v, tpath("plain"), ALIGN_NRRD_RAW, 1, &e));
	assert_true(file_exists(tpath("plain.raw")));
	align_volume *w;
	AOK(align_nrrd_read(tpath("plain"), &w, &e));
	assert_same(v, w);
	align_volume_destroy(w);
	align_volume_destroy(v);
	unlink(tpath("plain"));
	unlink(tpath("plain.raw"));
}

/* The tester's findings: a flip said by a negative spacing, an endian
 * guessed, a NaN direction's unclear message. */
static void test_flips_endian_nan(void **state)
{
	(void)state;
	static const unsigned char d8[8] = {1, 2, 3, 4, 5, 6, 7, 8};
	static const unsigned char xflip[8] = {2, 1, 4, 3, 6, 5, 8, 7};
	align_volume *v, *w;
	align_error e;
	size_t n;
	unsigned char *b;

	/* spacings -2 1 1: x flipped, the same volume as space directions
	 * (-2,0,0) (0,1,0) (0,0,1), origin and all. */
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: -2 1 1\n"
	        "encoding: raw\n\n", d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	free(b);
	assert_string_equal(e.msg, "");
	assert_true(v->sx == 2 && v->sy == 1 && v->sz == 1 && v->ox == -2);
	assert_memory_equal(v->data, xflip, 8);
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace dimension: 3\n"
	        "space directions: (-2,0,0) (0,1,0) (0,0,1)\nencoding: raw\n\n", d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &w, &e));
	free(b);
	assert_true(w->sx == v->sx && w->ox == v->ox && w->oy == v->oy && w->oz == v->oz);
	assert_memory_equal(v->data, w->data, 8);
	align_volume_destroy(v);
	align_volume_destroy(w);
	/* Ignoring orientation: lengths only, stored order, said. */
	align_nrrd_opts ign = {ALIGN_IGNORE_ORIENTATION, NULL, NULL, 0};
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspacings: 1 1 -3\n"
	        "encoding: raw\n\n", d8, 8, &n);
	AOK(align_nrrd_read_mem_opts(b, n, NULL, &ign, &v, &e));
	free(b);
	assert_true(v->sz == 3 && v->oz == 0);
	assert_memory_equal(v->data, d8, 8);
	assert_non_null(strstr(e.msg, "line 5: spacings 1 1 -3 taken as lengths only"));
	align_volume_destroy(v);

	/* Multi-byte binary samples need endian; bytes and text do not. */
	b = cat("NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2 2 1\nencoding: raw\n\n",
	        d8, 8, &n);
	expect_mem(b, n, NULL, ALIGN_EFORMAT, "missing field 'endian': samples of type "
	           "'uint16' are 2 bytes in a binary encoding");
	free(b);
	static const char *const kinds[] = {"float", "int", "double", "short", NULL};
	for (int i = 0; kinds[i]; i++) {
		char h[160];
		int k = snprintf(h, sizeof h, "NRRD0004\ntype: %s\ndimension: 3\nsizes: 1 1 1\n"
		                 "encoding: gzip\n\n", kinds[i]);
		expect_mem(h, (size_t)k, NULL, ALIGN_EFORMAT, "missing field 'endian'");
	}
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n",
	        d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	align_volume_destroy(v);
	free(b);
	static const char ascii[] = "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 2 1 1\n"
	                            "encoding: ascii\n\n300 7\n";
	AOK(align_nrrd_read_mem(ascii, sizeof ascii - 1, NULL, &v, &e));
	assert_true(align_volume_get(v, 0, 0, 0) == 300);
	align_volume_destroy(v);

	/* NaN in some components of a vector: named, with its text. */
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace dimension: 3\n"
	        "space directions: (1,0,0) (0,nan,0) (0,0,1)\nencoding: raw\n\n", d8, 8, &n);
	expect_mem(b, n, NULL, ALIGN_EFORMAT, "line 6: space directions: axis 1: '(0,nan,0)' "
	           "has NaN in some but not all components");
	free(b);
	/* The same for the origin; all NaN is an unknown origin, 0. */
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace dimension: 3\n"
	        "space origin: (nan,0,0)\nencoding: raw\n\n", d8, 8, &n);
	expect_mem(b, n, NULL, ALIGN_EFORMAT, "line 6: space origin '(nan,0,0)' has NaN in some "
	           "but not all components");
	free(b);
	b = cat("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nspace dimension: 3\n"
	        "space origin: (nan,nan,nan)\nencoding: raw\n\n", d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	assert_true(v->ox == 0 && v->oy == 0 && v->oz == 0);
	align_volume_destroy(v);
	free(b);
	/* All NaN is "none", as teem has it: on the non-spatial axis of 4-D. */
	b = cat("NRRD0004\ntype: uint8\ndimension: 4\nsizes: 1 2 2 2\nspace dimension: 3\n"
	        "space directions: (nan,nan,nan) (1,0,0) (0,1,0) (0,0,1)\nencoding: raw\n\n",
	        d8, 8, &n);
	AOK(align_nrrd_read_mem(b, n, NULL, &v, &e));
	align_volume_destroy(v);
	free(b);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_roundtrip),
		cmocka_unit_test(test_big_endian),
		cmocka_unit_test(test_bad_headers),
		cmocka_unit_test(test_gzip),
		cmocka_unit_test(test_gzip_member_at_a_read_boundary),
		cmocka_unit_test(test_detached),
		cmocka_unit_test(test_header_features),
		cmocka_unit_test(test_raw_read),
		cmocka_unit_test(test_write_errors),
		cmocka_unit_test(test_flips_endian_nan),
	};
	return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
