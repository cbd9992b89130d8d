/* A FRAME's render records as one frame's stats (wire_stats.h). */
#include <string.h>
#include "wire_stats.h"

void align_wire_frame_stats(const align_msg *m, align_frame_stats *st)
{
	memset(st, 0, sizeof *st);
	st->aligned = (m->u.frame.stages & ALIGN_STAGE_ALIGN) != 0;
	st->rendered = (m->u.frame.stages & ALIGN_STAGE_RENDER) != 0;
	st->warped = (m->u.frame.stages & ALIGN_STAGE_WARP) != 0;
	st->warp_s = (double)m->u.frame.warp_us * 1e-6;
	for (uint32_t j = 0; j < m->u.frame.count; j++) {
		align_render_report r;
		align_wire_rrecord_get(m->u.frame.bulk + (size_t)j * ALIGN_WIRE_RREC, &r);
		st->shift.bytes_moved += r.sent[0] + r.sent[1];
		st->shift.messages += r.messages;
		if (r.rounds > st->shift.ring_rounds)
			st->shift.ring_rounds = r.rounds;
		st->render.rays += r.rays;
		st->render.samples += r.samples;
		st->render.skipped += r.skipped;
		st->render.terminated += r.terminated;
		if (r.align_us * 1e-6 > st->align_s)
			st->align_s = (double)r.align_us * 1e-6;
		if (r.render_us * 1e-6 > st->render_s)
			st->render_s = (double)r.render_us * 1e-6;
	}
	if (!st->aligned)
		st->align_s = 0;
}
