/* The alignment machinery between its files: patterns, plans, layouts,
 * slabs and their accounting.  align__ names, never installed. */
#ifndef ALIGN_SHEAR_INT_H
#define ALIGN_SHEAR_INT_H

#include <stddef.h>
#include <stdint.h>
#include "core_int.h"

/* pattern.c: frames of the four sectors. */
size_t align__side_max(void);
size_t align__plane_extent(int sector, size_t nx, size_t nz);
size_t align__intercept(int sector, size_t i, size_t n, size_t nx, size_t nz);
int align__sigma(int sector);

/* plan.c: state j of a plan (sector returned, pattern out), volume extents. */
int align__plan_state(const align_plan *p, size_t j, const int32_t **pattern);
void align__plan_dims(const align_plan *p, size_t *nx, size_t *nz);
/* The yaw a plan ends at, and whether in the x-major frame (ALIGN_TO_ALT). */
void align__plan_end(const align_plan *p, double *yaw, int *alt);

/* layout.c: the groups of consecutive slots PU q holds, and where each starts
 * (mod n).  Group g's column c holds slot start + c. */
void align__layout_groups(const align_layout *l, unsigned q, size_t *groups,
                          size_t *len);
size_t align__layout_group_start(const align_layout *l, unsigned q, size_t g);

/* slab.c: cells moved inside a PU per plane unit shift; columns held. */
size_t align__slab_local_cells(const align_slab *s);
size_t align__slab_columns(const align_slab *s);
/* slab.c: round r of step st on a ring of one, whose messages are its own
 * cells: align_slab_round_pack() and _apply() without the buffers. */
int align__slab_round_self(align_slab *s, const align_plan *p, size_t st, unsigned r);

/* account.c: planes of d still moving toward dir in round r. */
size_t align__moving(const int32_t *d, size_t n, unsigned r, int dir);

/* slab.c, for slab files: the cells as one block; whether a shift step is
 * under way; replacing every cell and resetting to the initial state. */
const unsigned char *align__slab_data(const align_slab *s, size_t *len);
int align__slab_busy(const align_slab *s);
int align__slab_set_data(align_slab *s, const unsigned char *data, size_t len);

#endif
