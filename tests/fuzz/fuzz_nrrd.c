/*
 * The NRRD reader on arbitrary bytes: align_nrrd_read_mem() with no
 * directory, so a "data file:" is refused instead of opening files.
 * Checked beyond "no crash": an error leaves *out untouched and explains
 * itself; a volume has the size its type and dimensions say (every byte is
 * read, so ASan sees a short allocation), spacings > 0 and finite and an
 * origin finite, as align_nrrd_write() requires: whatever reads must be
 * writable.  An orientation refused is read again with it ignored, so the
 * lengths-only path is searched too.
 */
#include <math.h>
#include <string.h>
#include "align.h"
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static align_volume untouched;
	align_volume *v = &untouched;
	align_error err = {0, ""};
	static const align_nrrd_opts ignore = {ALIGN_IGNORE_ORIENTATION, NULL, NULL, 0};
	int rc = align_nrrd_read_mem(data, size, NULL, &v, &err);
	if (rc == ALIGN_EUNSUPPORTED && strstr(err.msg, "space directions"))
		rc = align_nrrd_read_mem_opts(data, size, NULL, &ignore, &v, &err);
	if (rc) {
		FUZZ_CHECK(rc < 0 && v == &untouched);
		FUZZ_CHECK(err.code == rc && err.msg[0] != '\0');
		FUZZ_CHECK(memchr(err.msg, '\0', sizeof err.msg) != NULL);
		return 0;
	}
	FUZZ_CHECK(v != &untouched && v && v->data);
	FUZZ_CHECK(v->nx && v->ny && v->nz);
	size_t bytes = align_volume_bytes(v);
	FUZZ_CHECK(bytes == v->nx * v->ny * v->nz * align_type_size(v->type));
	FUZZ_CHECK(v->type >= ALIGN_U8 && v->type <= ALIGN_F32);
	const unsigned char *b = v->data;
	unsigned char x = 0;
	for (size_t i = 0; i < bytes; i++)
		x ^= b[i];
	volatile unsigned char sink = x; /* so the reads stay */
	(void)sink;
	const double sp[3] = {v->sx, v->sy, v->sz};
	const double org[3] = {v->ox, v->oy, v->oz};
	for (int a = 0; a < 3; a++)
		FUZZ_CHECK(isfinite(sp[a]) && sp[a] > 0 && isfinite(org[a]));
	FUZZ_CHECK(err.code == 0 && memchr(err.msg, '\0', sizeof err.msg) != NULL);
	align_volume_destroy(v);
	return 0;
}
