/*
 * The angle-stream line parser on arbitrary bytes, cut into lines as a
 * reader of the stream would (each keeps its LF), through
 * align_angles_parse_buf (a NUL is an error) and align_angles_parse_line
 * (a NUL ends the line the C string sees).  Checked beyond "no crash": a
 * frame line gives finite angles and |pitch| <= 90; a blank, comment or
 * bad line leaves *out untouched; an error explains itself.
 */
#include <math.h>
#include <string.h>
#include "align.h"
#include "fuzz.h"

static void line(const char *s, size_t n)
{
	static const align_view_angles mark = {-1234.5, 1234.5, -0.0};
	align_view_angles a = mark;
	align_error err = {0, ""};
	int rc = n == (size_t)-1 ? align_angles_parse_line(s, &a, &err)
	                         : align_angles_parse_buf(s, n, &a, &err);
	if (rc == 1) {
		FUZZ_CHECK(isfinite(a.yaw) && isfinite(a.pitch) && isfinite(a.roll));
		FUZZ_CHECK(fabs(a.pitch) <= 90);
		return;
	}
	FUZZ_CHECK(memcmp(&a, &mark, sizeof a) == 0);
	if (rc == 0)
		return;
	FUZZ_CHECK(rc == ALIGN_EFORMAT || rc == ALIGN_EANGLE || rc == ALIGN_ERANGE ||
	           (rc == ALIGN_ELIMIT && n > ALIGN_ANGLE_LINE_MAX));
	FUZZ_CHECK(err.code == rc && err.msg[0] != '\0');
	FUZZ_CHECK(memchr(err.msg, '\0', sizeof err.msg) != NULL);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char *buf = malloc(size + 1);
	if (!buf)
		return 0;
	for (size_t pos = 0; pos < size;) {
		const uint8_t *nl = memchr(data + pos, '\n', size - pos);
		size_t n = nl ? (size_t)(nl - data) + 1 - pos : size - pos;
		memcpy(buf, data + pos, n);
		buf[n] = '\0';
		line(buf, (size_t)-1);
		line(buf, n);
		pos += n;
	}
	if (size == 0) {
		buf[0] = '\0';
		line(buf, (size_t)-1);
		line(buf, 0);
	}
	free(buf);
	return 0;
}
