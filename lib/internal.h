/* Internals shared between libalign's files: align__ names, never installed. */
#ifndef ALIGN_INTERNAL_H
#define ALIGN_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include "align.h"

#if defined(__GNUC__)
#define ALIGN__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ALIGN__PRINTF(a, b)
/* pattern.c: frames of the four sectors. */
size_t align__side_max(void);
size_t align__plane_extent(int sector, size_t nx, size_t nz);
size_t align__intercept(int sector, size_t i, size_t n, size_t nx, size_t nz);
int align__sigma(int sector);

/* plan.c: state j of a plan (sector returned, pattern out), volume extents. */
int align__plan_state(const align_plan *p, size_t j, const int32_t **pattern);
void align__plan_dims(const align_plan *p, size_t *nx, size_t *nz);

/* layout.c: the groups of consecutive slots PU q holds, and where each starts
 * (mod n).  Group g's column c holds slot start + c. */
void align__layout_groups(const align_layout *l, unsigned q, size_t *groups,
                          size_t *len);
size_t align__layout_group_start(const align_layout *l, unsigned q, size_t g);

/* slab.c: cells moved inside a PU per plane unit shift; columns held. */
size_t align__slab_local_cells(const align_slab *s);
size_t align__slab_columns(const align_slab *s);

/* account.c: planes of d still moving toward dir in round r. */
size_t align__moving(const int32_t *d, size_t n, unsigned r, int dir);

#endif

/* Fill *err (when not NULL) with code and a formatted message; return code. */
int align__fail(align_error *err, int code, const char *fmt, ...) ALIGN__PRINTF(3, 4);

/* a*b into *out; 0 or ALIGN_EOVERFLOW. */
static inline int align__mul(size_t a, size_t b, size_t *out)
{
	if (a != 0 && b > SIZE_MAX / a)
		return ALIGN_EOVERFLOW;
	*out = a * b;
	return 0;
}

/* pattern.c: frames of the four sectors. */
size_t align__side_max(void);
size_t align__plane_extent(int sector, size_t nx, size_t nz);
size_t align__intercept(int sector, size_t i, size_t n, size_t nx, size_t nz);
int align__sigma(int sector);

/* plan.c: state j of a plan (sector returned, pattern out), volume extents. */
int align__plan_state(const align_plan *p, size_t j, const int32_t **pattern);
void align__plan_dims(const align_plan *p, size_t *nx, size_t *nz);

/* layout.c: the groups of consecutive slots PU q holds, and where each starts
 * (mod n).  Group g's column c holds slot start + c. */
void align__layout_groups(const align_layout *l, unsigned q, size_t *groups,
                          size_t *len);
size_t align__layout_group_start(const align_layout *l, unsigned q, size_t g);

/* slab.c: cells moved inside a PU per plane unit shift; columns held. */
size_t align__slab_local_cells(const align_slab *s);
size_t align__slab_columns(const align_slab *s);

/* account.c: planes of d still moving toward dir in round r. */
size_t align__moving(const int32_t *d, size_t n, unsigned r, int dir);

#endif
