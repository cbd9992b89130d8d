/* Internals of the communication model (model*.c): align__ names only. */
#ifndef ALIGN_MODEL_INT_H
#define ALIGN_MODEL_INT_H

#include <math.h>
#include "internal.h"

#ifndef M_PI /* not in strict C11 without _DEFAULT_SOURCE */
#define M_PI 3.14159265358979323846
#endif

/* Largest n the comparison models accept: hop counts stay below 2^50. */
#define ALIGN__MODEL_MAX_N 4096

/* One frame of each baseline at deg (already checked: finite, n, nodes). */
int align__model_shear(size_t n, unsigned nodes, double deg, align_stats *out);
int align__model_line(size_t n, unsigned nodes, double deg, align_stats *out);

/* Nearest integer, halves up: the rounding of align_pattern(). */
static inline long align__rnd(double v)
{
	return (long)floor(v + 0.5);
}

/* First slot of PU q's slab, as align_layout_create() splits it. */
static inline size_t align__slab_lo(size_t n, unsigned nodes, unsigned q)
{
	return (size_t)((uint64_t)q * n / nodes);
}

#endif
