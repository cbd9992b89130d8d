/* Frames between frame.c and exr.c.  align__ names, never installed. */
#ifndef ALIGN_FRAME_INT_H
#define ALIGN_FRAME_INT_H

#include "core_int.h"

/* ---- frames (lib/frame.c), shared with lib/exr.c */

/*
 * Check that f is a usable frame whose every value v has |v| <= limit
 * (HUGE_VALF: finite only; NaN always fails).  0, ALIGN_EINVAL,
 * ALIGN_EDIMS, or ALIGN_ERANGE naming the first bad pixel and channel.
 */
int align__frame_check(const align_frame *f, float limit, align_error *err);

/*
 * Half floats (IEEE 754 binary16), the one rounding of float to half for
 * every half a frame becomes: --half EXR files (lib/exr.c) and frames sent
 * as halves (lib/proto).  half_from_float rounds to nearest, ties to even
 * (as OpenEXR's own conversion does), overflows to infinity, keeps NaN a
 * NaN; half_to_float is exact.
 */
uint16_t align__half_from_float(float v);
float align__half_to_float(unsigned h);

#endif
