/*
 * What a FRAME message says its frame cost, as align_renderer_frame()
 * says it (align_frame_stats): for render --ring and libalign_mpi alike.
 */
#ifndef ALIGN_WIRE_STATS_H
#define ALIGN_WIRE_STATS_H

#include "wire.h"

/* From FRAME m: shifts and samples summed over its nodes, the align and
 * render times of the slowest node, the entry's warp time. */
ALIGN_EXTERN void align_wire_frame_stats(const align_msg *m, align_frame_stats *st);

#endif
