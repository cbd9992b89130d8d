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

/* ------------------------------------------------------------------------
 * The paper's comparison (Section 7, Figures 8-10): alignment against the
 * two classic approaches, on the same ring and the same slab partition.
 *
 * Setting: an N^3 volume (nx = ny = nz = n), `nodes` PUs on a ring, PU q
 * holding x-slices [q*n/nodes, (q+1)*n/nodes) in the initial state.  Costs
 * use align_stats, field by field with the same meaning:
 *   unit_shifts   planes (x-y planes of cells, all y at once) moved one slot
 *   long_shifts   planes moved at all
 *   max_shift     longest move of any plane, in slots
 *   ring_rounds   synchronous exchanges: the paper's global shift operation
 *                 (every PU sends to its neighbour(s) at once)
 *   messages      non-empty messages over all links
 *   voxels_moved  voxel-hops: a voxel crossing k PU links counts k times
 *   bytes_moved, link_bytes (busiest directed link), voxels_local (moves
 *                 inside a PU's memory)
 *
 * ALIGN_ALGO_ALIGN   incremental alignment, from from_deg to to_deg: an
 *                    align_plan on a real layout (slab, 1-byte voxels, pad 0)
 *                    counted by align_plan_count(); the library's own numbers.
 * ALIGN_ALGO_SHEAR3  three-pass shear (Hanrahan 1990), one frame at to_deg
 *                    from the initial state (it is not incremental: from_deg
 *                    is only checked).  The rotation is split as z-shear,
 *                    x-shear, z-shear, the order in which only the middle pass
 *                    crosses PUs, as the paper says of [15].  Row z of the
 *                    intermediate volume moves s(z) = round(-sin(t)(z - c))
 *                    slots in x: counted exactly like one of our planes moved
 *                    s(z) slots, over the columns that hold data (the
 *                    intermediate is a parallelogram N wide, taller than N).
 *                    Nothing is clipped; positions past the ring wrap round
 *                    it.  Linear interpolation needs one more neighbour
 *                    column per fractionally shifted row; that pad is not
 *                    counted, so the shear's counts are a lower bound.  The
 *                    two z-passes are local: 2*n^3 in voxels_local.
 * ALIGN_ALGO_LINE    line drawing (Schroeder and Stoll 1992), one frame at
 *                    to_deg: the volume stays in place and each ray's partial
 *                    result (one RGBA accumulator, counted as 1 voxel, 16 in
 *                    bytes_moved) travels with the ray.  Rays share one
 *                    pattern, so at each plane where it steps all rays move
 *                    one slot at once: one ring round, one unit shift of the
 *                    plane of rays, and a message on every link but the
 *                    ring's wrap link (a ray leaving one side ends there, the
 *                    ray entering the other side starts empty).
 * The baselines are modelled in the paper's range: to_deg (mod 360) in
 * [-45, 45], else ALIGN_ERANGE.
 */
enum { ALIGN_ALGO_ALIGN = 0, ALIGN_ALGO_SHEAR3 = 1, ALIGN_ALGO_LINE = 2 };
#define ALIGN_ALGO_COUNT 3
/* Bytes of one ray accumulator in the line-drawing model (RGBA float). */
#define ALIGN_MODEL_RAY_BYTES 16

/*
 * Cost of one frame (or, for ALIGN_ALGO_ALIGN, one incremental step) of
 * algorithm algo for an n^3 volume on `nodes` PUs; *out is overwritten.
 * Errors: ALIGN_EINVAL (NULL out, unknown algo), ALIGN_EDIMS (n = 0 or
 * n > 4096), ALIGN_ENODES (nodes 0 or > n), ALIGN_EANGLE (non-finite
 * angle), ALIGN_ERANGE (baseline outside [-45, 45]), ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_model_step(int algo, size_t n, unsigned nodes,
                                  double from_deg, double to_deg,
                                  align_stats *out);

/* Static short name of an algorithm ("align", "shear3", "line"), or NULL. */
ALIGN_EXTERN const char *align_model_algo_name(int algo);

/* ------------------------------------------------------------------------
 * Non-destructiveness, shown (paper, Sections 2 and 8)
 */

/*
 * The deterministic smooth test volume: n^3 floats (x fastest), a sum of
 * six Gaussian blobs centred within 0.22 n of the volume's y axis, widths
 * 0.03 n to 0.07 n (below 1e-3 past radius 0.5 n, so rotations about y clip
 * almost nothing), peak about 1.  v is the caller's, n*n*n floats.
 * ALIGN_EINVAL for NULL or n = 0.
 */
ALIGN_EXTERN int align_model_test_volume(float *v, size_t n);

/*
 * Rotate every x-z slice of an n x ny x n float volume (x fastest) about
 * the slice centre, the classic resampling way: dst(p) = src(R p) with R the
 * yaw rotation (R z = ray direction, so rays of yaw deg become +z).  Whole
 * quarter turns are exact index permutations; the remainder, in [-45, 45],
 * is three shears (z, x, z; Paeth's tan/sin/tan), each a linear
 * interpolation along its axis, samples from outside the slice being 0.  A
 * shear by exactly 0 copies, so multiples of 90 degrees are exact.
 * src and dst (n*ny*n floats each) must not overlap.  Errors: ALIGN_EINVAL
 * (NULL, n or ny 0), ALIGN_EANGLE, ALIGN_EOVERFLOW, ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_model_rotate3(const float *src, float *dst, size_t n,
                                     size_t ny, double deg);

/*
 * Rotate the test volume (align_model_test_volume(n)) `steps` times by
 * step_deg, both ways, and after step i (1-based) store in [i-1]:
 *   rmse_shear: RMS difference over the n^3 voxels between the volume
 *               rotated incrementally by align_model_rotate3() and the
 *               original rotated once by i*step_deg;
 *   rmse_align: RMS difference, cell by cell over every PU's owned cells,
 *               between an align_dvol (f32, slab on `nodes` PUs) aligned
 *               incrementally by step_deg and a fresh one aligned directly
 *               from the initial state to i*step_deg.
 * Either array may be NULL to skip that half; each has `steps` entries.
 * Errors: ALIGN_EINVAL (both NULL, steps 0 or > 100000), ALIGN_EDIMS (n < 2
 * or n > 256), ALIGN_ENODES, ALIGN_EANGLE, ALIGN_ERANGE (|step| > 45: one
 * step must be one three-shear rotation), ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_model_nondestructive(size_t n, unsigned nodes,
                                            double step_deg, size_t steps,
                                            double *rmse_shear,
                                            double *rmse_align);

#endif
