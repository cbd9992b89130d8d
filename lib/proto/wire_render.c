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

static const align__fields *rrecord_fields(align__fields *l, align_render_report *r)
{
	l->n = 0;
	FIELD(l, r->index);
	FIELD(l, r->flags);
	FIELD(l, r->rounds);
	FIELD(l, r->messages);
	FIELDS(l, r->sent, 2);
	FIELDS(l, r->tile, 2);
	FIELD(l, r->rays);
	FIELD(l, r->samples);
	FIELD(l, r->skipped);
	FIELD(l, r->terminated);
	FIELD(l, r->align_us);
	FIELD(l, r->render_us);
	return l;
}

void align_wire_rrecord_put(unsigned char *p, const align_render_report *r)
{
	align_render_report c = *r;
	align__fields l;
	align__fields_put(p, rrecord_fields(&l, &c));
}

void align_wire_rrecord_get(const unsigned char *p, align_render_report *r)
{
	align__fields l;
	align__fields_get(p, rrecord_fields(&l, r));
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

size_t align_wire_px_bytes(unsigned px)
{
	static const unsigned char bytes[] = {16, 8, 4, 3};
	return px <= ALIGN_WIRE_PX_MAX ? bytes[px] : 0;
}

/* The largest finite half. */
#define HALF_MAX 65504.0f

int align_wire_px_put(unsigned char *p, const align_frame *f, unsigned px,
                      const float background[3], align_error *err)
{
	if (!p || !f || !f->rgba || px > ALIGN_WIRE_PX_MAX)
		return align__fail(err, ALIGN_EINVAL, "no frame, no buffer or no such format");
	size_t n = f->w * f->h * 4;
	int rc = 0;
	switch (px) {
	case ALIGN_WIRE_PX_FLOAT:
		align_wire_floats_put(p, f->rgba, n);
		break;
	case ALIGN_WIRE_PX_HALF:
		/* What align_frame_write_exr() refuses to make a half of
		 * (!(|v| <= max) is true for NaN too). */
		for (size_t i = 0; i < n; i++) {
			if (!(fabsf(f->rgba[i]) <= HALF_MAX))
				return align__fail(err, ALIGN_ERANGE, "pixel %zu is beyond the largest half",
				                   i / 4);
			be16_put(p + 2 * i, align__half_from_float(f->rgba[i]));
		}
		break;
	default:
		rc = align_frame_srgb8(f, px == ALIGN_WIRE_PX_SRGB8A ? 4 : 3,
		                       px == ALIGN_WIRE_PX_SRGB8 ? background : NULL, p, err);
		break;
	}
	return rc ? ALIGN_ERANGE : 0;
}

const unsigned char *align_wire_frame_px(const align_msg *m)
{
	return m->u.frame.bulk + (size_t)m->u.frame.count * ALIGN_WIRE_RREC;
}

int align_wire_px_get(const align_msg *m, align_frame *f)
{
	if (!m || !f || m->type != ALIGN_MSG_FRAME || f->w != m->u.frame.w ||
	    f->h != m->u.frame.h || m->u.frame.pixels > ALIGN_WIRE_PX_HALF)
		return ALIGN_EINVAL;
	const unsigned char *p = align_wire_frame_px(m);
	size_t n = f->w * f->h * 4;
	if (m->u.frame.pixels == ALIGN_WIRE_PX_FLOAT)
		align_wire_floats_get(p, f->rgba, n);
	else
		for (size_t i = 0; i < n; i++)
			f->rgba[i] = align__half_to_float(be16_get(p + 2 * i));
	return 0;
}

/* ------------------------------------------------------------------------
 * Payloads
 */

/* The cut in the settings (version 5), at CUT_AT past the view: crop,
 * nclips, clip_view (u32 each), the box (6 doubles), the depth, then
 * ALIGN_MAX_CLIPS planes of 4 doubles; what is not in use is zero. */
/* RENDER's fields: the view, then (settings) what a SETUP or RING adds. */
static void view_fields(align__fields *l, align_msg *m)
{
	FIELD(l, m->u.render.op);
	FIELD(l, m->u.render.origin);
	FIELD(l, m->u.render.flags);
	FIELD(l, m->u.render.view.yaw);
	FIELD(l, m->u.render.view.pitch);
	FIELD(l, m->u.render.view.roll);
	FIELD(l, m->u.render.volume);
}

static void settings_fields(align__fields *l, align_msg *m)
{
	align_render_opts *o = &m->u.render.opts;
	FIELD(l, m->u.render.w);
	FIELD(l, m->u.render.h);
	FIELD(l, m->u.render.zoom);
	FIELD(l, o->sampling);
	FIELD(l, o->samples);
	FIELD(l, o->classify);
	FIELD(l, o->mode);
	FIELD(l, o->skip_empty);
	FIELD(l, o->nlights);
	FIELD(l, o->ert);
	FIELD(l, o->ambient);
	FIELD(l, o->diffuse);
	FIELD(l, o->specular);
	FIELD(l, o->shininess);
	for (int i = 0; i < ALIGN_MAX_LIGHTS; i++)
		FIELDS(l, o->light[i], 3);
	FIELD(l, m->u.render.points);
	FIELD(l, o->opacity_unit);
	/* The cut. */
	FIELD(l, o->crop);
	FIELD(l, o->nclips);
	FIELD(l, o->clip_view);
	FIELDS(l, o->crop_box, 6);
	FIELD(l, o->clip_depth);
	for (int i = 0; i < ALIGN_MAX_CLIPS; i++)
		FIELDS(l, o->clip[i], 4);
	/* Version 6: the column stride, and the frame's pixels. */
	FIELD(l, o->stride);
	FIELD(l, m->u.render.pixels);
	FIELDS(l, m->u.render.background, 3);
}

static void tile_fields(align__fields *l, align_msg *m)
{
	FIELD(l, m->u.tile.origin);
	FIELD(l, m->u.tile.node);
	FIELD(l, m->u.tile.nu);
	FIELD(l, m->u.tile.nv);
	FIELD(l, m->u.tile.nruns);
}

static void frame_fields(align__fields *l, align_msg *m)
{
	FIELD(l, m->u.frame.w);
	FIELD(l, m->u.frame.h);
	FIELD(l, m->u.frame.stages);
	FIELD(l, m->u.frame.count);
	FIELD(l, m->u.frame.warp_us);
	FIELD(l, m->u.frame.pixels);
}

/* Whether an unused field holds anything but +0 (a -0 would not encode
 * back to the same bytes). */
static int nonzero(double v)
{
	return v != 0 || signbit(v);
}

/* Settings not in use travel as zeros, and are refused as anything else:
 * the crop box without crop, the depth without clip_view, planes past
 * nclips (the cut), and lights past nlights.  zero: set them so; else
 * whether any is not. */
static int unused(double *v, size_t n, int zero)
{
	int any = 0;
	for (size_t i = 0; i < n; i++)
		if ((any |= nonzero(v[i]), zero))
			v[i] = 0;
	return any;
}

static int unused_cut(align_render_opts *o, int zero)
{
	unsigned nc = o->nclips < ALIGN_MAX_CLIPS ? o->nclips : ALIGN_MAX_CLIPS;
	/* Each one runs, to zero its fields: no short circuit. */
	int box = !o->crop && unused(o->crop_box, 6, zero);
	int depth = !o->clip_view && unused(&o->clip_depth, 1, zero);
	int planes = unused(o->clip[nc], 4 * (ALIGN_MAX_CLIPS - nc), zero);
	return box | depth | planes;
}

static int unused_lights(align_render_opts *o, int zero)
{
	unsigned nl = o->nlights < ALIGN_MAX_LIGHTS ? o->nlights : ALIGN_MAX_LIGHTS;
	return unused(o->light[nl], 3 * (ALIGN_MAX_LIGHTS - nl), zero);
}

int align__wire_render_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                             const void **bulk, size_t *blen)
{
	align_msg c = *m;
	align__fields l = {.n = 0};
	switch (m->type) {
	case ALIGN_MSG_RENDER:
		view_fields(&l, &c);
		if (m->u.render.op != ALIGN_RENDER_VIEW) {
			unused_cut(&c.u.render.opts, 1);
			unused_lights(&c.u.render.opts, 1);
			if (c.u.render.pixels != ALIGN_WIRE_PX_SRGB8)
				unused(c.u.render.background, 3, 1);
			settings_fields(&l, &c);
			*bulk = m->u.render.tf;
			*blen = (size_t)m->u.render.points * ALIGN_WIRE_TF_POINT;
		}
		*flen = align__fields_put(f, &l);
		return m->u.render.op != ALIGN_RENDER_VIEW && ((*blen && !*bulk) || !m->u.render.points)
		       ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_TILE:
		tile_fields(&l, &c);
		*flen = align__fields_put(f, &l);
		*bulk = m->u.tile.bulk;
		*blen = m->u.tile.len;
		return !*bulk || *blen < ALIGN_WIRE_RREC ? ALIGN_EINVAL : 0;
	case ALIGN_MSG_FRAME:
		frame_fields(&l, &c);
		*flen = align__fields_put(f, &l);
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

_Static_assert(ALIGN_WIRE_RENDER_VIEW == 44 && ALIGN_WIRE_RENDER_SETTINGS ==
               44 + 284 + 12 + 8 * (6 + 1 + 4 * ALIGN_MAX_CLIPS) + 4 + 4 + 3 * 8,
               "RENDER's fields take what wire.h says");

static int decode_render(const align_wire_frame *f, align_msg *m, align_error *err)
{
	align__fields l = {.n = 0};
	view_fields(&l, m);
	if (f->len < ALIGN_WIRE_RENDER_VIEW)
		return bad(err, f, "shorter than its header");
	align__fields_get(f->payload, &l);
	align_view_angles *v = &m->u.render.view;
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
	align_render_opts *o = &m->u.render.opts;
	l.n = 0;
	settings_fields(&l, m);
	align__fields_get(f->payload + ALIGN_WIRE_RENDER_VIEW, &l);
	if ((uint32_t)o->crop > 1 || (uint32_t)o->clip_view > 1 || o->nclips > ALIGN_MAX_CLIPS)
		return bad(err, f, "invalid cut");
	if (unused_cut(o, 0)) /* align_render_pad checks the numbers in use */
		return bad(err, f, "a cut not in use is not zero");
	if ((uint32_t)o->skip_empty > 1 || o->sampling < 0 || o->classify < 0 || o->mode < 0 ||
	    o->nlights > ALIGN_MAX_LIGHTS || align_render_pad(o) < 0)
		return bad(err, f, "invalid render options");
	if (unused_lights(o, 0))
		return bad(err, f, "a light past the lights in use");
	if (m->u.render.w > ALIGN_FRAME_MAX_SIDE || m->u.render.h > ALIGN_FRAME_MAX_SIDE ||
	    (m->u.render.w == 0) != (m->u.render.h == 0))
		return bad(err, f, "frame size out of range");
	if (!isfinite(m->u.render.zoom) || !(m->u.render.zoom > 0))
		return bad(err, f, "zoom is not a positive number");
	double *bg = m->u.render.background;
	if (m->u.render.pixels > ALIGN_WIRE_PX_MAX)
		return bad(err, f, "unknown pixel format");
	if (m->u.render.pixels != ALIGN_WIRE_PX_SRGB8 ? unused(bg, 3, 0)
	    : !(bg[0] >= 0 && bg[0] <= 1 && bg[1] >= 0 && bg[1] <= 1 && bg[2] >= 0 && bg[2] <= 1))
		return bad(err, f, "background out of [0, 1], or not zero where not in use");
	size_t n = m->u.render.points;
	if (n == 0 || n > ALIGN_TF_MAX_POINTS ||
	    f->len - ALIGN_WIRE_RENDER_SETTINGS != n * ALIGN_WIRE_TF_POINT)
		return bad(err, f, "transfer-function points do not match its length");
	m->u.render.tf = f->payload + ALIGN_WIRE_RENDER_SETTINGS;
	return 0;
}

static int decode_tile(const align_wire_frame *f, align_msg *m, align_error *err)
{
	align__fields l = {.n = 0};
	tile_fields(&l, m);
	size_t fixed = align__fields_len(&l);
	if (f->len < fixed + ALIGN_WIRE_RREC)
		return bad(err, f, "shorter than its header");
	m->u.tile.bulk = f->payload + align__fields_get(f->payload, &l);
	m->u.tile.len = f->len - fixed;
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
	align__fields l = {.n = 0};
	frame_fields(&l, m);
	size_t fixed = align__fields_len(&l);
	if (f->len < fixed)
		return bad(err, f, "shorter than its header");
	m->u.frame.bulk = f->payload + align__fields_get(f->payload, &l);
	m->u.frame.len = f->len - fixed;
	uint32_t w = m->u.frame.w, h = m->u.frame.h;
	if (!w || !h || w > ALIGN_FRAME_MAX_SIDE || h > ALIGN_FRAME_MAX_SIDE)
		return bad(err, f, "frame size out of range");
	if (m->u.frame.stages & ~(ALIGN_STAGE_ALIGN | ALIGN_STAGE_RENDER | ALIGN_STAGE_WARP))
		return bad(err, f, "unknown stages");
	if (m->u.frame.pixels > ALIGN_WIRE_PX_MAX)
		return bad(err, f, "unknown pixel format");
	/* w, h <= 2^15 and count < 2^32: no overflow in 64 bits. */
	uint64_t want = (uint64_t)m->u.frame.count * ALIGN_WIRE_RREC +
	                (uint64_t)w * h * align_wire_px_bytes(m->u.frame.pixels);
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
