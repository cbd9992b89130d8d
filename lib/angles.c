/* Angle streams: one "yaw [pitch [roll]]" line per frame (align/angles.h). */
#include <math.h>
#include <string.h>
#include "internal.h"

static const char *const names[3] = {"yaw", "pitch", "roll"};

/* The token at s up to the next blank or '#', for quoting it in a message. */
static int token_len(const char *s)
{
	int n = 0;
	while (s[n] != '\0' && s[n] != '#' && !align__blank((unsigned char)s[n]) &&
	       n < 40)
		n++;
	return n;
}

int align_angles_parse_line(const char *line, align_view_angles *out,
                            align_error *err)
{
	if (!line || !out)
		return align__fail(err, ALIGN_EINVAL, "NULL line or output");

	double v[3] = {0, 0, 0};
	int n = 0;
	const char *p = line;
	for (;;) {
		while (align__blank((unsigned char)*p))
			p++;
		if (*p == '\0' || *p == '#')
			break;
		long col = (long)(p - line) + 1;
		if (n == 3)
			return align__fail(err, ALIGN_EFORMAT,
			                   "column %ld: more than 3 numbers "
			                   "(yaw pitch roll)", col);
		const char *e;
		int rc = align__parse_number(p, &e, &v[n]);
		if (rc == ALIGN_ENOMEM)
			return align__fail(err, rc, "no memory for the C locale");
		if (rc < 0)
			return align__fail(err, ALIGN_EFORMAT,
			                   "column %ld: %s '%.*s' is not a number",
			                   col, names[n], token_len(p), p);
		if (*e != '\0' && *e != '#' && !align__blank((unsigned char)*e))
			return align__fail(err, ALIGN_EFORMAT,
			                   "column %ld: junk '%.*s' after %s",
			                   (long)(e - line) + 1, token_len(e), e,
			                   names[n]);
		/* Also catches "1e999", which strtod turns into inf. */
		if (!isfinite(v[n]))
			return align__fail(err, ALIGN_EANGLE,
			                   "column %ld: %s '%.*s' is not finite", col,
			                   names[n], (int)(e - p) > 40 ? 40 : (int)(e - p),
			                   p);
		n++;
		p = e;
	}
	if (n == 0)
		return 0;
	if (fabs(v[1]) > 90)
		return align__fail(err, ALIGN_ERANGE,
		                   "pitch %g is outside [-90, 90]", v[1]);
	out->yaw = v[0];
	out->pitch = v[1];
	out->roll = v[2];
	return 1;
}

int align_angles_parse_buf(const char *line, size_t len, align_view_angles *out,
                           align_error *err)
{
	if (!line || !out)
		return align__fail(err, ALIGN_EINVAL, "NULL line or output");
	size_t n = len && line[len - 1] == '\n' ? len - 1 : len;
	if (n > ALIGN_ANGLE_LINE_MAX)
		return align__fail(err, ALIGN_ELIMIT, "line longer than %d bytes",
		                   ALIGN_ANGLE_LINE_MAX);
	const char *nul = memchr(line, '\0', n);
	if (nul)
		return align__fail(err, ALIGN_EFORMAT, "column %ld: a NUL byte",
		                   (long)(nul - line) + 1);
	char buf[ALIGN_ANGLE_LINE_MAX + 1];
	memcpy(buf, line, n);
	buf[n] = '\0';
	return align_angles_parse_line(buf, out, err);
}
