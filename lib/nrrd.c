/* NRRD files: header parsing and reading (align/volume.h, "NRRD"); nrrd_write.c writes. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>
#include "nrrd_int.h"

typedef align__nrrd_hdr hdr;

#define HEADER_MAX ((size_t)1 << 20)

static const struct {
	const char *name;
	int enc;
} encodings[] = {
	{"raw", ENC_RAW}, {"gzip", ENC_GZIP}, {"gz", ENC_GZIP},
	{"bzip2", ENC_BZIP2}, {"bz2", ENC_BZIP2}, {"ascii", ENC_ASCII},
	{"text", ENC_ASCII}, {"txt", ENC_ASCII}, {"hex", ENC_REFUSED},
	{"zrl", ENC_REFUSED},
};

/* Field names without blanks, lower case ("data file" == "datafile"). */
static const struct {
	const char *name;
	int id;
} fields[] = {
	{"dimension", F_DIMENSION}, {"type", F_TYPE}, {"sizes", F_SIZES},
	{"encoding", F_ENCODING}, {"endian", F_ENDIAN},
	{"spacings", F_SPACINGS}, {"spacedirections", F_SPACEDIRS},
	{"spaceorigin", F_SPACEORIGIN}, {"datafile", F_DATAFILE}, {"lineskip", F_LINESKIP},
	{"byteskip", F_BYTESKIP},
	{"content", F_IGNORED}, {"number", F_IGNORED}, {"blocksize", F_IGNORED},
	{"min", F_IGNORED}, {"max", F_IGNORED}, {"oldmin", F_IGNORED},
	{"oldmax", F_IGNORED}, {"space", F_IGNORED},
	{"spacedimension", F_IGNORED}, {"spaceunits", F_IGNORED},
	{"measurementframe", F_IGNORED},
	{"sampleunits", F_IGNORED}, {"thicknesses", F_IGNORED},
	{"axismins", F_IGNORED}, {"axismaxs", F_IGNORED},
	{"centers", F_IGNORED}, {"centerings", F_IGNORED},
	{"labels", F_IGNORED}, {"units", F_IGNORED}, {"kinds", F_IGNORED},
};

static const char *const field_label[F_COUNT] = {
	"dimension", "type", "sizes", "encoding", "endian", "spacings",
	"space directions", "space origin", "data file", "line skip", "byte skip",
};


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

/* A real token, as teem reads it in any locale: 0 or -1. */
static int parse_double(const char *t, size_t n, double *out)
{
	const char *end;
	return align__parse_number(t, &end, out) || end != t + n ? -1 : 0;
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
	size_t len, es = align__sample_size(h->ftype), prod = es;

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
	h->count = prod / es;
	return 0;
}

/* spacings: one number per axis; "nan" (unknown) means 1, a sign is kept
 * (plan_spacings).  *known counts the numbers that are not nan. */
static int parse_spacings(hdr *h, double *sp, int *known, align_error *err)
{
	const char *p = h->val[F_SPACINGS], *t;
	int ln = h->line[F_SPACINGS], n = 0;
	size_t len;

	*known = 0;
	while ((len = token(&p, &t)) > 0) {
		double d;
		if (parse_double(t, len, &d) || d == 0 || isinf(d))
			return align__fail(err, ALIGN_EFORMAT, "line %d: bad spacing '%.*s'",
			                   ln, (int)(len > 24 ? 24 : len), t);
		if (n < AXES_MAX)
			sp[n] = isnan(d) ? 1.0 : d;
		*known += !isnan(d);
		n++;
	}
	return axis_count(h, F_SPACINGS, n, err);
}

/*
 * A negative spacing is a flipped axis: teem's `unu flip` turns spacing 2
 * into -2 rather than move the samples.  Planned as the space directions
 * (s0,0,0) (0,s1,0) (0,0,s2) would be, so that the volume is the same as
 * the samples stored the other way; with ALIGN_IGNORE_ORIENTATION only the
 * lengths count, voxels as stored.
 */
static int plan_spacings(hdr *h, align_error *err)
{
	int ln = h->line[F_SPACINGS], rc;
	align_error e;

	if (h->sp[0] > 0 && h->sp[1] > 0 && h->sp[2] > 0)
		return 0;
	if (h->flags & ALIGN_IGNORE_ORIENTATION) {
		align__note(h->note, sizeof h->note,
		            "line %d: spacings %g %g %g taken as lengths only (flips ignored)", ln,
		            h->sp[0], h->sp[1], h->sp[2]);
		for (int a = 0; a < 3; a++)
			h->sp[a] = fabs(h->sp[a]);
		return 0;
	}
	memset(h->dir, 0, sizeof h->dir);
	for (int a = 0; a < 3; a++)
		h->dir[4 * a] = h->sp[a];
	if ((rc = align__orient_plan(h->dir, h->flags, &h->orient, &e)) != 0)
		return align__fail(err, rc, "line %d: spacings: %s", ln, e.msg);
	h->oriented = 1;
	return 0;
}

/* A vector "(a,b,...)" at *pp, its components into c (at most AXES_MAX):
 * their number, 0 for "none", -1 if malformed.  *pp moves past it. */
static int parse_vector(const char **pp, double *c)
{
	const char *p = *pp;
	int n = 0;

	if (strncasecmp(p, "none", 4) == 0) {
		*pp = p + 4;
		return 0;
	}
	if (*p++ != '(')
		return -1;
	for (;;) {
		const char *end;
		double x;
		while (*p == ' ' || *p == '\t')
			p++;
		if (n >= AXES_MAX || align__parse_number(p, &end, &x))
			return -1;
		c[n++] = x;
		for (p = end; *p == ' ' || *p == '\t';)
			p++;
		if (*p == ')')
			break;
		if (*p++ != ',')
			return -1;
	}
	*pp = p + 1;
	return n;
}

static void note_dropped(hdr *h)
{
	align__note(h->note, sizeof h->note,
	            "line %d: space directions taken as lengths only (orientation ignored)",
	            h->line[F_SPACEDIRS]);
}

/*
 * space directions: a vector or "none" per axis.  Three vectors of three
 * components on the spatial axes are planned as align_volume_orient()
 * does; no vector at all leaves spacing 1; anything else is refused
 * unless orientation is ignored, when the lengths are the spacings.
 */
static int parse_dirs(hdr *h, align_error *err)
{
	const char *p = h->val[F_SPACEDIRS];
	int ln = h->line[F_SPACEDIRS], n = 0, comps = 0, vecs = 0, none = -1, rc;
	double c[AXES_MAX], len[3] = {1, 1, 1};

	for (;;) {
		while (*p == ' ' || *p == '\t')
			p++;
		if (!*p)
			break;
		const char *at = p;
		int k = parse_vector(&p, c), nan = 0, a = n++ - (h->dim - 3);
		double l = 0;
		if (k < 0 || (*p && *p != ' ' && *p != '\t'))
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: bad space directions near '%.24s'", ln, at);
		for (int i = 0; i < k; i++) {
			nan += isnan(c[i]) != 0;
			l = hypot(l, c[i]);
		}
		/* All NaN is teem's way of saying "none"; some NaN is no vector
		 * (teem refuses it too). */
		if (nan && nan < k)
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: space directions: axis %d: '%.*s' has NaN in "
			                   "some but not all components", ln, n - 1,
			                   (int)(p - at > 60 ? 60 : p - at), at);
		if (k == 0 || nan) { /* no direction, like "none" */
			if (a >= 0)
				none = a;
			continue;
		}
		if (comps && k != comps)
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: space directions of %d and of %d components",
			                   ln, comps, k);
		comps = k;
		if (l == 0 || isinf(l))
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: bad space directions near '%.24s' (%s vector)",
			                   ln, at, l == 0 ? "a zero" : "an infinite");
		if (a < 0 || a >= 3)
			continue;
		vecs++;
		len[a] = l;
		if (k == 3)
			memcpy(h->dir + 3 * a, c, 3 * sizeof *c);
	}
	if ((rc = axis_count(h, F_SPACEDIRS, n, err)) != 0 || vecs == 0)
		return rc;
	if (vecs == 3 && comps == 3) {
		align_error e;
		if ((rc = align__orient_plan(h->dir, h->flags, &h->orient, &e)) != 0)
			return align__fail(err, rc, "line %d: space directions: %s", ln, e.msg);
		h->oriented = 1;
		if (h->orient.dropped)
			note_dropped(h);
		return 0;
	}
	if (!(h->flags & ALIGN_IGNORE_ORIENTATION)) {
		if (vecs < 3)
			return align__fail(err, ALIGN_EUNSUPPORTED,
			                   "line %d: space directions: spatial axis %d has none "
			                   "while others have one " ALIGN__IGNORE_HINT, ln, none);
		return align__fail(err, ALIGN_EUNSUPPORTED,
		                   "line %d: space directions of %d components: only 3-D "
		                   "spaces are honoured " ALIGN__IGNORE_HINT, ln, comps);
	}
	memcpy(h->sp, len, sizeof len);
	note_dropped(h);
	return 0;
}

/* space origin: a vector of the directions' components; all NaN (teem's
 * unknown origin) is 0, some NaN is refused as for space directions.
 * Kept only in a 3-D space. */
static int parse_origin(hdr *h, align_error *err)
{
	const char *p = h->val[F_SPACEORIGIN];
	int ln = h->line[F_SPACEORIGIN], k;
	double c[AXES_MAX];

	k = parse_vector(&p, c);
	while (k > 0 && (*p == ' ' || *p == '\t'))
		p++;
	if (k <= 0 || *p)
		return align__fail(err, ALIGN_EFORMAT, "line %d: bad space origin '%.40s'",
		                   ln, h->val[F_SPACEORIGIN]);
	int nans = 0;
	for (int i = 0; i < k; i++) {
		nans += isnan(c[i]) != 0;
		if (isinf(c[i]))
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: space origin '%.40s' is not finite", ln,
			                   h->val[F_SPACEORIGIN]);
	}
	if (nans && nans != k)
		return align__fail(err, ALIGN_EFORMAT,
		                   "line %d: space origin '%.40s' has NaN in some but not all "
		                   "components", ln, h->val[F_SPACEORIGIN]);
	if (k != 3 && h->oriented)
		return align__fail(err, ALIGN_EFORMAT,
		                   "line %d: space origin of %d components, space directions of 3",
		                   ln, k);
	if (k != 3) {
		align__note(h->note, sizeof h->note,
		            "line %d: space origin of %d components not kept", ln, k);
		return 0;
	}
	for (int i = 0; i < 3; i++)
		h->origin[i] = isnan(c[i]) ? 0 : c[i];
	return 0;
}

int align__nrrd_parse(char *text, size_t len, unsigned flags, hdr *h,
                      align_error *err)
{
	static const char *const required[] = {"dimension", "type", "sizes", "encoding"};
	static const int req_id[] = {F_DIMENSION, F_TYPE, F_SIZES, F_ENCODING};
	double sp[AXES_MAX];
	uint64_t u;
	int rc, ln, known = 0;
	const char *v;

	memset(h, 0, sizeof *h);
	h->flags = flags;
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
	rc = align__type_parse_file(v, &h->ftype);
	if (rc == ALIGN_EUNSUPPORTED)
		return align__fail(err, rc,
		                   "line %d: type '%.40s' is not supported "
		                   "(8- to 32-bit integers, float, double)",
		                   h->line[F_TYPE], v);
	if (rc)
		return align__fail(err, ALIGN_EFORMAT, "line %d: unknown type '%.40s'",
		                   h->line[F_TYPE], v);
	h->type = align__held_type(h->ftype);

	v = h->val[F_ENCODING];
	ln = h->line[F_ENCODING];
	h->enc = -1;
	for (size_t i = 0; i < sizeof encodings / sizeof encodings[0]; i++)
		if (strcasecmp(v, encodings[i].name) == 0)
			h->enc = encodings[i].enc;
	if (h->enc == ENC_REFUSED)
		return align__fail(err, ALIGN_EUNSUPPORTED,
		                   "line %d: encoding '%s' is not supported "
		                   "(raw, gzip, bzip2, ascii)", ln, v);
	if (h->enc < 0)
		return align__fail(err, ALIGN_EFORMAT, "line %d: unknown encoding '%.40s'",
		                   ln, v);

	if ((v = h->val[F_ENDIAN]) != NULL) {
		if (strcasecmp(v, "big") == 0)
			h->big = 1;
		else if (strcasecmp(v, "little") != 0)
			return align__fail(err, ALIGN_EFORMAT, "line %d: unknown endian '%.40s'",
			                   h->line[F_ENDIAN], v);
	}

	if ((rc = parse_sizes(h, err)) != 0)
		return rc;
	/* Guessing little would read a big-endian file as noise; teem requires
	 * the field for such data too. */
	if (!h->val[F_ENDIAN] && align__sample_size(h->ftype) > 1 && h->enc != ENC_ASCII)
		return align__fail(err, ALIGN_EFORMAT,
		                   "missing field 'endian': samples of type '%.40s' are %zu bytes "
		                   "in a binary encoding (add 'endian: little' or 'endian: big')",
		                   h->val[F_TYPE], align__sample_size(h->ftype));

	for (int a = 0; a < AXES_MAX; a++)
		sp[a] = 1.0;
	if (h->val[F_SPACINGS] && (rc = parse_spacings(h, sp, &known, err)) != 0)
		return rc;
	for (int a = 0; a < 3; a++)
		h->sp[a] = sp[a + h->dim - 3];
	if (h->val[F_SPACEDIRS]) {
		/* NRRD allows one of the two (teem refuses both): which would win? */
		if (known)
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: spacings and space directions (line %d) "
			                   "both given", h->line[F_SPACINGS],
			                   h->line[F_SPACEDIRS]);
		if ((rc = parse_dirs(h, err)) != 0)
			return rc;
	} else if ((rc = plan_spacings(h, err)) != 0) {
		return rc;
	}
	if (h->val[F_SPACEORIGIN] && (rc = parse_origin(h, err)) != 0)
		return rc;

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
		if (h->tail && h->enc != ENC_RAW)
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %d: byte skip -1 needs encoding raw", ln);
	}
	return 0;
}

/* The range of an integer sample type: 1; 0 for float types. */
static int int_range(int type, double *lo, double *hi)
{
	switch (type) {
	case ALIGN_U8: *lo = 0, *hi = UINT8_MAX; return 1;
	case ALIGN_I8: *lo = INT8_MIN, *hi = INT8_MAX; return 1;
	case ALIGN_U16: *lo = 0, *hi = UINT16_MAX; return 1;
	case ALIGN_I16: *lo = INT16_MIN, *hi = INT16_MAX; return 1;
	case ALIGN_U32: *lo = 0, *hi = UINT32_MAX; return 1;
	case ALIGN_I32: *lo = INT32_MIN, *hi = INT32_MAX; return 1;
	default: return 0;
	}
}

/* The token tok of data line ln as voxel i: a number of the file's type. */
static int ascii_value(const hdr *h, const align__src *s, const char *tok,
                       uint64_t ln, align_volume *v, size_t i, size_t *changed,
                       align_error *err)
{
	const char *end;
	double d, lo, hi;
	int rc = align__parse_number(tok, &end, &d);

	if (rc == ALIGN_ENOMEM)
		return align__fail(err, rc, "%s: out of memory", s->what);
	if (rc || *end)
		return align__fail(err, ALIGN_EFORMAT, "%s line %llu: '%s' is not a number",
		                   s->what, (unsigned long long)ln, tok);
	if (int_range(h->ftype, &lo, &hi) && !(d >= lo && d <= hi && d == floor(d)))
		return align__fail(err, ALIGN_EFORMAT,
		                   "%s line %llu: '%s' is not a whole number in the range "
		                   "of type '%.24s'", s->what, (unsigned long long)ln, tok,
		                   h->val[F_TYPE]);
	*changed += (size_t)align__store(v, i, d);
	return 0;
}

/* Encoding ascii: the first count numbers of s, separated by blanks or
 * commas, into v; the rest is not read. */
static int read_ascii(const hdr *h, align__src *s, align_volume *v, size_t *changed,
                      align_error *err)
{
	unsigned char buf[4096];
	char tok[72];
	size_t have = 0, pos = 0, i = 0, tn = 0;
	uint64_t ln = 1;
	int rc;

	while (i < h->count) {
		int c = -1;
		if (pos == have) {
			if ((rc = align__src_read(s, buf, sizeof buf, &have, err)) != 0)
				return rc;
			pos = 0;
		}
		if (pos < have)
			c = buf[pos++];
		if (c >= 0 && !align__blank(c) && c != ',') {
			if (tn + 1 >= sizeof tok)
				return align__fail(err, ALIGN_EFORMAT,
				                   "%s line %llu: value '%.24s...' is too long",
				                   s->what, (unsigned long long)ln, tok);
			tok[tn++] = (char)c;
			tok[tn] = '\0';
			continue;
		}
		if (tn > 0 && (rc = ascii_value(h, s, tok, ln, v, i++, changed, err)) != 0)
			return rc;
		tn = 0;
		ln += c == '\n';
		if (c < 0)
			break;
	}
	if (i < h->count)
		return align__fail(err, ALIGN_ETRUNCATED,
		                   "%s: ascii data end after %zu of %zu values", s->what, i,
		                   h->count);
	return 0;
}

/* Encoding bzip2: the rest of s through the caller's decoder. */
static int bunzip(const hdr *h, align__src *s, const align_nrrd_opts *o, void *dst,
                  align_error *err)
{
	const unsigned char *in;
	size_t n;
	void *owned;
	align_error e = {0, ""};
	int rc = align__src_all(s, &in, &n, &owned, err);

	if (rc)
		return rc;
	rc = o->bzip2(o->ctx, in, n, h->byte_skip, dst, h->bytes, &e);
	free(owned);
	if (rc)
		return align__fail(err, rc < 0 ? rc : ALIGN_EFORMAT, "%s: %s", s->what,
		                   e.msg[0] ? e.msg : "bzip2 stream cannot be decoded");
	return 0;
}

/* A bad header must not cost gigabytes.  (bzip2 has no useful bound on
 * its ratio.) */
int align__nrrd_seek_data(const hdr *h, align__src *s, align_error *err)
{
	int rc;

	if ((rc = align__src_skip_lines(s, h->line_skip, err)) != 0)
		return rc;
	if (h->enc == ENC_GZIP)
		return align__inflate_fits(s, h->bytes, h->byte_skip, err);
	if (h->enc == ENC_BZIP2)
		return 0;
	rc = h->tail ? align__src_tail(s, h->bytes, err)
	             : align__src_skip(s, h->byte_skip, err);
	if (rc)
		return rc;
	if (h->enc == ENC_ASCII && s->known && s->left < h->count)
		return align__fail(err, ALIGN_ETRUNCATED,
		                   "%s: %zu values need at least %zu bytes of text, got %llu",
		                   s->what, h->count, h->count, (unsigned long long)s->left);
	if (h->enc == ENC_RAW && s->known && s->left < h->bytes)
		return align__fail(err, ALIGN_ETRUNCATED, "%s: expected %zu bytes, got %llu",
		                   s->what, h->bytes, (unsigned long long)s->left);
	return 0;
}

int align__nrrd_raw_end(const hdr *h, const align__src *s, align_error *err)
{
	if (h->tail || !s->known || !s->left)
		return 0;
	/* As for raw files: more data than the sizes say is a wrong header. */
	const size_t *d = h->size + (h->dim - 3);
	return align__fail(err, ALIGN_EFORMAT, "%s: %llu bytes past the %zu that sizes "
	                   "%zux%zux%zu need", s->what, (unsigned long long)s->left,
	                   h->bytes, d[0], d[1], d[2]);
}

void align__nrrd_type_note(hdr *h, size_t changed)
{
	char what[64];
	snprintf(what, sizeof what, "line %d: type '%.24s'", h->line[F_TYPE], h->val[F_TYPE]);
	align__convert_note(h->note, sizeof h->note, what, h->type, changed, h->count);
}

/* The file's samples (h->bytes) from s into dst; ascii straight into v. */
static int decode(const hdr *h, align__src *s, const align_nrrd_opts *o, void *dst,
                  align_volume *v, size_t *changed, align_error *err)
{
	size_t got;
	int rc;

	switch (h->enc) {
	case ENC_GZIP:
		return align__inflate(s, dst, h->bytes, h->byte_skip, err);
	case ENC_BZIP2:
		return bunzip(h, s, o, dst, err);
	case ENC_ASCII:
		return read_ascii(h, s, v, changed, err);
	default:
		if ((rc = align__src_read(s, dst, h->bytes, &got, err)) == 0 && got < h->bytes)
			rc = align__fail(err, ALIGN_ETRUNCATED, "%s: expected %zu bytes, got %zu",
			                 s->what, h->bytes, got);
		else if (rc == 0)
			rc = align__nrrd_raw_end(h, s, err);
		return rc;
	}
}

/* The voxels after the header, from s (attached data or the data file):
 * decoded, in host byte order, converted to the volume's type, oriented. */
static int read_data(hdr *h, align__src *s, const align_nrrd_opts *o,
                     align_volume **out, align_error *err)
{
	size_t es = align__sample_size(h->ftype), changed = 0;
	const size_t *d = h->size + (h->dim - 3);
	align_volume *v = NULL;
	unsigned char *buf = NULL; /* the file's samples, when they convert */
	int rc, text = h->enc == ENC_ASCII;
	size_t held = h->count * align_type_size(h->type), max = o && o->max_bytes ? o->max_bytes : SIZE_MAX;

	if (held > max || h->bytes > max)
		return align__fail(err, ALIGN_ELIMIT, "sizes %zux%zux%zu of %s need %zu bytes, more "
		                   "than the %zu allowed", d[0], d[1], d[2], align_type_name(h->type),
		                   held > h->bytes ? held : h->bytes, max);
	if ((rc = align__nrrd_seek_data(h, s, err)) != 0 ||
	    (rc = align__volume_new(&v, d[0], d[1], d[2], h->type, err)) != 0)
		return rc;
	if (!text && h->ftype != h->type && !(buf = malloc(h->bytes)))
		rc = align__fail(err, ALIGN_ENOMEM, "%s: out of memory for %zu bytes",
		                 s->what, h->bytes);
	else
		rc = decode(h, s, o, buf ? buf : v->data, v, &changed, err);
	if (!rc && !text && es > 1 && h->big != align__host_big_endian())
		align__swap_bytes(buf ? buf : v->data, h->count, es);
	if (!rc && buf)
		changed = align__convert(v, h->ftype, buf, 1, 0);
	free(buf);
	if (!rc && h->oriented) {
		rc = align__orient_apply(v, &h->orient, h->dir, h->origin, err);
	} else if (!rc) {
		v->sx = h->sp[0], v->sy = h->sp[1], v->sz = h->sp[2];
		v->ox = h->origin[0], v->oy = h->origin[1], v->oz = h->origin[2];
	}
	if (rc) {
		align_volume_destroy(v);
		return rc;
	}
	if (h->ftype != h->type)
		align__nrrd_type_note(h, changed);
	*out = v;
	return 0;
}

/* dir + "/" + name, or name itself when absolute; NULL without memory. */
char *align__nrrd_join(const char *dir, size_t dlen, const char *name)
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
                     const char *dir, size_t dlen, const align_nrrd_opts *o,
                     align_volume **out, align_error *err)
{
	static const align_nrrd_opts none = {0, NULL, NULL, 0};
	hdr h;
	int rc = align__nrrd_parse(text, len, (o = o ? o : &none)->flags, &h, err);
	const char *name = h.val[F_DATAFILE];
	char *path, what[96];
	FILE *f;

	if (!rc && h.enc == ENC_BZIP2 && !o->bzip2)
		rc = align__fail(err, ALIGN_EUNSUPPORTED,
		                 "line %d: encoding '%s': libalign links no bzip2; alignctl "
		                 "reads it (a program gives align_nrrd_opts.bzip2)",
		                 h.line[F_ENCODING], h.val[F_ENCODING]);
	if (rc || !name)
		rc = rc ? rc : read_data(&h, attached, o, out, err);
	else if (!dir)
		rc = align__fail(err, ALIGN_EUNSUPPORTED,
		                 "line %d: detached data file '%.40s' but no directory to find it in",
		                 h.line[F_DATAFILE], name);
	else if (!(path = align__nrrd_join(dir, dlen, name)))
		rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
	else {
		if ((f = align__fopen_regular(path, "data file", &rc, err)) != NULL) {
			align__src s;
			snprintf(what, sizeof what, "data file '%.80s'", name);
			align__src_file(&s, f, what);
			rc = read_data(&h, &s, o, out, err);
			fclose(f);
		}
		free(path);
	}
	return rc ? rc : align__done(err, h.note);
}

int align_nrrd_read_mem_opts(const void *buf, size_t len,
                             const char *dir_for_detached,
                             const align_nrrd_opts *opts, align_volume **out,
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
	               dir_for_detached ? strlen(dir_for_detached) : 0, opts, out, err);
	free(text);
	return rc;
}

int align_nrrd_read_mem(const void *buf, size_t len,
                        const char *dir_for_detached, align_volume **out,
                        align_error *err)
{
	return align_nrrd_read_mem_opts(buf, len, dir_for_detached, NULL, out, err);
}

int align_nrrd_read(const char *path, align_volume **out, align_error *err)
{
	return align_nrrd_read_opts(path, NULL, out, err);
}

int align_nrrd_read_max(const char *path, size_t max_bytes, align_volume **out,
                        align_error *err)
{
	align_nrrd_opts o = {0, NULL, NULL, max_bytes};
	return align_nrrd_read_opts(path, &o, out, err);
}

int align__nrrd_head(const char *path, char **textp, size_t *hlenp, FILE **fp,
                     align_error *err)
{
	size_t len = 0, hlen = 0, doff = 0, cap = 0;
	char *text = NULL, b[128];
	FILE *f;
	int rc = 0;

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
	if (fseeko(f, (off_t)doff, SEEK_SET) != 0)
		rc = align__fail(err, ALIGN_EIO, "cannot seek in '%.160s': %s", path,
		                 align__syserr(errno, b, sizeof b));
out:
	if (rc) {
		free(text);
		fclose(f);
		return rc;
	}
	*textp = text;
	*hlenp = hlen;
	*fp = f;
	return 0;
}

const char *align__nrrd_dir(const char *path, size_t *dlen)
{
	const char *slash = strrchr(path, '/');
	*dlen = slash ? (slash == path ? 1 : (size_t)(slash - path)) : 1;
	return slash ? path : ".";
}

int align_nrrd_read_opts(const char *path, const align_nrrd_opts *opts,
                         align_volume **out, align_error *err)
{
	size_t hlen, dlen;
	char *text;
	FILE *f;
	int rc;

	if (!path || !out)
		return align__fail(err, ALIGN_EINVAL, "nrrd: NULL %s",
		                   path ? "output" : "path");
	if ((rc = align__nrrd_head(path, &text, &hlen, &f, err)) != 0)
		return rc;
	align__src s;
	align__src_file(&s, f, "data");
	const char *dir = align__nrrd_dir(path, &dlen);
	rc = read_nrrd(text, hlen, &s, dir, dlen, opts, out, err);
	free(text);
	fclose(f);
	return rc;
}
