/*
 * The line-drawing baseline (align/model.h, ALIGN_ALGO_LINE): Schroeder and
 * Stoll's rays marching through a volume that stays in its initial state.
 *
 * Counting rules.  Every (slot, y) holds one ray at every plane: a ray that
 * leaves the torus through one side ends there and the ray entering through
 * the other side starts empty, so the ring's wrap link carries nothing.  By
 * the template property all rays step at the same planes k (P[k+1] != P[k],
 * P = align_pattern() of the frame): there the whole plane of n*ny rays moves
 * one slot, which is one unit shift, one long shift and one ring round.  In
 * that round each of the nodes-1 slab boundaries is crossed by the ny rays at
 * its edge (one message each); the other n-nodes slots' rays move inside
 * their PU.  A ray's partial result counts as 1 voxel, ALIGN_MODEL_RAY_BYTES
 * bytes.  The interleaving of these rounds with sampling (lock-step) is the
 * cost the paper stresses; it is not a count.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "model_int.h"

int align__model_line(size_t n, unsigned nodes, double deg, align_stats *out)
{
	memset(out, 0, sizeof *out);
	double slope;
	int rc = align_yaw_sector(deg, NULL, &slope);
	if (rc)
		return rc;
	int32_t *P = malloc(n * sizeof *P);
	if (!P)
		return ALIGN_ENOMEM;
	rc = align_pattern(n, n, slope, P);
	if (rc == 0) {
		/* The pattern is monotone with unit steps. */
		uint64_t R = (uint64_t)labs((long)P[n - 1] - (long)P[0]);
		uint64_t ny = n;
		out->unit_shifts = R;
		out->long_shifts = R;
		out->max_shift = R ? 1 : 0;
		out->ring_rounds = R;
		out->messages = R * (nodes - 1);
		out->voxels_moved = R * (nodes - 1) * ny;
		out->bytes_moved = out->voxels_moved * ALIGN_MODEL_RAY_BYTES;
		out->link_bytes = nodes > 1 ? R * ny * ALIGN_MODEL_RAY_BYTES : 0;
		out->voxels_local = R * (n - nodes) * ny;
	}
	free(P);
	return rc;
}
