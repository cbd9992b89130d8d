/*
 * libalign communication model: what rotations cost on a ring, counted in
 * shift operations and voxels, independent of any machine's speed.
 * Part of <align.h>; include that, not this file.
 */
#ifndef ALIGN_MODEL_H
#define ALIGN_MODEL_H

/*
 * Cost of rotating an N^3 cube incrementally from `start` to `end` degrees in
 * steps of `step` (angles start, start+step, ... up to end, never past it),
 * every plan counted with align_plan_count().  Averages are per angle
 * visited, the start included, as the paper's Table 1 averages them: over
 * 0, 1, ..., 45 for 1-degree steps (46 angles) but over 0, 10, 20, 30, 40
 * for 10-degree steps (5 angles).  total holds the sums over all steps;
 * total.max_shift is the longest shift of any step.
 * Errors: ALIGN_EINVAL (n = 0, step <= 0, end < start, more than 10^6
 * angles), ALIGN_EANGLE (non-finite angles), ALIGN_ENOMEM.
 */
typedef struct align_rotation_cost {
	size_t angles;      /* angles visited, the start included */
	double unit_shifts; /* averages per angle visited */
	double long_shifts;
	double ring_rounds;
	align_stats total;
} align_rotation_cost;

ALIGN_EXTERN int align_model_rotation(size_t n, double start, double end,
                                      double step, align_rotation_cost *out);

#endif
