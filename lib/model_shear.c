/*
 * The three-pass shear baseline (align/model.h, ALIGN_ALGO_SHEAR3): what one
 * frame costs on the ring, from the initial state.
 *
 * The yaw rotation R (dst(p) = src(R p), centre c = (n-1)/2) is
 *   R = Sz(-tan(t/2)) . Sx(sin t) . Sz(-tan(t/2)),
 * Sz(a): z += a x and Sx(b): x += b z.  With PUs holding x-slices, a z-shear
 * moves data inside each slice (local) and only the x-shear crosses PUs;
 * the x-z-x order would cross twice.  Pass 1 moves column x by
 * u(x) = round(tan(t/2)(x - c)) in z, so the intermediate holds column x at
 * rows z in [u(x), u(x) + n - 1].  Pass 2 moves row z by
 * s(z) = round(-sin(t)(z - c)) slots in x.
 *
 * Counting rules, the same as align_plan_count() for our planes: row z (all
 * y at once) is one plane: |s| unit shifts, one long shift if s != 0; the
 * pass takes max|s| ring rounds, and in round r every PU sends one message
 * toward each side that some row still moves to (with one PU: none).
 * voxels_moved counts voxel-hops of cells that hold data: a column crossing
 * k slab boundaries on its way counts k*ny.  Hops that stay inside a slab,
 * and the two z-passes (n^3 each), are voxels_local.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "model_int.h"

/* Columns x in [x0, x1] that cross the link into unwrapped position b when
 * moving by s: x < b <= x + s (s > 0) or x + s < b <= x (s < 0). */
static uint64_t overlap(long x0, long x1, long b, long s)
{
	long lo = s > 0 ? b - s : b, hi = s > 0 ? b - 1 : b - 1 - s;
	if (lo < x0)
		lo = x0;
	if (hi > x1)
		hi = x1;
	return hi >= lo ? (uint64_t)(hi - lo + 1) : 0;
}

int align__model_shear(size_t n, unsigned nodes, double deg, align_stats *out)
{
	memset(out, 0, sizeof *out);
	double t = deg * (M_PI / 180.0);
	double a = tan(t / 2), b = sin(t), c = ((double)n - 1) / 2;
	long N = (long)n, P = (long)nodes;
	long *u = malloc(n * sizeof *u);
	uint64_t *link = calloc(2 * (size_t)nodes, sizeof *link);
	if (!u || !link) {
		free(u);
		free(link);
		return ALIGN_ENOMEM;
	}
	long zlo = 0, zhi = 0;
	for (long x = 0; x < N; x++) {
		u[x] = align__rnd(a * ((double)x - c));
		if (x == 0 || u[x] < zlo)
			zlo = u[x];
		if (x == 0 || u[x] + N - 1 > zhi)
			zhi = u[x] + N - 1;
	}
	uint64_t ny = n, hops = 0, cross = 0;
	long right = 0, left = 0; /* longest move each way */
	for (long z = zlo; z <= zhi; z++) {
		/* u is monotone, so the row's data is one run of columns. */
		long x0 = -1, x1 = -1;
		for (long x = 0; x < N; x++)
			if (u[x] <= z && z <= u[x] + N - 1) {
				if (x0 < 0)
					x0 = x;
				x1 = x;
			}
		long s = align__rnd(-b * ((double)z - c));
		if (x0 < 0 || s == 0)
			continue;
		uint64_t as = (uint64_t)labs(s);
		out->unit_shifts += as;
		out->long_shifts++;
		if (as > out->max_shift)
			out->max_shift = (uint32_t)as;
		if (s > right)
			right = s;
		if (-s > left)
			left = -s;
		hops += as * (uint64_t)(x1 - x0 + 1);
		if (nodes == 1)
			continue;
		/* Positions stay in [-n, 2n): boundaries lo[q] + m n, m = -1..2. */
		for (long m = -1; m <= 2; m++)
			for (long q = 0; q < P; q++) {
				long bb = (long)align__slab_lo(n, nodes, (unsigned)q) + m * N;
				uint64_t k = overlap(x0, x1, bb, s);
				cross += k;
				/* Rightward: sent by q-1 over its right link; leftward:
				 * sent by q over its left link. */
				link[s > 0 ? 2 * ((q + P - 1) % P) : 2 * q + 1] += k * ny;
			}
	}
	out->ring_rounds = (uint64_t)(right > left ? right : left);
	if (nodes > 1)
		out->messages = (uint64_t)nodes * (uint64_t)(right + left);
	out->voxels_moved = cross * ny;
	out->bytes_moved = out->voxels_moved;
	for (size_t i = 0; i < 2 * (size_t)nodes; i++)
		if (link[i] > out->link_bytes)
			out->link_bytes = link[i];
	out->voxels_local = (hops - cross) * ny + 2 * (uint64_t)n * n * n;
	free(u);
	free(link);
	return 0;
}
