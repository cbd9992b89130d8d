/* ParaView's JSON presets as transfer functions (tfjson.h), through jansson. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <strings.h>
#include "seterr.h"
#include "tfjson.h"

/* Samples either side of the midpoint of a curved opacity segment. */
#define SIDE 64

int tfjson_is_json(const char *path)
{
	/* Only a regular file is looked into: a FIFO would block, and the
	 * text reader refuses what is not one with a message. */
	struct stat st;
	if (stat(path, &st) == 0 && !S_ISREG(st.st_mode))
		return 0;
	size_t n = strlen(path);
	if (n >= 5 && strcasecmp(path + n - 5, ".json") == 0)
		return 1;
	FILE *f = fopen(path, "rb");
	if (!f)
		return 0;
	int c;
	while ((c = getc(f)) == ' ' || c == '\t' || c == '\r' || c == '\n')
		;
	fclose(f);
	return c == '[' || c == '{';
}

/* A piecewise-linear function: n nodes at non-decreasing x, k values each. */
typedef struct curve {
	size_t n, cap;
	int k;
	double *x, *v;
} curve;

static int add(curve *c, double x, const double *v)
{
	if (c->n == c->cap) {
		size_t cap = c->cap ? 2 * c->cap : 64;
		double *nx = realloc(c->x, cap * sizeof *nx);
		if (nx)
			c->x = nx;
		double *nv = nx ? realloc(c->v, cap * (size_t)c->k * sizeof *nv) : NULL;
		if (!nv)
			return -1;
		c->v = nv;
		c->cap = cap;
	}
	c->x[c->n] = x;
	memcpy(c->v + c->n * (size_t)c->k, v, (size_t)c->k * sizeof *v);
	c->n++;
	return 0;
}

/* First node at or after x (lower), first node after x (upper). */
static size_t bound(const curve *c, double x, int upper)
{
	size_t lo = 0, hi = c->n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (upper ? c->x[mid] <= x : c->x[mid] < x)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

/* The value at x into out: coming from the left (right = 0) or the right,
 * which differ only at a step; the end nodes' values beyond them. */
/* a + t (b - a), and where x lies from a to b, for nodes whose distance
 * overflows (-1e308 to 1e308): the same operations where it does not. */
static double between(double a, double b, double t)
{
	double d = b - a;
	return isfinite(d) ? a + t * d : a * (1 - t) + b * t;
}

static double fraction(double x, double a, double b)
{
	double d = b - a;
	return isfinite(d) ? (x - a) / d : (x / 2 - a / 2) / (b / 2 - a / 2);
}

static void at(const curve *c, double x, int right, double *out)
{
	size_t lo = bound(c, x, 0), hi = bound(c, x, 1), k = (size_t)c->k;
	if (lo < hi || lo == 0 || lo == c->n) {
		size_t i = lo < hi ? (right ? hi - 1 : lo) : lo == 0 ? 0 : c->n - 1;
		memcpy(out, c->v + i * k, k * sizeof *out);
		return;
	}
	double t = fraction(x, c->x[lo - 1], c->x[lo]);
	for (size_t j = 0; j < k; j++) {
		double a = c->v[(lo - 1) * k + j], b = c->v[lo * k + j];
		out[j] = a + t * (b - a);
	}
}

/*
 * vtkPiecewiseFunction between two nodes, as a fraction of the way from
 * y1 to y2 at t in [0, 1] of the way from x1 to x2, for midpoint m and
 * sharpness s in [0.01, 0.99]: t is bent so the curve passes the midpoint
 * at 1/2, sharpened by a power, and put through a Hermite curve whose end
 * slopes shrink as s grows; clamped to [0, 1] as VTK clamps to [y1, y2].
 */
static double vtk_shape(double t, double m, double s)
{
	t = t < m ? 0.5 * t / m : 0.5 + 0.5 * (t - m) / (1 - m);
	if (t < 0.5)
		t = 0.5 * pow(2 * t, 1 + 10 * s);
	else if (t > 0.5)
		t = 1 - 0.5 * pow(2 * (1 - t), 1 + 10 * s);
	double tt = t * t, ttt = tt * t;
	double f = -2 * ttt + 3 * tt + (2 * ttt - 3 * tt + t) * (1 - s);
	return f < 0 ? 0 : f > 1 ? 1 : f;
}

/* The inside of opacity segment (x1, y1)-(x2, y2), x1 < x2, as nodes. */
static int segment(curve *o, double x1, double y1, double x2, double y2, double m, double s)
{
	if (s < 0.01 && m == 0.5)
		return 0; /* linear: nothing between */
	m = m < 0.00001 ? 0.00001 : m > 0.99999 ? 0.99999 : m;
	double xm = between(x1, x2, m), mid = 0.5 * (y1 + y2);
	if (s < 0.01)
		return add(o, xm, &mid);
	if (s > 0.99) /* the later value from the midpoint on, our steps' rule */
		return add(o, xm, &y1) || add(o, xm, &y2);
	for (int i = 1; i < 2 * SIDE; i++) {
		double t = i <= SIDE ? m * i / SIDE : m + (1 - m) * (i - SIDE) / SIDE;
		double y = y1 + vtk_shape(t, m, s) * (y2 - y1);
		if (add(o, between(x1, x2, t), &y))
			return -1;
	}
	return 0;
}

/*
 * key's array: groups of `group` numbers, x non-decreasing first, the rest
 * in [0, 1] (what[j] names slot j), into c (k = group - 1).
 */
static int read_points(const json_t *p, const char *key, int group, const char *const *what,
                       curve *c, const char *path, align_error *err)
{
	const json_t *a = json_object_get(p, key);
	size_t n = json_array_size(a);
	if (!json_is_array(a) || n == 0 || n % (size_t)group)
		return set_err(err, ALIGN_EFORMAT, "%s: \"%s\" must be an array of %d numbers per "
		               "point (%s)", path, key, group, what[0]);
	c->k = group - 1;
	for (size_t i = 0; i < n; i += (size_t)group) {
		double v[4];
		for (int j = 0; j < group; j++) {
			const json_t *e = json_array_get(a, i + (size_t)j);
			if (!json_is_number(e))
				return set_err(err, ALIGN_EFORMAT, "%s: \"%s\"[%zu] is not a number", path,
				               key, i + (size_t)j);
			v[j] = json_number_value(e);
			if (j && !(v[j] >= 0 && v[j] <= 1))
				return set_err(err, ALIGN_ERANGE, "%s: \"%s\"[%zu] is %g: want %s in [0, 1]",
				               path, key, i + (size_t)j, v[j], what[j]);
		}
		if (c->n && v[0] < c->x[c->n - 1])
			return set_err(err, ALIGN_EFORMAT, "%s: \"%s\"[%zu] is %g, less than the point "
			               "before it (%g): points must be in order", path, key, i, v[0],
			               c->x[c->n - 1]);
		if (add(c, v[0], v + 1))
			return set_err(err, ALIGN_ENOMEM, "out of memory");
	}
	return 0;
}

/* ParaView's opacity nodes (x, y, midpoint, sharpness) as linear ones. */
static int opacity_curve(const curve *pts, curve *o)
{
	o->k = 1;
	for (size_t i = 0; i < pts->n; i++) {
		const double *v = pts->v + 3 * i;
		if (add(o, pts->x[i], v))
			return -1;
		if (i + 1 < pts->n && pts->x[i + 1] > pts->x[i] &&
		    segment(o, pts->x[i], v[0], pts->x[i + 1], v[3], v[1], v[2]))
			return -1;
	}
	return 0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Colour and opacity merged: a point wherever either has one, two at a
 * step of either. */
static int merge(const curve *col, const curve *op, align_tf **out, const char *path,
                 align_error *err)
{
	size_t n = col->n + op->n, m = 0;
	double *xs = malloc(n * sizeof *xs), *vals = malloc(2 * n * sizeof *vals);
	float (*rgba)[4] = malloc(2 * n * sizeof *rgba);
	int rc = 0;
	if (!xs || !vals || !rgba) {
		rc = set_err(err, ALIGN_ENOMEM, "out of memory");
		goto out;
	}
	memcpy(xs, col->x, col->n * sizeof *xs);
	memcpy(xs + col->n, op->x, op->n * sizeof *xs);
	qsort(xs, n, sizeof *xs, cmp_double);
	for (size_t i = 0; i < n; i++) {
		if (i && xs[i] == xs[i - 1])
			continue;
		for (int right = 0; right < 2; right++) {
			double c[3], a;
			at(col, xs[i], right, c);
			at(op, xs[i], right, &a);
			float p[4] = {(float)c[0], (float)c[1], (float)c[2], (float)a};
			if (right && memcmp(p, rgba[m - 1], sizeof p) == 0)
				break; /* no step here */
			vals[m] = xs[i];
			memcpy(rgba[m++], p, sizeof p);
		}
	}
	if ((rc = align_tf_from_points(out, m, vals, (const float (*)[4])rgba, err)) != 0) {
		char why[sizeof err->msg];
		snprintf(why, sizeof why, "%s", err->msg);
		/* Its points are the merged curves', not the file's. */
		set_err(err, rc, "%s: its curves as %zu linear points (midpoints and sharpnesses "
		        "sampled, colour and opacity merged): %s", path, m, why);
	}
out:
	free(xs);
	free(vals);
	free(rgba);
	return rc;
}

/* The preset to read: root itself, or the first of an array. */
static const json_t *preset_of(const json_t *root, char *note, size_t len, const char *path,
                               align_error *err)
{
	const json_t *p = root;
	size_t n = json_is_array(root) ? json_array_size(root) : 1;
	if (json_is_array(root))
		p = json_array_get(root, 0);
	if (!json_is_object(p)) {
		set_err(err, ALIGN_EFORMAT, "%s: want a ParaView preset: an object with \"RGBPoints\", "
		        "or an array of them", path);
		return NULL;
	}
	const char *name = json_string_value(json_object_get(p, "Name"));
	if (!json_object_get(p, "RGBPoints")) {
		set_err(err, ALIGN_EFORMAT, "%s: preset '%s' has no \"RGBPoints\"%s", path,
		        name ? name : "", json_object_get(p, "IndexedColors") ?
		        " (indexed colours, for categories, are not supported)" : "");
		return NULL;
	}
	const char *cs = json_string_value(json_object_get(p, "ColorSpace"));
	size_t o = 0;
	if (n > 1)
		o += (size_t)snprintf(note, len, "%s: using the first of %zu presets, '%s'", path, n,
		                      name ? name : "");
	if (cs && strcasecmp(cs, "RGB") != 0 && o < len)
		snprintf(note + o, len - o, "%s%s: ColorSpace '%s' is interpolated in RGB here; "
		         "colours between points differ from ParaView's", o ? "; " : "", path, cs);
	return p;
}

int tfjson_read(const char *path, align_tf **out, char *note, size_t len, align_error *err)
{
	static const char *const rgb[] = {"x r g b", "a colour component", "a colour component",
	                                  "a colour component"};
	static const char *const op[] = {"x opacity midpoint sharpness", "an opacity",
	                                 "a midpoint", "a sharpness"};
	note[0] = 0;
	FILE *f = fopen(path, "rb");
	if (!f)
		return set_err(err, ALIGN_EIO, "%s: %s", path, strerror(errno));
	json_error_t je;
	json_t *root = json_loadf(f, 0, &je);
	fclose(f);
	if (!root)
		return set_err(err, ALIGN_EFORMAT, "%s:%d:%d: %s", path, je.line, je.column, je.text);
	curve col = {0}, pts = {0}, o = {0};
	const json_t *p = preset_of(root, note, len, path, err);
	int rc = p ? read_points(p, "RGBPoints", 4, rgb, &col, path, err) : err->code;
	if (!rc && json_object_get(p, "Points"))
		rc = read_points(p, "Points", 4, op, &pts, path, err);
	else if (!rc) { /* ParaView's default: a ramp over the colours' range */
		double ramp[2][3] = {{0, 0.5, 0}, {1, 0.5, 0}};
		pts.k = 3;
		if (add(&pts, col.x[0], ramp[0]) || add(&pts, col.x[col.n - 1], ramp[1]))
			rc = set_err(err, ALIGN_ENOMEM, "out of memory");
	}
	if (!rc && opacity_curve(&pts, &o))
		rc = set_err(err, ALIGN_ENOMEM, "out of memory");
	if (!rc)
		rc = merge(&col, &o, out, path, err);
	free(col.x), free(col.v), free(pts.x), free(pts.v), free(o.x), free(o.v);
	json_decref(root);
	return rc;
}
