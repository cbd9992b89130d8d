/*
 * Accounting (align.h, align_stats): what a plan costs, counted without
 * executing it.  align_dvol_execute() measures the same quantities from the
 * messages it really moves, and the tests hold the two equal.
 *
 * Counting rules.  A unit shift is one plane moved one slot; a long shift is
 * one plane moved at all (the paper's "long shift to distance k" is k unit
 * shifts); a ring round is one synchronous exchange in which every PU sends
 * at most one message to each neighbour, so a shift step costs max|d| rounds.
 * A message carries, for each plane still moving its way, the one cell that
 * enters each of the receiver's slot groups.
 */
#include <stdlib.h>
#include <string.h>
#include "internal.h"

void align_stats_add(align_stats *a, const align_stats *b)
{
	if (!a || !b)
		return;
	a->unit_shifts += b->unit_shifts;
	a->long_shifts += b->long_shifts;
	if (b->max_shift > a->max_shift)
		a->max_shift = b->max_shift;
	a->ring_rounds += b->ring_rounds;
	a->switches += b->switches;
	a->messages += b->messages;
	a->voxels_moved += b->voxels_moved;
	a->bytes_moved += b->bytes_moved;
	if (b->link_bytes > a->link_bytes)
		a->link_bytes = b->link_bytes;
	a->voxels_local += b->voxels_local;
}

size_t align__moving(const int32_t *d, size_t n, unsigned r, int dir)
{
	size_t c = 0;
	for (size_t k = 0; k < n; k++)
		c += dir > 0 ? d[k] >= (int32_t)r : d[k] <= -(int32_t)r;
	return c;
}

/* The layout-free counts of one shift step. */
static void count_shift(const int32_t *d, size_t n, align_stats *st)
{
	for (size_t k = 0; k < n; k++) {
		uint32_t a = (uint32_t)(d[k] < 0 ? -(int64_t)d[k] : d[k]);
		st->unit_shifts += a;
		st->long_shifts += a != 0;
		if (a > st->max_shift)
			st->max_shift = a;
	}
}

int align_plan_count(const align_plan *p, const align_layout *l, align_stats *out)
{
	if (!p || !out)
		return ALIGN_EINVAL;
	if (l && align_layout_side(l) != align_plan_side(p))
		return ALIGN_EMISMATCH;
	memset(out, 0, sizeof *out);
	size_t n = align_plan_side(p);
	const align_layout_desc *d = l ? align_layout_desc_of(l) : NULL;
	unsigned P = d ? d->nodes : 0;
	uint64_t *link = l ? calloc(2 * (size_t)P, sizeof *link) : NULL;
	if (l && !link)
		return ALIGN_ENOMEM;
	for (size_t s = 0; s < align_plan_steps(p); s++) {
		if (align_plan_step_kind(p, s) == ALIGN_STEP_SWITCH) {
			out->switches++;
			for (unsigned q = 0; l && q < P; q++) {
				size_t g, len;
				align__layout_groups(l, q, &g, &len);
				out->voxels_local += (uint64_t)g * len * n * d->ny;
			}
			continue;
		}
		const int32_t *sh = align_plan_shifts(p, s);
		count_shift(sh, n, out);
		unsigned R = align_plan_step_rounds(p, s);
		out->ring_rounds += R;
		for (unsigned r = 1; l && r <= R; r++) {
			size_t m[2] = {align__moving(sh, n, r, +1), align__moving(sh, n, r, -1)};
			for (unsigned q = 0; q < P; q++) {
				size_t g, len;
				align__layout_groups(l, q, &g, &len);
				/* Cells q receives and the memmove inside q. */
				uint64_t cells = (uint64_t)(m[0] + m[1]) * g;
				out->voxels_local += (uint64_t)(m[0] + m[1]) * g * (len - 1) * d->ny;
				if (P == 1) {
					out->voxels_local += cells * d->ny;
					continue;
				}
				out->messages += (m[0] != 0) + (m[1] != 0);
				out->voxels_moved += cells * d->ny;
				out->bytes_moved += cells * d->ny * d->voxel_bytes;
				/* q received m[0]*g cells over its left link (sent
				 * rightward by q-1) and m[1]*g over its right link. */
				link[2 * ((q + P - 1) % P)] += (uint64_t)m[0] * g * d->ny * d->voxel_bytes;
				link[2 * ((q + 1) % P) + 1] += (uint64_t)m[1] * g * d->ny * d->voxel_bytes;
			}
		}
	}
	for (size_t i = 0; l && i < 2 * (size_t)P; i++)
		if (link[i] > out->link_bytes)
			out->link_bytes = link[i];
	free(link);
	return 0;
}
