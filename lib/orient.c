/* Orientation: volumes in world-axis order (align/volume.h, "Orientation"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

/* Components below this fraction of a vector's length count as zero: a
 * qform made from float quaternions has off-axis terms of about 1e-8. */
#define AXIS_TOL 1e-6

static const char axis_name[3] = {'x', 'y', 'z'};

int align__orient_plan(const double dir[9], unsigned flags, align__orient *o,
                       align_error *err)
{
	int along[3] = {0, 0, 0}, used[3] = {-1, -1, -1}, aligned = 1, plain = 1;

	memset(o, 0, sizeof *o);
	for (int a = 0; a < 3; a++) {
		const double *d = dir + 3 * a;
		double len = hypot(hypot(d[0], d[1]), d[2]);
		int n = 0;
		if (!isfinite(len) || len == 0)
			return align__fail(err, ALIGN_EINVAL,
			                   "axis %d: direction (%g,%g,%g) is %s", a, d[0],
			                   d[1], d[2], len == 0 ? "zero" : "not finite");
		o->len[a] = len;
		for (int w = 0; w < 3; w++)
			if (fabs(d[w]) > AXIS_TOL * len) {
				along[a] = w;
				n++;
			}
		if (n != 1 || used[along[a]] >= 0) {
			aligned = 0;
			if (flags & ALIGN_IGNORE_ORIENTATION)
				continue;
			if (n != 1)
				return align__fail(err, ALIGN_EUNSUPPORTED,
				                   "axis %d: direction (%g,%g,%g) is oblique: only "
				                   "axis-aligned orientations are honoured "
				                   ALIGN__IGNORE_HINT,
				                   a, d[0], d[1], d[2]);
			return align__fail(err, ALIGN_EUNSUPPORTED,
			                   "axes %d and %d: directions both along world %c",
			                   used[along[a]], a, axis_name[along[a]]);
		}
		used[along[a]] = a;
		o->perm[a] = along[a];
		o->flip[a] = d[along[a]] < 0;
		o->sp[a] = fabs(d[along[a]]);
		plain = plain && along[a] == a && !o->flip[a];
	}
	if (flags & ALIGN_IGNORE_ORIENTATION) {
		o->lengths = 1;
		o->dropped = !(aligned && plain);
		for (int a = 0; a < 3; a++) {
			o->perm[a] = a;
			o->flip[a] = 0;
			o->sp[a] = o->len[a];
		}
	}
	return 0;
}

/* n values of es bytes from src to dst[at], dst[at + step], ... (indices
 * in values, so that no pointer leaves the buffer). */
static void copy_row(unsigned char *dst, ptrdiff_t at, ptrdiff_t step,
                     const unsigned char *src, size_t n, size_t es)
{
	switch (es) {
	case 1:
		for (size_t i = 0; i < n; i++, at += step)
			dst[at] = src[i];
		break;
	case 2:
		for (size_t i = 0; i < n; i++, at += step)
			memcpy(dst + 2 * at, src + 2 * i, 2);
		break;
	default:
		for (size_t i = 0; i < n; i++, at += step)
			memcpy(dst + 4 * at, src + 4 * i, 4);
		break;
	}
}

int align__orient_geometry(const align__orient *o, const double dir[9],
                           const double origin[3], const size_t n[3], size_t N[3],
                           double S[3], double O[3])
{
	int moved = 0;
	for (int a = 0; a < 3; a++) {
		N[o->perm[a]] = n[a];
		S[o->perm[a]] = o->sp[a];
		moved |= o->perm[a] != a || o->flip[a];
		O[a] = origin ? origin[a] : 0;
	}
	/* The new voxel (0, 0, 0) is the far end of each flipped axis. */
	for (int a = 0; a < 3; a++)
		if (o->flip[a])
			for (int w = 0; w < 3; w++)
				O[w] += (double)(n[a] - 1) * dir[3 * a + w];
	return moved;
}

int align__orient_apply(align_volume *v, const align__orient *o, const double dir[9],
                        const double origin[3], align_error *err)
{
	const size_t n[3] = {v->nx, v->ny, v->nz};
	size_t N[3], es = align_type_size(v->type);
	double S[3], O[3];
	int moved = align__orient_geometry(o, dir, origin, n, N, S, O);

	if (moved) {
		const size_t st[3] = {1, N[0], N[0] * N[1]};
		ptrdiff_t d[3], base = 0;
		unsigned char *dst = malloc(align_volume_bytes(v));
		const unsigned char *src = v->data;
		if (!dst)
			return align__fail(err, ALIGN_ENOMEM,
			                   "orientation: out of memory for %zu bytes",
			                   align_volume_bytes(v));
		for (int a = 0; a < 3; a++) {
			d[a] = (ptrdiff_t)st[o->perm[a]];
			if (o->flip[a]) {
				base += (ptrdiff_t)(n[a] - 1) * d[a];
				d[a] = -d[a];
			}
		}
		for (size_t z = 0; z < n[2]; z++)
			for (size_t y = 0; y < n[1]; y++, src += n[0] * es)
				copy_row(dst, base + (ptrdiff_t)y * d[1] + (ptrdiff_t)z * d[2], d[0],
				         src, n[0], es);
		free(v->data);
		v->data = dst;
	}
	v->nx = N[0], v->ny = N[1], v->nz = N[2];
	v->sx = S[0], v->sy = S[1], v->sz = S[2];
	v->ox = O[0], v->oy = O[1], v->oz = O[2];
	return 0;
}

int align_volume_orient(align_volume *v, const double dir[9], const double origin[3],
                        unsigned flags, align_error *err)
{
	align__orient o;
	size_t bytes;
	int rc;

	if (!v || !dir || !v->data)
		return align__fail(err, ALIGN_EINVAL, "orientation: NULL %s",
		                   !v || v->data ? "argument" : "volume data");
	align_error e;
	if (align__volume_size(v->nx, v->ny, v->nz, v->type, &bytes, &e) != 0)
		return align__fail(err, ALIGN_EINVAL, "orientation: %s", e.msg);
	for (int w = 0; origin && w < 3; w++)
		if (!isfinite(origin[w]))
			return align__fail(err, ALIGN_EINVAL,
			                   "orientation: origin (%g,%g,%g) is not finite",
			                   origin[0], origin[1], origin[2]);
	if ((rc = align__orient_plan(dir, flags, &o, err)) != 0 ||
	    (rc = align__orient_apply(v, &o, dir, origin, err)) != 0)
		return rc;
	return align__done(err, o.dropped ? "orientation ignored: directions taken as "
	                                    "lengths only" : "");
}
