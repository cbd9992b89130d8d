/*
 * Rendering on the wire (align/wire.h): RENDER, TILE and FRAME payloads,
 * render records, floats, transfer-function points and tiles.  Floats and
 * doubles travel as their bit patterns, so a frame assembled from tiles on
 * one machine is the frame another renders in one process, bit for bit.
 */
#include <math.h>
#include <stdlib.h>
#include "wire_int.h"

void align_wire_floats_put(unsigned char *p, const float *v, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint32_t b;
		memcpy(&b, &v[i], 4);
		be32_put(p + 4 * i, b);
	}
}

void align_wire_floats_get(const unsigned char *p, float *v, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint32_t b = be32_get(p + 4 * i);
		memcpy(&v[i], &b, 4);
	}
}

void align_wire_rrecord_put(unsigned char *p, const align_render_report *r)
{
	const uint64_t v[12] = {r->rounds, r->messages, r->sent[0], r->sent[1], r->tile[0],
	                        r->tile[1], r->rays, r->samples, r->skipped, r->terminated,
	                        r->align_us, r->render_us};
	be32_put(p, r->index);
	be32_put(p + 4, r->flags);
	for (int i = 0; i < 12; i++)
		be64_put(p + 8 + 8 * i, v[i]);
}

void align_wire_rrecord_get(const unsigned char *p, align_render_report *r)
{
	uint64_t *v[12] = {&r->rounds, &r->messages, &r->sent[0], &r->sent[1], &r->tile[0],
	                   &r->tile[1], &r->rays, &r->samples, &r->skipped, &r->terminated,
	                   &r->align_us, &r->render_us};
	r->index = be32_get(p);
	r->flags = be32_get(p + 4);
	for (int i = 0; i < 12; i++)
		*v[i] = be64_get(p + 8 + 8 * i);
}

void align_wire_tf_put(unsigned char *p, const align_tf *tf)
{
	size_t n = align_tf_points(tf);
	for (size_t i = 0; i < n; i++, p += ALIGN_WIRE_TF_POINT) {
		double v = 0;
		float c[4] = {0, 0, 0, 0};
		align_tf_point(tf, i, &v, c);
		bed_put(p, v);
		align_wire_floats_put(p + 8, c, 4);
	}
}

int align_wire_tf_get(const align_msg *m, align_tf **out, align_error *err)
{
	if (!m || !out || m->type != ALIGN_MSG_RENDER || !m->u.render.points || !m->u.render.tf)
		return align__fail(err, ALIGN_EINVAL, "not a RENDER message with settings");
	size_t n = m->u.render.points;
	double *v = malloc(n * sizeof *v);
	float(*c)[4] = malloc(n * sizeof *c);
	int rc;
	if (!v || !c) {
		rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
	} else {
		const unsigned char *p = m->u.render.tf;
		for (size_t i = 0; i < n; i++, p += ALIGN_WIRE_TF_POINT) {
			v[i] = bed_get(p);
			align_wire_floats_get(p + 8, c[i], 4);
		}
		rc = align_tf_from_points(out, n, v, (const float(*)[4])c, err);
	}
	free(v);
	free(c);
	return rc;
}

int align_wire_tile_size(size_t nruns, size_t ncols, size_t nv, size_t *len)
{
	size_t a, b;
	if (!len || align__mul(ncols, nv, &a) || align__mul(a, 16, &a) ||
	    align__mul(nruns, 8, &b) || a > ALIGN_WIRE_MAX || b > ALIGN_WIRE_MAX ||
	    a + b + ALIGN_WIRE_RREC > ALIGN_WIRE_MAX - 20)
		return ALIGN_EOVERFLOW;
	*len = ALIGN_WIRE_RREC + b + a;
	return 0;
}

void align_wire_tile_pack(unsigned char *bulk, const align_render_report *r, const uint32_t *runs,
                          size_t nruns, const float *cols, size_t ncols, size_t nv)
{
	align_wire_rrecord_put(bulk, r);
	unsigned char *p = bulk + ALIGN_WIRE_RREC;
	for (size_t j = 0; j < 2 * nruns; j++, p += 4)
		be32_put(p, runs[j]);
	align_wire_floats_put(p, cols, ncols * nv * 4);
}

int align_wire_tile_unpack(const align_msg *m, const uint32_t *want, size_t want_nruns,
                           align_render_report *r, align_base *b)
{
	if (!m || !b || m->type != ALIGN_MSG_TILE || (want_nruns && !want))
		return ALIGN_EINVAL;
	if (m->u.tile.nu != b->g.nu || m->u.tile.nv != b->g.nv)
		return ALIGN_EMISMATCH;
	const unsigned char *runs = m->u.tile.bulk + ALIGN_WIRE_RREC;
	if (want) {
		if (want_nruns != m->u.tile.nruns)
			return ALIGN_EPROTO;
		for (size_t j = 0; j < 2 * want_nruns; j++)
			if (be32_get(runs + 4 * j) != want[j])
				return ALIGN_EPROTO;
	}
	if (r)
		align_wire_rrecord_get(m->u.tile.bulk, r);
	const unsigned char *col = runs + 8 * (size_t)m->u.tile.nruns;
	size_t nv = b->g.nv;
	for (uint32_t j = 0; j < m->u.tile.nruns; j++) {
		uint32_t a = be32_get(runs + 8 * j), c = be32_get(runs + 8 * j + 4);
		align_wire_floats_get(col, b->rgba + 4 * (size_t)a * nv, (size_t)c * nv * 4);
		col += (size_t)c * nv * 16;
	}
	return 0;
}

/* ------------------------------------------------------------------------
 * Payloads
 */

/* The cut in the settings (version 5), at CUT_AT past the view: crop,
 * nclips, clip_view (u32 each), the box (6 doubles), the depth, then
 * ALIGN_MAX_CLIPS planes of 4 doubles; what is not in use is zero. */
#define CUT_AT 284
#define CUT_BYTES (12 + 8 * (6 + 1 + 4 * ALIGN_MAX_CLIPS))

static void cut_put(unsigned char *p, const align_render_opts *o)
{
	be32_put(p, (uint32_t)o->crop);
	be32_put(p + 4, o->nclips);
	be32_put(p + 8, (uint32_t)o->clip_view);
	for (int i = 0; i < 6; i++)
		bed_put(p + 12 + 8 * i, o->crop ? o->crop_box[i] : 0);
	bed_put(p + 60, o->clip_view ? o->clip_depth : 0);
	for (unsigned i = 0; i < ALIGN_MAX_CLIPS; i++)
		for (int k = 0; k < 4; k++)
			bed_put(p + 68 + 32 * i + 8 * k, i < o->nclips ? o->clip[i][k] : 0);
}

/* Whether an unused field holds anything but +0 (a -0 would not encode
 * back to the same bytes). */
static int nonzero(double v)
{
	return v != 0 || signbit(v);
}

/* 0, or what is wrong (align_render_pad checks the numbers in use). */
static const char *cut_get(const unsigned char *p, align_render_opts *o)
{
	uint32_t crop = be32_get(p), n = be32_get(p + 4), view = be32_get(p + 8);
	if (crop > 1 || view > 1 || n > ALIGN_MAX_CLIPS)
		return "invalid cut";
	o->crop = (int)crop, o->nclips = n, o->clip_view = (int)view;
	int unused = 0;
	for (int i = 0; i < 6; i++) {
		o->crop_box[i] = bed_get(p + 12 + 8 * i);
		unused |= !crop && nonzero(o->crop_box[i]);
	}
	o->clip_depth = bed_get(p + 60);
	unused |= !view && nonzero(o->clip_depth);
	for (unsigned i = 0; i < ALIGN_MAX_CLIPS; i++)
		for (int k = 0; k < 4; k++) {
			o->clip[i][k] = bed_get(p + 68 + 32 * i + 8 * k);
			unused |= i >= n && nonzero(o->clip[i][k]);
		}
	return unused ? "a cut not in use is not zero" : NULL;
}

_Static_assert(ALIGN_WIRE_RENDER_SETTINGS == ALIGN_WIRE_RENDER_VIEW + CUT_AT + CUT_BYTES,
               "the settings end with the cut");
int align__wire_render_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                             const void **bulk, size_t *blen)
{
	switch (m->type) {
	case ALIGN_MSG_RENDER: {
		be32_put(f, m->u.render.op);
		be32_put(f + 4, m->u.render.origin);
		be32_put(f + 8, m->u.render.flags);
		bed_put(f + 12, m->u.render.view.yaw);
		bed_put(f + 20, m->u.render.view.pitch);
		bed_put(f + 28, m->u.render.view.roll);
		be64_put(f + 36, m->u.render.volume);
		*flen = ALIGN_WIRE_RENDER_VIEW;
		if (m->u.render.op == ALIGN_RENDER_VIEW)
			return 0;
		const align_render_opts *o = &m->u.render.opts;
		unsigned char *p = f + ALIGN_WIRE_RENDER_VIEW;
		be32_put(p, m->u.render.w);
		be32_put(p + 4, m->u.render.h);
		bed_put(p + 8, m->u.render.zoom);
		const uint32_t u[6] = {(uint32_t)o->sampling, o->samples, (uint32_t)o->classify,
		                       (uint32_t)o->mode, (uint32_t)o->skip_empty, o->nlights};
		for (int i = 0; i < 6; i++)
			be32_put(p + 16 + 4 * i, u[i]);
		const double d[5] = {o->ert, o->ambient, o->diffuse, o->specular, o->shininess};
		for (int i = 0; i < 5; i++)
			bed_put(p + 40 + 8 * i, d[i]);
		for (int l = 0; l < ALIGN_MAX_LIGHTS; l++)
			for (int k = 0; k < 3; k++)
				bed_put(p + 80 + 24 * l + 8 * k, l < (int)o->nlights ? o->light[l][k] : 0);
		be32_put(p + 272, m->u.render.points);
		bed_put(p + 276, o->opacity_unit);
		cut_put(p + CUT_AT, o);
		*flen = ALIGN_WIRE_RENDER_SETTINGS;
		*bulk = m->u.render.tf;
		*blen = (size_t)m->u.render.points * ALIGN_WIRE_TF_POINT;
		return (*blen && !*bulk) || !m->u.render.points ? ALIGN_EINVAL : 0;
	}
	case ALIGN_MSG_TILE:
		be32_put(f, m->u.tile.origin);
		be32_put(f + 4, m->u.tile.node);
		be32_put(f + 8, m->u.tile.nu);
		be32_put(f + 12, m->u.tile.nv);
		be32_put(f + 16, m->u.tile.nruns);
		*flen = 20;
		*bulk = m->u.tile.bulk;
		*blen = m->u.tile.len;
		return !*bulk || *blen < ALIGN_WIRE_RREC ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_FRAME:
		be32_put(f, m->u.frame.w);
		be32_put(f + 4, m->u.frame.h);
		be32_put(f + 8, m->u.frame.stages);
		be32_put(f + 12, m->u.frame.count);
		be64_put(f + 16, m->u.frame.warp_us);
		*flen = 24;
		*bulk = m->u.frame.bulk;
		*blen = m->u.frame.len;
		return !*bulk ? ALIGN_EINVAL : 0;
	default:
		return ALIGN_EINVAL;
	}
}

static int bad(align_error *err, const align_wire_frame *f, const char *what)
{
	return align__fail(err, ALIGN_EFORMAT, "%s message: %s", align_msg_name(f->type), what);
}

static int decode_render(const align_wire_frame *f, align_msg *m, align_error *err)
{
	const unsigned char *p = f->payload;
	if (f->len < ALIGN_WIRE_RENDER_VIEW)
		return bad(err, f, "shorter than its header");
	m->u.render.op = be32_get(p);
	m->u.render.origin = be32_get(p + 4);
	m->u.render.flags = be32_get(p + 8);
	align_view_angles *v = &m->u.render.view;
	v->yaw = bed_get(p + 12);
	v->pitch = bed_get(p + 20);
	v->roll = bed_get(p + 28);
	m->u.render.volume = be64_get(p + 36);
	if (m->u.render.op < ALIGN_RENDER_SETUP || m->u.render.op > ALIGN_RENDER_RING)
		return bad(err, f, "unknown operation");
	if (m->u.render.flags)
		return bad(err, f, "unknown flags");
	if (!isfinite(v->yaw) || !isfinite(v->pitch) || !isfinite(v->roll))
		return align__fail(err, ALIGN_EANGLE, "RENDER message: an angle is not finite");
	if (fabs(v->pitch) > 90)
		return align__fail(err, ALIGN_ERANGE, "RENDER message: pitch %g is beyond 90", v->pitch);
	if (m->u.render.op == ALIGN_RENDER_VIEW) {
		if (f->len != ALIGN_WIRE_RENDER_VIEW)
			return bad(err, f, "a view carries no settings");
		return 0;
	}
	if (f->len < ALIGN_WIRE_RENDER_SETTINGS)
		return bad(err, f, "shorter than its settings");
	p += ALIGN_WIRE_RENDER_VIEW;
	align_render_opts *o = &m->u.render.opts;
	m->u.render.w = be32_get(p);
	m->u.render.h = be32_get(p + 4);
	m->u.render.zoom = bed_get(p + 8);
	o->sampling = (int)be32_get(p + 16);
	o->samples = be32_get(p + 20);
	o->classify = (int)be32_get(p + 24);
	o->mode = (int)be32_get(p + 28);
	uint32_t skip = be32_get(p + 32);
	o->nlights = be32_get(p + 36);
	double *d[5] = {&o->ert, &o->ambient, &o->diffuse, &o->specular, &o->shininess};
	for (int i = 0; i < 5; i++)
		*d[i] = bed_get(p + 40 + 8 * i);
	for (int l = 0; l < ALIGN_MAX_LIGHTS; l++)
		for (int k = 0; k < 3; k++)
			o->light[l][k] = bed_get(p + 80 + 24 * l + 8 * k);
	m->u.render.points = be32_get(p + 272);
	o->opacity_unit = bed_get(p + 276);
	o->skip_empty = (int)skip;
	const char *why = cut_get(p + CUT_AT, o);
	if (why)
		return bad(err, f, why);
	if (skip > 1 || o->sampling < 0 || o->classify < 0 || o->mode < 0 ||
	    o->nlights > ALIGN_MAX_LIGHTS || align_render_pad(o) < 0)
		return bad(err, f, "invalid render options");
	for (unsigned l = o->nlights; l < ALIGN_MAX_LIGHTS; l++)
		for (int k = 0; k < 3; k++)
			if (nonzero(o->light[l][k]))
				return bad(err, f, "a light past the lights in use");
	if (m->u.render.w > ALIGN_FRAME_MAX_SIDE || m->u.render.h > ALIGN_FRAME_MAX_SIDE ||
	    (m->u.render.w == 0) != (m->u.render.h == 0))
		return bad(err, f, "frame size out of range");
	if (!isfinite(m->u.render.zoom) || !(m->u.render.zoom > 0))
		return bad(err, f, "zoom is not a positive number");
	size_t n = m->u.render.points;
	if (n == 0 || n > ALIGN_TF_MAX_POINTS ||
	    f->len - ALIGN_WIRE_RENDER_SETTINGS != n * ALIGN_WIRE_TF_POINT)
		return bad(err, f, "transfer-function points do not match its length");
	m->u.render.tf = f->payload + ALIGN_WIRE_RENDER_SETTINGS;
	return 0;
}

static int decode_tile(const align_wire_frame *f, align_msg *m, align_error *err)
{
	const unsigned char *p = f->payload;
	if (f->len < 20 + ALIGN_WIRE_RREC)
		return bad(err, f, "shorter than its header");
	m->u.tile.origin = be32_get(p);
	m->u.tile.node = be32_get(p + 4);
	m->u.tile.nu = be32_get(p + 8);
	m->u.tile.nv = be32_get(p + 12);
	m->u.tile.nruns = be32_get(p + 16);
	m->u.tile.bulk = p + 20;
	m->u.tile.len = f->len - 20;
	size_t nr = m->u.tile.nruns, nu = m->u.tile.nu, nv = m->u.tile.nv;
	if (nr > nu || nr > (m->u.tile.len - ALIGN_WIRE_RREC) / 8)
		return bad(err, f, "more runs than fit");
	const unsigned char *r = m->u.tile.bulk + ALIGN_WIRE_RREC;
	size_t next = 0, cols = 0;
	for (size_t j = 0; j < nr; j++) {
		size_t a = be32_get(r + 8 * j), c = be32_get(r + 8 * j + 4);
		if (c == 0 || a < next || a > nu || c > nu - a)
			return bad(err, f, "runs out of order or beyond the image");
		next = a + c;
		cols += c;
	}
	size_t want;
	if (align_wire_tile_size(nr, cols, nv, &want) || want != m->u.tile.len)
		return bad(err, f, "columns do not match its length");
	m->u.tile.ncols = cols;
	return 0;
}

static int decode_frame(const align_wire_frame *f, align_msg *m, align_error *err)
{
	const unsigned char *p = f->payload;
	if (f->len < 24)
		return bad(err, f, "shorter than its header");
	m->u.frame.w = be32_get(p);
	m->u.frame.h = be32_get(p + 4);
	m->u.frame.stages = be32_get(p + 8);
	m->u.frame.count = be32_get(p + 12);
	m->u.frame.warp_us = be64_get(p + 16);
	m->u.frame.bulk = p + 24;
	m->u.frame.len = f->len - 24;
	uint32_t w = m->u.frame.w, h = m->u.frame.h;
	if (!w || !h || w > ALIGN_FRAME_MAX_SIDE || h > ALIGN_FRAME_MAX_SIDE)
		return bad(err, f, "frame size out of range");
	if (m->u.frame.stages & ~(ALIGN_STAGE_ALIGN | ALIGN_STAGE_RENDER | ALIGN_STAGE_WARP))
		return bad(err, f, "unknown stages");
	/* w, h <= 2^15 and count < 2^32: no overflow in 64 bits. */
	uint64_t want = (uint64_t)m->u.frame.count * ALIGN_WIRE_RREC + (uint64_t)w * h * 16;
	if (want != m->u.frame.len)
		return bad(err, f, "records and pixels do not match its length");
	return 0;
}

int align__wire_render_decode(const align_wire_frame *f, align_msg *m, align_error *err)
{
	switch (f->type) {
	case ALIGN_MSG_RENDER: return decode_render(f, m, err);
	case ALIGN_MSG_TILE: return decode_tile(f, m, err);
	default: return decode_frame(f, m, err);
	}
}
