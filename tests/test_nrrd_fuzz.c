/* align_nrrd_read_mem() on mutated valid files: an error or a volume, never a crash. */
#include "nrrdutil.h"


/* Mutating valid files must give an error or a volume, never a crash. */
static void test_fuzz(void **state)
{
	(void)state;
	static const char alphabet[] = "0123456789 -:\n\r#=()%.,naeiu\x00\xff";
	unsigned char d[6 * 5 * 4 * 2];
	uint64_t seed = 0x5eed;
	size_t zl;
	for (size_t i = 0; i < sizeof d; i++)
		d[i] = (unsigned char)tu_rand(&seed);
	unsigned char *z = zip(d, sizeof d, 31, &zl);
	size_t lens[2];
	unsigned char *base[2] = {
		cat("NRRD0004\ntype: short\ndimension: 3\nsizes: 6 5 4\n"
		    "spacings: 1 2 3\nendian: big\nencoding: raw\n\n", d, sizeof d,
		    &lens[0]),
		cat("NRRD0004\ntype: uint16\ndimension: 3\nsizes: 6 5 4\n"
		    "space directions: (1,0,0) (0,1,0) (0,0,1)\nencoding: gzip\n"
		    "byte skip: 0\n\n", z, zl, &lens[1]),
	};
	free(z);
	int ok = 0;
	for (int it = 0; it < 2000; it++) {
		int which = it & 1;
		size_t len = lens[which];
		unsigned char *b = malloc(len + 16);
		memcpy(b, base[which], len);
		int muts = 1 + (int)(tu_rand(&seed) % 4);
		for (int m = 0; m < muts; m++) {
			/* Mostly the header (the first ~110 bytes), sometimes data. */
			size_t span = tu_rand(&seed) % 4 ? 110 : len;
			size_t at = (size_t)(tu_rand(&seed) % (span < len ? span : len));
			unsigned char c = (unsigned char)alphabet[tu_rand(&seed) % (sizeof alphabet - 1)];
			switch (tu_rand(&seed) % 3) {
			case 0: b[at] = c; break;
			case 1: memmove(b + at, b + at + 1, len - at - 1); len--; break;
			default: memmove(b + at + 1, b + at, len - at); b[at] = c; len++; break;
			}
		}
		align_volume *v = NULL;
		align_error e = {0, ""};
		int rc = align_nrrd_read_mem(b, len, NULL, &v, &e);
		if (rc == 0) {
			assert_non_null(v);
			assert_true(align_volume_bytes(v) > 0);
			align_volume_destroy(v);
			ok++;
		} else {
			assert_true(rc < 0);
			assert_int_equal(e.code, rc);
			assert_true(e.msg[0] != '\0');
			assert_null(v);
		}
		free(b);
	}
	assert_true(ok > 0); /* some mutations (comments, data bytes) are harmless */
	free(base[0]);
	free(base[1]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fuzz),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
