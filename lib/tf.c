/* Transfer functions: piecewise-linear RGBA over the value (align/tf.h). */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

struct align_tf {
	size_t n, cap;
	double *v;       /* n values, non-decreasing */
	float (*c)[4];   /* n colours + opacities */
	size_t *nz;      /* nz[i]: points among 0..i-1 with opacity > 0 */
	double amax;
};

static void tf_free(align_tf *tf)
{
	if (!tf)
		return;
	free(tf->v);
	free(tf->c);
	free(tf->nz);
	free(tf);
}

void align_tf_destroy(align_tf *tf)
{
	tf_free(tf);
}

static align_tf *tf_alloc(size_t cap)
{
	align_tf *tf = calloc(1, sizeof *tf);
	if (!tf)
		return NULL;
	tf->cap = cap;
	tf->v = malloc(cap * sizeof *tf->v);
	tf->c = malloc(cap * sizeof *tf->c);
	if (!tf->v || !tf->c) {
		tf_free(tf);
		return NULL;
	}
	return tf;
}

/* Shrink to n points and build the tables the queries use. */
static int tf_finish(align_tf *tf)
{
	/* Shrinking may fail harmlessly: then the larger blocks stay. */
	void *p = realloc(tf->v, tf->n * sizeof *tf->v);
	if (p)
		tf->v = p;
	p = realloc(tf->c, tf->n * sizeof *tf->c);
	if (p)
		tf->c = p;
	tf->nz = malloc((tf->n + 1) * sizeof *tf->nz);
	if (!tf->nz)
		return ALIGN_ENOMEM;
	tf->nz[0] = 0;
	tf->amax = 0;
	for (size_t i = 0; i < tf->n; i++) {
		tf->nz[i + 1] = tf->nz[i] + (tf->c[i][3] > 0);
		if (tf->c[i][3] > tf->amax)
			tf->amax = tf->c[i][3];
	}
	return 0;
}

static const char *const field[5] = {"value", "r", "g", "b", "a"};

/* Check point x (value r g b a) against the rules of align_tf_parse() and
 * append it; where names it in messages ("line 3", "point 2"). */
static int add_point(align_tf *tf, const double x[5], const char *where,
                     align_error *err)
{
	for (int k = 0; k < 5; k++)
		if (!isfinite(x[k]))
			return align__fail(err, ALIGN_ERANGE, "%s: %s is not finite",
			                   where, field[k]);
	/* Colour and opacity alike: the opacity is that of one opacity unit
	 * of material (VTK's, VolPack's and ParaView's meaning). */
	for (int k = 1; k < 5; k++)
		if (x[k] < 0 || x[k] > 1)
			return align__fail(err, ALIGN_ERANGE,
			                   "%s: %s %.10g is outside [0, 1]%s", where,
			                   field[k], x[k],
			                   k == 4 ? " (an opacity, not an extinction)" : "");
	if (tf->n > 0 && x[0] < tf->v[tf->n - 1])
		return align__fail(err, ALIGN_EFORMAT,
		                   "%s: value %g is below the previous point's "
		                   "%g (points must be in non-decreasing order)",
		                   where, x[0], tf->v[tf->n - 1]);
	if (tf->n == ALIGN_TF_MAX_POINTS)
		return align__fail(err, ALIGN_ELIMIT, "%s: more than %d points",
		                   where, ALIGN_TF_MAX_POINTS);
	if (tf->n == tf->cap) {
		size_t ncap = tf->cap * 2;
		double *nv = realloc(tf->v, ncap * sizeof *tf->v);
		if (nv)
			tf->v = nv;
		float(*nc)[4] = realloc(tf->c, ncap * sizeof *tf->c);
		if (nc)
			tf->c = nc;
		if (!nv || !nc)
			return align__fail(err, ALIGN_ENOMEM, "out of memory");
		tf->cap = ncap;
	}
	tf->v[tf->n] = x[0];
	for (int k = 0; k < 4; k++)
		tf->c[tf->n][k] = (float)x[k + 1];
	tf->n++;
	return 0;
}

/* Parse one line (NUL-terminated, comment already cut) into point tf->n. */
static int parse_point(align_tf *tf, const char *s, size_t lineno,
                       align_error *err)
{
	double x[5];
	int n = 0;
	for (;;) {
		while (align__blank((unsigned char)*s))
			s++;
		if (*s == '\0')
			break;
		if (n == 5)
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %zu: more than 5 fields "
			                   "(value r g b a)", lineno);
		const char *e;
		int rc = align__parse_number(s, &e, &x[n]);
		if (rc == ALIGN_ENOMEM)
			return align__fail(err, rc, "no memory for the C locale");
		if (rc < 0 || (*e != '\0' && !align__blank((unsigned char)*e))) {
			int k = 0;
			while (s[k] && !align__blank((unsigned char)s[k]) && k < 40)
				k++;
			return align__fail(err, ALIGN_EFORMAT,
			                   "line %zu: %s '%.*s' is not a number",
			                   lineno, field[n], k, s);
		}
		s = e;
		n++;
	}
	if (n == 0)
		return 0;
	if (n < 5)
		return align__fail(err, ALIGN_EFORMAT,
		                   "line %zu: %d field%s, expected 5 "
		                   "(value r g b a)", lineno, n, n == 1 ? "" : "s");
	char where[32];
	snprintf(where, sizeof where, "line %zu", lineno);
	int rc = add_point(tf, x, where, err);
	return rc < 0 ? rc : 1;
}

int align_tf_parse(const char *text, size_t len, align_tf **out,
                   align_error *err)
{
	if (!out || (!text && len > 0))
		return align__fail(err, ALIGN_EINVAL, "NULL text or output");

	/* A point takes at least 10 bytes ("0 0 0 0 0\n"): start there. */
	size_t cap = len / 10 + 1;
	if (cap > ALIGN_TF_MAX_POINTS)
		cap = ALIGN_TF_MAX_POINTS;
	align_tf *tf = tf_alloc(cap);
	char *buf = NULL;
	size_t bufcap = 0;
	int rc = 0;
	if (!tf) {
		rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
		goto out;
	}

	size_t lineno = 0;
	for (size_t pos = 0; pos < len;) {
		const char *nl = memchr(text + pos, '\n', len - pos);
		size_t end = nl ? (size_t)(nl - text) : len;
		size_t n = end - pos;
		lineno++;
		if (memchr(text + pos, '\0', n)) {
			rc = align__fail(err, ALIGN_EFORMAT, "line %zu: NUL byte",
			                 lineno);
			goto out;
		}
		const char *hash = memchr(text + pos, '#', n);
		if (hash)
			n = (size_t)(hash - (text + pos));
		if (n + 1 > bufcap) {
			char *nb = realloc(buf, n + 1);
			if (!nb) {
				rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
				goto out;
			}
			buf = nb;
			bufcap = n + 1;
		}
		memcpy(buf, text + pos, n);
		buf[n] = '\0';
		rc = parse_point(tf, buf, lineno, err);
		if (rc < 0)
			goto out;
		pos = end + 1;
	}
	if (tf->n == 0) {
		rc = align__fail(err, ALIGN_EFORMAT,
		                 "no points (expected lines \"value r g b a\")");
		goto out;
	}
	if (tf_finish(tf) < 0) {
		rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
		goto out;
	}
	*out = tf;
	tf = NULL;
	rc = 0;
out:
	free(buf);
	tf_free(tf);
	return rc;
}

int align_tf_read(const char *path, align_tf **out, align_error *err)
{
	if (!path || !out)
		return align__fail(err, ALIGN_EINVAL, "NULL path or output");
	int rc;
	FILE *fp = align__fopen_regular(path, "transfer function", &rc, err);
	if (!fp)
		return rc;

	char *text = NULL;
	size_t len = 0, cap = 0;
	for (;;) {
		if (len == cap) {
			if (cap > ALIGN_TF_MAX_FILE) {
				rc = align__fail(err, ALIGN_ELIMIT,
				                 "%s: larger than %zu bytes", path,
				                 ALIGN_TF_MAX_FILE);
				goto out;
			}
			size_t ncap = cap ? cap * 2 : 4096;
			char *nt = realloc(text, ncap);
			if (!nt) {
				rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
				goto out;
			}
			text = nt;
			cap = ncap;
		}
		size_t got = fread(text + len, 1, cap - len, fp);
		len += got;
		if (got == 0)
			break;
	}
	if (ferror(fp)) {
		rc = align__fail(err, ALIGN_EIO, "%s: read error", path);
		goto out;
	}
	if (len > ALIGN_TF_MAX_FILE) {
		rc = align__fail(err, ALIGN_ELIMIT, "%s: larger than %zu bytes",
		                 path, ALIGN_TF_MAX_FILE);
		goto out;
	}
	rc = align_tf_parse(text, len, out, err);
	if (rc < 0 && err) {
		char msg[sizeof err->msg];
		memcpy(msg, err->msg, sizeof msg);
		align__fail(err, rc, "%s: %s", path, msg);
	}
out:
	free(text);
	fclose(fp);
	return rc;
}

int align_tf_ramp(align_tf **out, double vmin, double vmax)
{
	if (!out)
		return ALIGN_EINVAL;
	if (!isfinite(vmin) || !isfinite(vmax) || vmin > vmax)
		return ALIGN_ERANGE;
	align_tf *tf = tf_alloc(2);
	if (!tf)
		return ALIGN_ENOMEM;
	tf->n = 2;
	tf->v[0] = vmin;
	tf->v[1] = vmax;
	for (int k = 0; k < 4; k++) {
		tf->c[0][k] = 0;
		tf->c[1][k] = 1;
	}
	tf->c[1][3] = (float)ALIGN_TF_RAMP_ALPHA;
	if (tf_finish(tf) < 0) {
		tf_free(tf);
		return ALIGN_ENOMEM;
	}
	*out = tf;
	return 0;
}

int align_tf_from_points(align_tf **out, size_t n, const double *values,
                         const float (*rgba)[4], align_error *err)
{
	if (!out || (n && (!values || !rgba)))
		return align__fail(err, ALIGN_EINVAL, "NULL points or output");
	if (n == 0)
		return align__fail(err, ALIGN_EFORMAT, "no points");
	if (n > ALIGN_TF_MAX_POINTS)
		return align__fail(err, ALIGN_ELIMIT, "%zu points, at most %d", n,
		                   ALIGN_TF_MAX_POINTS);
	align_tf *tf = tf_alloc(n);
	if (!tf)
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	for (size_t i = 0; i < n; i++) {
		double x[5] = {values[i], rgba[i][0], rgba[i][1], rgba[i][2], rgba[i][3]};
		char where[32];
		snprintf(where, sizeof where, "point %zu", i + 1);
		int rc = add_point(tf, x, where, err);
		if (rc < 0) {
			tf_free(tf);
			return rc;
		}
	}
	if (tf_finish(tf) < 0) {
		tf_free(tf);
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	}
	*out = tf;
	return 0;
}

/* Number of points with value <= x (x not NaN). */
static size_t upper(const align_tf *tf, double x)
{
	size_t lo = 0, hi = tf->n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (tf->v[mid] <= x)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

void align_tf_eval(const align_tf *tf, double value, float rgba[4])
{
	if (!tf || isnan(value)) {
		rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0;
		return;
	}
	size_t u = upper(tf, value);
	if (u == 0 || u == tf->n) {
		const float *c = tf->c[u == 0 ? 0 : tf->n - 1];
		memcpy(rgba, c, 4 * sizeof *c);
		return;
	}
	/* v[u-1] <= value < v[u]: a segment of positive width.  Halving
	 * keeps the differences finite even across the whole double range. */
	double a = tf->v[u - 1], b = tf->v[u];
	double t = (value * 0.5 - a * 0.5) / (b * 0.5 - a * 0.5);
	if (!(t >= 0))
		t = 0;
	if (t > 1)
		t = 1;
	for (int k = 0; k < 4; k++) {
		double c0 = tf->c[u - 1][k], c1 = tf->c[u][k];
		rgba[k] = (float)(c0 + t * (c1 - c0));
	}
}

size_t align_tf_points(const align_tf *tf)
{
	return tf ? tf->n : 0;
}

int align_tf_point(const align_tf *tf, size_t i, double *value, float rgba[4])
{
	if (!tf || i >= tf->n)
		return ALIGN_EINVAL;
	if (value)
		*value = tf->v[i];
	if (rgba)
		memcpy(rgba, tf->c[i], sizeof tf->c[i]);
	return 0;
}

double align_tf_max_alpha(const align_tf *tf)
{
	return tf ? tf->amax : 0;
}

int align_tf_empty(const align_tf *tf, double lo, double hi)
{
	if (!tf || isnan(lo) || isnan(hi))
		return 0;
	if (lo > hi) {
		double t = lo;
		lo = hi;
		hi = t;
	}
	/* Opacity is linear between points, so its largest value on [lo, hi]
	 * is at lo, at hi, or at a point inside.  Points at exactly lo other
	 * than the last one there are left limits outside the interval. */
	float c[4];
	align_tf_eval(tf, lo, c);
	if (c[3] != 0)
		return 0;
	align_tf_eval(tf, hi, c);
	if (c[3] != 0)
		return 0;
	size_t a = upper(tf, lo), b = upper(tf, hi);
	return tf->nz[b] == tf->nz[a];
}
