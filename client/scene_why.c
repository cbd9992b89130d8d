/* Which of a scene's settings a library error comes from, and what to do
 * about it (scene.h). */
#include <math.h>
#include <stdio.h>
#include "cli.h"
#include "scene.h"

const char *scene_frame_why(const scene *s, const align_volume *v, const align_view_angles *va,
                            int e, char *buf, size_t len)
{
	align_base_geom g;
	if (e != ALIGN_ERANGE || !v || fabs(va->pitch) > 90)
		return align_strerror(e);
	const align_render_opts *o = &s->opts;
	double dt = 0;
	if (align_base_geometry(v, va, &g) == ALIGN_ERANGE) {
		snprintf(buf, len, "the spacing %g,%g,%g makes a ray step longer than a double "
		         "holds (--spacing)", v->sx, v->sy, v->sz);
	} else if (o->mode == ALIGN_MODE_COMPOSITE &&
	           (dt = g.step / o->samples / o->opacity_unit, !(dt > 0) || !isfinite(dt))) {
		snprintf(buf, len, "a ray step of %g world units is %g opacity units, beyond what "
		         "a double holds: bring --opacity-unit (%g) nearer the spacing %g,%g,%g",
		         g.step, dt, o->opacity_unit, v->sx, v->sy, v->sz);
	} else {
		snprintf(buf, len, "--zoom %g at the spacing %g,%g,%g puts the frame's pixels beyond "
		         "the range of voxel coordinates", s->zoom, v->sx, v->sy, v->sz);
	}
	return buf;
}

int scene_default_size(const align_volume *v, size_t *w, size_t *h)
{
	int e = align_frame_default_size(v, w, h);
	if (e != ALIGN_EDIMS)
		return e ? cli_align_error(e, "frame size"), -1 : 0;
	double d = hypot(hypot((double)v->nx * v->sx, (double)v->ny * v->sy),
	                 (double)v->nz * v->sz);
	char lim[64];
	snprintf(lim, sizeof lim, "more than the limit of %zu pixels",
	         (size_t)ALIGN_FRAME_MAX_SIDE);
	cli_error("the default frame size, the volume's diagonal of %g world units at a pixel "
	          "each (spacing %g,%g,%g), is %s: give --size WxH (and --zoom to fit the "
	          "volume in it)", d, v->sx, v->sy, v->sz, d < 1 ? "under a pixel" : lim);
	return -1;
}
