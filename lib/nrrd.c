/* NRRD files: header parsing, reading and writing (align/volume.h, "NRRD"). */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>
#include "internal.h"

#define HEADER_MAX ((size_t)1 << 20)
#define AXES_MAX 16 /* NRRD_DIM_MAX of teem */

enum {
	F_DIMENSION, F_TYPE, F_SIZES, F_ENCODING, F_ENDIAN, F_SPACINGS,
	F_SPACEDIRS, F_DATAFILE, F_LINESKIP, F_BYTESKIP, F_COUNT,
	F_IGNORED = F_COUNT
};

/* Field names without blanks, lower case ("data file" == "datafile"). */
static const struct {
	const char *name;
	int id;
} fields[] = {
	{"dimension", F_DIMENSION}, {"type", F_TYPE}, {"sizes", F_SIZES},
	{"encoding", F_ENCODING}, {"endian", F_ENDIAN},
	{"spacings", F_SPACINGS}, {"spacedirections", F_SPACEDIRS},
	{"datafile", F_DATAFILE}, {"lineskip", F_LINESKIP},
	{"byteskip", F_BYTESKIP},
	{"content", F_IGNORED}, {"number", F_IGNORED}, {"blocksize", F_IGNORED},
	{"min", F_IGNORED}, {"max", F_IGNORED}, {"oldmin", F_IGNORED},
	{"oldmax", F_IGNORED}, {"space", F_IGNORED},
	{"spacedimension", F_IGNORED}, {"spaceunits", F_IGNORED},
	{"spaceorigin", F_IGNORED}, {"measurementframe", F_IGNORED},
	{"sampleunits", F_IGNORED}, {"thicknesses", F_IGNORED},
	{"axismins", F_IGNORED}, {"axismaxs", F_IGNORED},
	{"centers", F_IGNORED}, {"centerings", F_IGNORED},
	{"labels", F_IGNORED}, {"units", F_IGNORED}, {"kinds", F_IGNORED},
};

static const char *const field_label[F_COUNT] = {
	"dimension", "type", "sizes", "encoding", "endian", "spacings",
	"space directions", "data file", "line skip", "byte skip",
};

/* What a header says, once parsed. */
typedef struct hdr {
	const char *val[F_COUNT]; /* value text of each field, or NULL */
	int line[F_COUNT];
	int dim, type, gzip, big;
	size_t size[AXES_MAX], bytes;
	double sp[3];
	uint64_t line_skip, byte_skip;
	int tail; /* byte skip -1 */
} hdr;

/* Offsets where the header text ends and the data begin: after the first
 * empty line, or at the end of the buffer when there is none. */
static void header_end(const char *b, size_t len, size_t *hlen, size_t *doff)
{
	size_t ls = 0;
	for (size_t i = 0; i < len; i++) {
		if (b[i] != '\n')
			continue;
		size_t e = i > ls && b[i - 1] == '\r' ? i - 1 : i;
		if (e == ls && ls > 0) {
			*hlen = ls;
			*doff = i + 1;
			return;
		}
		ls = i + 1;
	}
	*hlen = *doff = len;
}

/* Next blank-separated token of *p into [*t, *t + n); 0 at the end. */
static size_t token(const char **p, const char **t)
{
	const char *s = *p;
	while (*s == ' ' || *s == '\t')
		s++;
	*t = s;
	while (*s && *s != ' ' && *s != '\t')
		s++;
	*p = s;
	return (size_t)(s - *t);
}

/* Unsigned decimal token: 0, -1 (not a number) or 1 (too large). */
static int parse_u64(const char *t, size_t n, uint64_t *out)
{
	char *end;
	if (n == 0 || !isdigit((unsigned char)t[0]))
		return -1;
	errno = 0;
	unsigned long long u = strtoull(t, &end, 10);
	if ((size_t)(end - t) != n)
		return -1;
	if (errno == ERANGE || u > UINT64_MAX)
		return 1;
	*out = u;
	return 0;
}

static int parse_double(const char *t, size_t n, double *out)
{
	char buf[64], *end;
	if (n == 0 || n >= sizeof buf)
		return -1;
	memcpy(buf, t, n);
	buf[n] = '\0';
	*out = strtod(buf, &end);
	return *end ? -1 : 0;
}

/* Split lines, check the magic, and note each field's value and line.
 * text holds len bytes and a NUL; a NUL inside stops at its line. */
static int scan_lines(char *text, size_t len, hdr *h, align_error *err)
{
	char *p = text, name[24];
	int ln = 0, nul = strlen(text) < len;

	while (*p) {
		char *line = p, *nl = strchr(p, '\n'), *e, *c, *v;
		size_t n = 0;
		p = nl ? nl + 1 : p + strlen(p);
		if (nl)
			*nl = '\0';
		e = line + strlen(line);
		while (e > line && isspace((unsigned char)e[-1]))
			*--e = '\0';
		if (++ln == 1) {
			if (strncmp(line, "NRRD000", 7) != 0 ||
			    !isdigit((unsigned char)line[7]) || line[8])
				return align__fail(err, ALIGN_EFORMAT,
				                   "line 1: not a NRRD file (magic '%.16s')", line);
			if (line[7] < '1' || line[7] > '5')
				return align__fail(err, ALIGN_EUNSUPPORTED,
				                   "line 1: NRRD version %c is not supported (1 to 5)",
				                   line[7]);
			continue;
		}
		if (line[0] == '#')
			continue;
		if (!(c = strchr(line, ':')))
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: expected 'field: value', got '%.40s'",
			                   ln, line);
		if (c[1] == '=')
			continue; /* key:=value */
		for (const char *q = line; q < c; q++) {
			if (*q == ' ' || *q == '\t')
				continue;
			if (n + 1 >= sizeof name)
				break;
			name[n++] = (char)tolower((unsigned char)*q);
		}
		name[n] = '\0';
		int id = -1;
		for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++)
			if (strcmp(name, fields[i].name) == 0)
				id = fields[i].id;
		if (id < 0)
			return align__fail(err, ALIGN_EFORMAT, "line %d: unknown field '%.*s'",
			                   ln, (int)(c - line > 40 ? 40 : c - line), line);
		if (id == F_IGNORED)
			continue;
		if (h->val[id])
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: field '%s' given twice (first on line %d)",
			                   ln, field_label[id], h->line[id]);
		for (v = c + 1; *v == ' ' || *v == '\t';)
			v++;
		h->val[id] = v;
		h->line[id] = ln;
	}
	if (ln == 0)
		return align__fail(err, ALIGN_EFORMAT, "line 1: empty input, not a NRRD file");
	if (nul)
		return align__fail(err, ALIGN_EFORMAT, "line %d: NUL byte in the header", ln);
	return 0;
}

/* One value per axis: n tokens, or an error naming the count. */
static int axis_count(const hdr *h, int id, int n, align_error *err)
{
	if (n != h->dim)
		return align__fail(err, ALIGN_EFORMAT,
		                   "line %d: %s has %d values but dimension is %d",
		                   h->line[id], field_label[id], n, h->dim);
	return 0;
}

static int parse_sizes(hdr *h, align_error *err)
{
	const char *p = h->val[F_SIZES], *t;
	int ln = h->line[F_SIZES], n = 0;
	size_t len, prod = align_type_size(h->type);

	while ((len = token(&p, &t)) > 0) {
		uint64_t u;
		int r = parse_u64(t, len, &u);
		if (r < 0)
			return align__fail(err, ALIGN_EFORMAT, "line %d: bad size '%.*s'",
			                   ln, (int)(len > 24 ? 24 : len), t);
		if (r > 0 || u > SIZE_MAX || align__mul(prod, (size_t)u, &prod))
			return align__fail(err, ALIGN_EOVERFLOW,
			                   "line %d: sizes %.80s overflow size_t", ln,
			                   h->val[F_SIZES]);
		if (u == 0)
			return align__fail(err, ALIGN_EDIMS, "line %d: size 0 on axis %d",
			                   ln, n);
		if (n < AXES_MAX)
			h->size[n] = (size_t)u;
		n++;
	}
	int rc = axis_count(h, F_SIZES, n, err);
	if (rc)
		return rc;
	if (h->dim == 4 && h->size[0] != 1)
		return align__fail(err, ALIGN_EUNSUPPORTED,
		                   "line %d: dimension 4 needs a first size of 1, not %zu",
		                   ln, h->size[0]);
	for (int a = 0; a < n; a++)
		if (h->size[a] > ((size_t)1 << 30))
			return align__fail(err, ALIGN_EDIMS,
			                   "line %d: size %zu on axis %d is above 2^30",
			                   ln, h->size[a], a);
	h->bytes = prod;
	return 0;
}

/* spacings: one number per axis; "nan" (unknown) means 1, sign dropped. */
static int parse_spacings(hdr *h, double *sp, align_error *err)
{
	const char *p = h->val[F_SPACINGS], *t;
	int ln = h->line[F_SPACINGS], n = 0;
	size_t len;

	while ((len = token(&p, &t)) > 0) {
		double d;
		if (parse_double(t, len, &d) || d == 0 || isinf(d))
			return align__fail(err, ALIGN_EFORMAT, "line %d: bad spacing '%.*s'",
			                   ln, (int)(len > 24 ? 24 : len), t);
		if (n < AXES_MAX)
			sp[n] = isnan(d) ? 1.0 : fabs(d);
		n++;
	}
	return axis_count(h, F_SPACINGS, n, err);
}

/* space directions: "(a,b,c)" or "none" per axis; spacing = vector length. */
static int parse_dirs(hdr *h, double *sp, align_error *err)
{
	const char *p = h->val[F_SPACEDIRS];
	int ln = h->line[F_SPACEDIRS], n = 0;

	for (;;) {
		while (*p == ' ' || *p == '\t')
			p++;
		if (!*p)
			break;
		double len2 = 0, d = 1;
		if (strncasecmp(p, "none", 4) == 0) {
			p += 4;
		} else if (*p == '(') {
			int comps = 0;
			p++;
			for (;;) {
				char *end;
				double c = strtod(p, &end);
				if (end == p || comps++ >= AXES_MAX)
					goto bad;
				len2 += c * c;
				for (p = end; *p == ' ' || *p == '\t';)
					p++;
				if (*p == ')')
					break;
				if (*p++ != ',')
					goto bad;
			}
			p++;
			d = isnan(len2) ? 1.0 : sqrt(len2);
			if (d == 0 || isinf(d))
				goto bad;
		} else {
			goto bad;
		}
		if (*p && *p != ' ' && *p != '\t')
			goto bad;
		if (n < AXES_MAX)
			sp[n] = d;
		n++;
	}
	return axis_count(h, F_SPACEDIRS, n, err);
bad:
	return align__fail(err, ALIGN_EFORMAT,
	                   "line %d: bad space directions near '%.24s'", ln, p);
}

static int parse_header(char *text, size_t len, hdr *h, align_error *err)
{
	static const char *const required[] = {"dimension", "type", "sizes", "encoding"};
	static const int req_id[] = {F_DIMENSION, F_TYPE, F_SIZES, F_ENCODING};
	double sp[AXES_MAX];
	uint64_t u;
	int rc, ln;
	const char *v;

	memset(h, 0, sizeof *h);
	if ((rc = scan_lines(text, len, h, err)) != 0)
		return rc;
	for (int i = 0; i < 4; i++)
		if (!h->val[req_id[i]])
			return align__fail(err, ALIGN_EFORMAT, "missing field '%s'",
			                   required[i]);

	v = h->val[F_DIMENSION];
	ln = h->line[F_DIMENSION];
	if (parse_u64(v, strlen(v), &u) || u < 1 || u > AXES_MAX)
		return align__fail(err, ALIGN_EFORMAT, "line %d: bad dimension '%.24s'",
		                   ln, v);
	h->dim = (int)u;
	if (h->dim != 3 && h->dim != 4)
		return align__fail(err, ALIGN_EUNSUPPORTED,
		                   "line %d: dimension %d is not supported "
		                   "(3, or 4 with a first size of 1)", ln, h->dim);

	v = h->val[F_TYPE];
	rc = align_type_parse(v, &h->type);
	if (rc == ALIGN_EUNSUPPORTED)
		return align__fail(err, rc,
		                   "line %d: type '%.40s' is not supported (u8, u16, i16, f32 only)",
		                   h->line[F_TYPE], v);
	if (rc)
		return align__fail(err, ALIGN_EFORMAT, "line %d: unknown type '%.40s'",
		                   h->line[F_TYPE], v);

	v = h->val[F_ENCODING];
	ln = h->line[F_ENCODING];
	if (strcasecmp(v, "gzip") == 0 || strcasecmp(v, "gz") == 0) {
		h->gzip = 1;
	} else if (strcasecmp(v, "raw") != 0) {
		static const char *const known[] = {"txt", "text", "ascii", "hex",
		                                    "bz2", "bzip2", "zrl"};
		for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
			if (strcasecmp(v, known[i]) == 0)
				return align__fail(err, ALIGN_EUNSUPPORTED,
				                   "line %d: encoding '%s' is not supported (raw, gzip)",
				                   ln, v);
		return align__fail(err, ALIGN_EFORMAT, "line %d: unknown encoding '%.40s'",
		                   ln, v);
	}

	if ((v = h->val[F_ENDIAN]) != NULL) {
		if (strcasecmp(v, "big") == 0)
			h->big = 1;
		else if (strcasecmp(v, "little") != 0)
			return align__fail(err, ALIGN_EFORMAT, "line %d: unknown endian '%.40s'",
			                   h->line[F_ENDIAN], v);
	}

	if ((rc = parse_sizes(h, err)) != 0)
		return rc;

	for (int a = 0; a < AXES_MAX; a++)
		sp[a] = 1.0;
	if (h->val[F_SPACINGS])
		rc = parse_spacings(h, sp, err);
	else if (h->val[F_SPACEDIRS])
		rc = parse_dirs(h, sp, err);
	if (rc)
		return rc;
	for (int a = 0; a < 3; a++)
		h->sp[a] = sp[a + h->dim - 3];

	if ((v = h->val[F_DATAFILE]) != NULL) {
		ln = h->line[F_DATAFILE];
		if (!*v)
			return align__fail(err, ALIGN_EFORMAT, "line %d: empty data file", ln);
		if (strncmp(v, "LIST", 4) == 0 && (!v[4] || v[4] == ' '))
			return align__fail(err, ALIGN_EUNSUPPORTED,
			                   "line %d: data file LIST is not supported", ln);
		if (strchr(v, '%'))
			return align__fail(err, ALIGN_EUNSUPPORTED,
			                   "line %d: multi-file data file '%.40s' is not supported",
			                   ln, v);
	}
	if ((v = h->val[F_LINESKIP]) != NULL &&
	    parse_u64(v, strlen(v), &h->line_skip))
		return align__fail(err, ALIGN_EFORMAT, "line %d: bad line skip '%.24s'",
		                   h->line[F_LINESKIP], v);
	if ((v = h->val[F_BYTESKIP]) != NULL) {
		ln = h->line[F_BYTESKIP];
		if (strcmp(v, "-1") == 0)
			h->tail = 1;
		else if (parse_u64(v, strlen(v), &h->byte_skip))
			return align__fail(err, ALIGN_EFORMAT, "line %d: bad byte skip '%.24s'",
			                   ln, v);
		if (h->tail && h->gzip)
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: byte skip -1 needs encoding raw", ln);
	}
	return 0;
}

/* The voxels after the header, from s (attached data or the data file). */
static int read_data(const hdr *h, align__src *s, size_t max, align_volume **out,
                     align_error *err)
{
	size_t es = align_type_size(h->type), got;
	const size_t *d = h->size + (h->dim - 3);
	align_volume *v = NULL;
	int rc;

	if (h->bytes > max)
		return align__fail(err, ALIGN_ELIMIT, "sizes %zux%zux%zu of %s need %zu bytes, "
		                   "more than the %zu allowed", d[0], d[1], d[2],
		                   align_type_name(h->type), h->bytes, max);
	if ((rc = align__src_skip_lines(s, h->line_skip, err)) != 0)
		return rc;
	/* Check before allocating: a bad header must not cost gigabytes. */
	if (h->gzip) {
		if ((rc = align__inflate_fits(s, h->bytes, h->byte_skip, err)) != 0)
			return rc;
	} else {
		rc = h->tail ? align__src_tail(s, h->bytes, err)
		             : align__src_skip(s, h->byte_skip, err);
		if (rc)
			return rc;
		if (s->known && s->left < h->bytes)
			return align__fail(err, ALIGN_ETRUNCATED,
			                   "%s: expected %zu bytes, got %llu", s->what,
			                   h->bytes, (unsigned long long)s->left);
	}
	if ((rc = align__volume_new(&v, d[0], d[1], d[2], h->type, err)) != 0)
		return rc;
	if (h->gzip) {
		rc = align__inflate(s, v->data, h->bytes, h->byte_skip, err);
	} else if ((rc = align__src_read(s, v->data, h->bytes, &got, err)) == 0 &&
	           got < h->bytes) {
		rc = align__fail(err, ALIGN_ETRUNCATED, "%s: expected %zu bytes, got %zu",
		                 s->what, h->bytes, got);
	} else if (!h->gzip && !h->tail && s->known && s->left) {
		/* As for raw files: more data than the sizes say is a wrong header. */
		rc = align__fail(err, ALIGN_EFORMAT, "%s: %llu bytes past the %zu that sizes "
		                 "%zux%zux%zu of %s need", s->what, (unsigned long long)s->left,
		                 h->bytes, d[0], d[1], d[2], align_type_name(h->type));
	}
	if (rc) {
		align_volume_destroy(v);
		return rc;
	}
	if (es > 1 && h->big != align__host_big_endian())
		align__swap_bytes(v->data, h->bytes / es, es);
	v->sx = h->sp[0];
	v->sy = h->sp[1];
	v->sz = h->sp[2];
	*out = v;
	return 0;
}

/* dir + "/" + name, or name itself when absolute; NULL without memory. */
static char *join(const char *dir, size_t dlen, const char *name)
{
	size_t n = strlen(name);
	char *p;
	if (name[0] == '/')
		dlen = 0;
	if (!(p = malloc(dlen + n + 2)))
		return NULL;
	memcpy(p, dir, dlen);
	if (dlen)
		p[dlen++] = '/';
	memcpy(p + dlen, name, n + 1);
	return p;
}

/* Parse the header text (mutable, NUL-terminated) and read its data from
 * attached, or from its data file found in dir (dlen bytes; NULL: none). */
static int read_nrrd(char *text, size_t len, align__src *attached,
                     const char *dir, size_t dlen, size_t max, align_volume **out,
                     align_error *err)
{
	hdr h;
	int rc = parse_header(text, len, &h, err);
	const char *name = h.val[F_DATAFILE];
	char *path, what[96];
	FILE *f;

	if (rc || !name)
		return rc ? rc : read_data(&h, attached, max, out, err);
	if (!dir)
		return align__fail(err, ALIGN_EUNSUPPORTED,
		                   "line %d: detached data file '%.40s' but no directory to find it in",
		                   h.line[F_DATAFILE], name);
	if (!(path = join(dir, dlen, name)))
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	if ((f = align__fopen_regular(path, "data file", &rc, err)) != NULL) {
		align__src s;
		snprintf(what, sizeof what, "data file '%.80s'", name);
		align__src_file(&s, f, what);
		rc = read_data(&h, &s, max, out, err);
		fclose(f);
	}
	free(path);
	return rc;
}

int align_nrrd_read_mem(const void *buf, size_t len,
                        const char *dir_for_detached, align_volume **out,
                        align_error *err)
{
	size_t hlen, doff;
	align__src s;
	char *text;
	int rc;

	if (!buf || !out)
		return align__fail(err, ALIGN_EINVAL, "nrrd: NULL %s",
		                   buf ? "output" : "buffer");
	header_end(buf, len, &hlen, &doff);
	if (!(text = malloc(hlen + 1)))
		return align__fail(err, ALIGN_ENOMEM, "header: out of memory");
	memcpy(text, buf, hlen);
	text[hlen] = '\0';
	align__src_mem(&s, (const char *)buf + doff, len - doff, "data");
	rc = read_nrrd(text, hlen, &s, dir_for_detached,
	               dir_for_detached ? strlen(dir_for_detached) : 0, SIZE_MAX, out, err);
	free(text);
	return rc;
}

int align_nrrd_read(const char *path, align_volume **out, align_error *err)
{
	return align_nrrd_read_max(path, SIZE_MAX, out, err);
}

int align_nrrd_read_max(const char *path, size_t max_bytes, align_volume **out,
                        align_error *err)
{
	size_t len = 0, hlen = 0, doff = 0, cap = 0;
	const char *slash;
	char *text = NULL, b[128];
	FILE *f;
	int rc = 0;

	if (!path || !out)
		return align__fail(err, ALIGN_EINVAL, "nrrd: NULL %s",
		                   path ? "output" : "path");
	if (!(f = align__fopen_regular(path, "NRRD file", &rc, err)))
		return rc;
	/* Read until the blank line that ends the header, then go back to it. */
	for (;;) {
		if (len == cap) {
			char *t = len >= HEADER_MAX ? NULL : realloc(text, cap + 65536 + 1);
			if (!t) {
				rc = len >= HEADER_MAX
				     ? align__fail(err, ALIGN_EFORMAT,
				                   "header: no blank line in the first %zu bytes",
				                   HEADER_MAX)
				     : align__fail(err, ALIGN_ENOMEM, "header: out of memory");
				goto out;
			}
			text = t;
			cap += 65536;
		}
		size_t got = fread(text + len, 1, cap - len, f);
		if (got == 0 && ferror(f)) {
			rc = align__fail(err, ALIGN_EIO, "cannot read '%.160s': %s", path,
			                 align__syserr(errno, b, sizeof b));
			goto out;
		}
		len += got;
		header_end(text, len, &hlen, &doff);
		if (hlen < len || got == 0)
			break;
	}
	text[hlen] = '\0';
	if (fseeko(f, (off_t)doff, SEEK_SET) != 0) {
		rc = align__fail(err, ALIGN_EIO, "cannot seek in '%.160s': %s", path,
		                 align__syserr(errno, b, sizeof b));
		goto out;
	}
	align__src s;
	align__src_file(&s, f, "data");
	slash = strrchr(path, '/');
	rc = read_nrrd(text, hlen, &s, slash ? path : ".",
	               slash ? (slash == path ? 1 : (size_t)(slash - path)) : 1,
	               max_bytes, out, err);
out:
	free(text);
	fclose(f);
	return rc;
}
