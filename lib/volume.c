/* Voxel types and in-memory volumes (align/volume.h, "Voxel types", "Volumes"). */
#include <ctype.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define DIM_MAX ((size_t)1 << 30)

size_t align_type_size(int type)
{
	switch (type) {
	case ALIGN_U8: return 1;
	case ALIGN_U16: return 2;
	case ALIGN_I16: return 2;
	case ALIGN_F32: return 4;
	default: return 0;
	}
}

size_t align__sample_size(int type)
{
	switch (type) {
	case ALIGN_I8: return 1;
	case ALIGN_I32: case ALIGN_U32: return 4;
	case ALIGN_F64: return 8;
	default: return align_type_size(type);
	}
}

int align__held_type(int type)
{
	switch (type) {
	case ALIGN_I8: return ALIGN_I16;
	case ALIGN_I32: case ALIGN_U32: case ALIGN_F64: return ALIGN_F32;
	default: return align_type_size(type) ? type : 0;
	}
}

const char *align_type_name(int type)
{
	switch (type) {
	case ALIGN_U8: return "u8";
	case ALIGN_U16: return "u16";
	case ALIGN_I16: return "i16";
	case ALIGN_F32: return "f32";
	case ALIGN_I8: return "i8";
	case ALIGN_I32: return "i32";
	case ALIGN_U32: return "u32";
	case ALIGN_F64: return "f64";
	default: return NULL;
	}
}

static const struct {
	const char *name;
	int type; /* 0: a NRRD type nothing here reads */
} type_names[] = {
	{"u8", ALIGN_U8}, {"uchar", ALIGN_U8}, {"unsigned char", ALIGN_U8},
	{"uint8", ALIGN_U8}, {"uint8_t", ALIGN_U8},
	{"u16", ALIGN_U16}, {"ushort", ALIGN_U16}, {"unsigned short", ALIGN_U16},
	{"unsigned short int", ALIGN_U16}, {"uint16", ALIGN_U16},
	{"uint16_t", ALIGN_U16},
	{"i16", ALIGN_I16}, {"short", ALIGN_I16}, {"short int", ALIGN_I16},
	{"signed short", ALIGN_I16}, {"signed short int", ALIGN_I16},
	{"int16", ALIGN_I16}, {"int16_t", ALIGN_I16},
	{"f32", ALIGN_F32}, {"float", ALIGN_F32},
	{"signed char", ALIGN_I8}, {"int8", ALIGN_I8}, {"int8_t", ALIGN_I8},
	{"i8", ALIGN_I8},
	{"int", ALIGN_I32}, {"signed int", ALIGN_I32}, {"int32", ALIGN_I32},
	{"int32_t", ALIGN_I32}, {"i32", ALIGN_I32},
	{"uint", ALIGN_U32}, {"unsigned int", ALIGN_U32}, {"uint32", ALIGN_U32},
	{"uint32_t", ALIGN_U32}, {"u32", ALIGN_U32},
	{"longlong", 0}, {"long long", 0}, {"long long int", 0},
	{"signed long long", 0}, {"signed long long int", 0}, {"int64", 0},
	{"int64_t", 0}, {"i64", 0}, {"ulonglong", 0}, {"unsigned long long", 0},
	{"unsigned long long int", 0}, {"uint64", 0}, {"uint64_t", 0},
	{"u64", 0}, {"double", ALIGN_F64}, {"f64", ALIGN_F64}, {"block", 0},
};

int align_type_parse(const char *name, int *type)
{
	int t, rc = type ? align__type_parse_file(name, &t) : ALIGN_EINVAL;
	if (rc == 0 && !align_type_size(t))
		return ALIGN_EUNSUPPORTED;
	if (rc == 0)
		*type = t;
	return rc;
}

int align__type_parse_file(const char *name, int *type)
{
	char norm[32];
	size_t n = 0;

	if (!name || !type)
		return ALIGN_EINVAL;
	/* Lower case, blanks trimmed and collapsed: "Unsigned  Char" == "unsigned char". */
	for (const char *p = name; *p; p++) {
		unsigned char c = (unsigned char)*p;
		if (isspace(c)) {
			if (n > 0 && norm[n - 1] != ' ' && n < sizeof norm)
				norm[n++] = ' ';
			continue;
		}
		if (n + 1 >= sizeof norm)
			return ALIGN_EINVAL;
		norm[n++] = (char)tolower(c);
	}
	if (n > 0 && norm[n - 1] == ' ')
		n--;
	if (n >= sizeof norm)
		return ALIGN_EINVAL;
	norm[n] = '\0';
	for (size_t i = 0; i < sizeof type_names / sizeof type_names[0]; i++) {
		if (strcmp(norm, type_names[i].name) == 0) {
			if (type_names[i].type == 0)
				return ALIGN_EUNSUPPORTED;
			*type = type_names[i].type;
			return 0;
		}
	}
	return ALIGN_EINVAL;
}

int align__volume_size(size_t nx, size_t ny, size_t nz, int type,
                       size_t *bytes, align_error *err)
{
	size_t es = align_type_size(type);

	if (es == 0)
		return align__fail(err, ALIGN_EINVAL, "volume: unknown voxel type %d",
		                   type);
	if (nx == 0 || ny == 0 || nz == 0)
		return align__fail(err, ALIGN_EDIMS,
		                   "volume: dimensions %zu x %zu x %zu: a dimension is 0",
		                   nx, ny, nz);
	if (align__mul(nx, ny, bytes) || align__mul(*bytes, nz, bytes) ||
	    align__mul(*bytes, es, bytes))
		return align__fail(err, ALIGN_EOVERFLOW,
		                   "volume: %zu x %zu x %zu voxels of %zu bytes overflow size_t",
		                   nx, ny, nz, es);
	if (nx > DIM_MAX || ny > DIM_MAX || nz > DIM_MAX)
		return align__fail(err, ALIGN_EDIMS,
		                   "volume: dimensions %zu x %zu x %zu: above 2^30",
		                   nx, ny, nz);
	return 0;
}

int align__volume_new(align_volume **out, size_t nx, size_t ny, size_t nz,
                      int type, align_error *err)
{
	size_t bytes;
	align_volume *v;
	int rc;

	if (!out)
		return align__fail(err, ALIGN_EINVAL, "volume: NULL output");
	rc = align__volume_size(nx, ny, nz, type, &bytes, err);
	if (rc)
		return rc;
	v = calloc(1, sizeof *v);
	if (!v)
		return align__fail(err, ALIGN_ENOMEM, "volume: out of memory");
	v->data = calloc(bytes, 1);
	if (!v->data) {
		free(v);
		return align__fail(err, ALIGN_ENOMEM,
		                   "volume: out of memory for %zu bytes", bytes);
	}
	v->nx = nx;
	v->ny = ny;
	v->nz = nz;
	v->type = type;
	v->sx = v->sy = v->sz = 1.0;
	v->ox = v->oy = v->oz = 0.0;
	*out = v;
	return 0;
}

int align_volume_create(align_volume **out, size_t nx, size_t ny, size_t nz,
                        int type)
{
	return align__volume_new(out, nx, ny, nz, type, NULL);
}

void align_volume_destroy(align_volume *v)
{
	if (!v)
		return;
	free(v->data);
	free(v);
}

size_t align_volume_bytes(const align_volume *v)
{
	if (!v)
		return 0;
	/* A volume made here never overflows; a hand-edited one gives 0. */
	size_t b;
	if (align__mul(v->nx, v->ny, &b) || align__mul(b, v->nz, &b) ||
	    align__mul(b, align_type_size(v->type), &b))
		return 0;
	return b;
}

/* Offset of (x, y, z), or SIZE_MAX when out of range. */
static size_t offset(const align_volume *v, size_t x, size_t y, size_t z)
{
	if (!v || !v->data || x >= v->nx || y >= v->ny || z >= v->nz)
		return SIZE_MAX;
	return x + v->nx * (y + v->ny * z);
}

double align__sample_get(int type, const void *p, size_t i)
{
	switch (type) {
	case ALIGN_U8: return ((const uint8_t *)p)[i];
	case ALIGN_U16: return ((const uint16_t *)p)[i];
	case ALIGN_I16: return ((const int16_t *)p)[i];
	case ALIGN_F32: return ((const float *)p)[i];
	case ALIGN_I8: return ((const int8_t *)p)[i];
	case ALIGN_I32: return ((const int32_t *)p)[i];
	case ALIGN_U32: return ((const uint32_t *)p)[i];
	case ALIGN_F64: return ((const double *)p)[i];
	default: return NAN;
	}
}

static double value_at(const align_volume *v, size_t i)
{
	return align__sample_get(v->type, v->data, i);
}

double align_volume_get(const align_volume *v, size_t x, size_t y, size_t z)
{
	size_t i = offset(v, x, y, z);
	return i == SIZE_MAX ? NAN : value_at(v, i);
}

/* Round and clamp to [lo, hi] before converting: out-of-range casts are UB. */
static double to_int(double value, double lo, double hi)
{
	if (isnan(value))
		return 0;
	if (value < lo)
		return lo;
	if (value > hi)
		return hi;
	return round(value);
}

/* The nearest float; beyond the float range infinity (a cast would be UB). */
static float to_float(double value)
{
	if (value > FLT_MAX)
		return INFINITY;
	if (value < -FLT_MAX)
		return -INFINITY;
	return (float)value;
}

/* Store value at index i of a volume of type (rounded, clamped). */
static void put(int type, void *p, size_t i, double value)
{
	switch (type) {
	case ALIGN_U8:
		((uint8_t *)p)[i] = (uint8_t)to_int(value, 0, UINT8_MAX);
		break;
	case ALIGN_U16:
		((uint16_t *)p)[i] = (uint16_t)to_int(value, 0, UINT16_MAX);
		break;
	case ALIGN_I16:
		((int16_t *)p)[i] = (int16_t)to_int(value, INT16_MIN, INT16_MAX);
		break;
	case ALIGN_F32:
		((float *)p)[i] = to_float(value);
		break;
	default:
		break;
	}
}

void align_volume_set(align_volume *v, size_t x, size_t y, size_t z,
                      double value)
{
	size_t i = offset(v, x, y, z);
	if (i != SIZE_MAX)
		put(v->type, v->data, i, value);
}

int align__store(align_volume *v, size_t i, double value)
{
	put(v->type, v->data, i, value);
	double got = value_at(v, i);
	return !(got == value || (isnan(got) && isnan(value)));
}

size_t align__convert(align_volume *v, int type, const void *src, double slope,
                      double inter)
{
	size_t n = v->nx * v->ny * v->nz, changed = 0;
	int scaled = slope != 1 || inter != 0;
	for (size_t i = 0; i < n; i++) {
		double x = align__sample_get(type, src, i);
		changed += (size_t)align__store(v, i, scaled ? slope * x + inter : x);
	}
	return changed;
}

void align__convert_note(char *note, size_t len, const char *what, int to,
                         size_t changed, size_t n)
{
	if (changed)
		align__note(note, len, "%s -> %s: %zu of %zu values rounded", what,
		            align_type_name(to), changed, n);
	else
		align__note(note, len, "%s -> %s: exact", what, align_type_name(to));
}

void align__note(char *note, size_t len, const char *fmt, ...)
{
	size_t n = strlen(note);
	va_list ap;
	if (n > 0 && n + 2 < len) {
		memcpy(note + n, "; ", 3);
		n += 2;
	}
	va_start(ap, fmt);
	align__vsnprintf(note + n, len - n, fmt, ap);
	va_end(ap);
}

int align__done(align_error *err, const char *note)
{
	if (err) {
		err->code = 0;
		snprintf(err->msg, sizeof err->msg, "%s", note);
	}
	return 0;
}

int align_volume_from_samples(align_volume **out, size_t nx, size_t ny,
                              size_t nz, int type, const void *samples,
                              double slope, double inter, align_error *err)
{
	int held = align__held_type(type), scaled = slope != 1 || inter != 0;
	align_volume *v;
	char note[sizeof err->msg] = "", what[64];
	int rc;

	if (!out || !samples || !held)
		return align__fail(err, ALIGN_EINVAL, "samples: %s",
		                   held ? "NULL argument" : "unknown sample type");
	if (!isfinite(slope) || !isfinite(inter))
		return align__fail(err, ALIGN_EINVAL,
		                   "samples: slope %g and inter %g must be finite", slope,
		                   inter);
	if ((rc = align__volume_new(&v, nx, ny, nz, scaled ? ALIGN_F32 : held, err)))
		return rc;
	if (held == type && !scaled) {
		memcpy(v->data, samples, align_volume_bytes(v));
	} else {
		size_t changed = align__convert(v, type, samples, slope, inter);
		if (scaled)
			align__snprintf(what, sizeof what, "%s * %g + %g", align_type_name(type),
			         slope, inter);
		else
			snprintf(what, sizeof what, "%s", align_type_name(type));
		align__convert_note(note, sizeof note, what, v->type, changed,
		                    nx * ny * nz);
	}
	*out = v;
	return align__done(err, note);
}

int align_volume_range(const align_volume *v, double *min, double *max)
{
	size_t n;
	double lo = INFINITY, hi = -INFINITY;

	if (!v || !v->data || align_type_size(v->type) == 0)
		return ALIGN_EINVAL;
	n = align_volume_bytes(v) / align_type_size(v->type);
	for (size_t i = 0; i < n; i++) {
		double d = value_at(v, i);
		if (!isfinite(d))
			continue;
		if (d < lo)
			lo = d;
		if (d > hi)
			hi = d;
	}
	if (lo > hi)
		return ALIGN_ERANGE;
	if (min)
		*min = lo;
	if (max)
		*max = hi;
	return 0;
}

int align__host_big_endian(void)
{
	const uint16_t one = 1;
	unsigned char b;
	memcpy(&b, &one, 1);
	return b == 0;
}

void align__swap_bytes(void *data, size_t count, size_t size)
{
	unsigned char *p = data;
	if (size < 2)
		return;
	for (size_t i = 0; i < count; i++, p += size)
		for (size_t a = 0, b = size - 1; a < b; a++, b--) {
			unsigned char t = p[a];
			p[a] = p[b];
			p[b] = t;
		}
}
