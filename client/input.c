/*
 * What users hand alignctl, read without trusting it (cli.h): numbers
 * that are wholly numbers and sizes that cannot wrap, raw geometry with
 * nothing after it, files that are what they claim to be, and angle lines
 * of bounded length.
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "cli.h"

int cli_parse_size(const char *s, size_t *out)
{
	char *end;
	if (!s || *s < '0' || *s > '9')
		return -1;
	errno = 0;
	unsigned long long v = strtoull(s, &end, 10);
	if (errno || *end || v > SIZE_MAX)
		return -1;
	*out = (size_t)v;
	return 0;
}

/* The decimal number at s (no blank before it, no hexadecimal), finite;
 * *end past it.  alignctl never calls setlocale(), so strtod reads a
 * decimal point (C11 7.11.1.1: programs start in the "C" locale). */
static int real_at(const char *s, char **end, double *out)
{
	if (!strchr("+-.0123456789", *s) || !*s)
		return -1;
	errno = 0;
	double v = strtod(s, end);
	if (*end == s || errno || !isfinite(v) || memchr(s, 'x', (size_t)(*end - s)) ||
	    memchr(s, 'X', (size_t)(*end - s)))
		return -1;
	*out = v;
	return 0;
}

int cli_parse_double(const char *s, double *out)
{
	char *end;
	double v;
	if (!s || real_at(s, &end, &v) || *end)
		return -1;
	*out = v;
	return 0;
}

int cli_parse_reals(const char *s, double *out, int max)
{
	int n = 0;
	if (!s)
		return -1;
	for (;;) {
		char *end;
		while (*s == ' ' || *s == '\t')
			s++;
		if (!*s)
			return n;
		if (n == max || real_at(s, &end, &out[n]))
			return -1;
		n++;
		for (s = end; *s == ' ' || *s == '\t';)
			s++;
		if (*s == ',') { /* a comma needs a number after it */
			for (s++; *s == ' ' || *s == '\t';)
				s++;
			if (!*s)
				return -1;
		} else if (*s && s == end) {
			return -1; /* junk stuck to the number ("1.5mm") */
		}
	}
}

int cli_parse_wxh(const char *s, size_t *w, size_t *h)
{
	char buf[48];
	const char *x = s ? strpbrk(s, "xX") : NULL;
	if (!x || (size_t)(x - s) >= sizeof buf)
		return -1;
	memcpy(buf, s, (size_t)(x - s));
	buf[x - s] = '\0';
	return cli_parse_size(buf, w) || cli_parse_size(x + 1, h) ? -1 : 0;
}

int cli_parse_raw(const char *s, size_t dims[3], char type[16], int *big, char *why,
                  size_t len)
{
	static const char *const axis[3] = {"NX", "NY", "NZ"};
	char buf[128], *tok[6], *save = NULL;
	int n = 0;
	if (strlen(s) >= sizeof buf) {
		snprintf(why, len, "too long");
		return -1;
	}
	strcpy(buf, s);
	for (char *t = strtok_r(buf, ", \t", &save); t && n < 6; t = strtok_r(NULL, ", \t", &save))
		tok[n++] = t;
	if (n < 4 || n > 5) {
		snprintf(why, len, "want NX,NY,NZ,TYPE[,big], not %s%d fields", n > 5 ? "over " : "",
		         n > 5 ? 5 : n);
		return -1;
	}
	for (int i = 0; i < 3; i++)
		if (cli_parse_size(tok[i], &dims[i]) || dims[i] == 0 || dims[i] > ((size_t)1 << 30)) {
			snprintf(why, len, "%s '%.20s' is not a whole number from 1 to %zu", axis[i],
			         tok[i], (size_t)1 << 30);
			return -1;
		}
	if (strlen(tok[3]) >= 16) {
		snprintf(why, len, "type '%.20s' is unknown", tok[3]);
		return -1;
	}
	strcpy(type, tok[3]);
	*big = n == 5;
	if (n == 5 && strcmp(tok[4], "big") != 0) {
		snprintf(why, len, "'%.20s' after the type: only 'big' may follow it", tok[4]);
		return -1;
	}
	return 0;
}

const char *cli_not_regular(const char *path)
{
	struct stat st;
	if (stat(path, &st) != 0 || S_ISREG(st.st_mode))
		return NULL; /* missing files are for open() to name */
	return S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISCHR(st.st_mode) ? "a character device"
	     : S_ISBLK(st.st_mode) ? "a block device" : S_ISDIR(st.st_mode) ? "a directory"
	     : "not a regular file";
}

int cli_read_line(FILE *f, char *buf, size_t cap, size_t *len)
{
	size_t n = 0;
	int c, over = 0;
	while ((c = getc(f)) != EOF) {
		if (n + 1 < cap)
			buf[n++] = (char)c;
		else
			over = 1; /* the rest of the line is read and dropped */
		if (c == '\n')
			break;
	}
	buf[n] = '\0';
	*len = n;
	if (over)
		return -1;
	return n || c != EOF ? 1 : 0;
}
