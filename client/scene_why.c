/* Which of a scene's settings a library error comes from (scene.h). */
#include <math.h>
#include <stdio.h>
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
