/*
 * Internals shared between libalign's files: align__ names, never
 * installed.  One header per concept; this one includes them all.
 */
#ifndef ALIGN_INTERNAL_H
#define ALIGN_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "align.h"
#include "core_int.h"    /* align__fail, align__mul, ALIGN__PRINTF */
#include "shear_int.h"   /* patterns, plans, layouts, slabs */
#include "volume_int.h"  /* volumes, voxel types, orientation */
#include "rawio_int.h"   /* files, byte sources, gzip, raw data */
#include "parse_int.h"   /* numbers in text, in any locale */
#include "frame_int.h"   /* frame checks */
#include "renderer_int.h" /* what the renderer shares */

#endif
