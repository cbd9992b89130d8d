/*
 * Layouts (align.h, "Layouts"): which slots each PU owns and which window of
 * slots it holds.  A PU holds its slots as groups of consecutive slots: one
 * group for a slab (its slots plus `pad` on each side), one group per owned
 * slot for the cyclic partition.  Every group's left and right outer
 * neighbour slot is held by the PU's left and right ring neighbour, which is
 * what lets pads move with their planes at the cost of one cell per group.
 */
#include <stdlib.h>
#include "internal.h"

struct align_layout {
	align_layout_desc d;
	size_t n;        /* torus side */
	size_t cell;     /* bytes per cell */
	size_t *lo, *hi; /* slab: owned [lo[q], hi[q]) */
};

void align_layout_destroy(align_layout *l)
{
	if (!l)
		return;
	free(l->lo);
	free(l->hi);
	free(l);
}

int align_layout_create(align_layout **out, const align_layout_desc *d)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (!d || (d->partition != ALIGN_PART_SLAB && d->partition != ALIGN_PART_CYCLIC) ||
	    d->pad > 3 || !(d->voxel_bytes == 1 || d->voxel_bytes == 2 ||
	                    d->voxel_bytes == 4 || d->voxel_bytes == 8))
		return ALIGN_EINVAL;
	size_t lim = align__side_max();
	if (d->nx == 0 || d->ny == 0 || d->nz == 0 || d->nx > lim || d->ny > lim ||
	    d->nz > lim)
		return ALIGN_EDIMS;
	if (d->nodes == 0 || d->nodes > d->nx)
		return ALIGN_ENODES;
	size_t n = d->nx > d->nz ? d->nx : d->nz;
	if (d->partition == ALIGN_PART_CYCLIC)
		n = (n + d->nodes - 1) / d->nodes * d->nodes;
	/* Everything the PUs hold together, pads included, must be addressable. */
	size_t cell, plane, total, held = n + (size_t)d->nodes * 2 * d->pad;
	if (d->partition == ALIGN_PART_CYCLIC)
		held = n * (2 * (size_t)d->pad + 1);
	if (align__mul(d->ny, d->voxel_bytes, &cell) || align__mul(cell, n, &plane) ||
	    align__mul(plane, held, &total) || total > SIZE_MAX / 2)
		return ALIGN_EOVERFLOW;

	align_layout *l = calloc(1, sizeof *l);
	if (!l)
		return ALIGN_ENOMEM;
	l->d = *d;
	l->n = n;
	l->cell = cell;
	l->lo = malloc(d->nodes * sizeof *l->lo);
	l->hi = malloc(d->nodes * sizeof *l->hi);
	if (!l->lo || !l->hi) {
		align_layout_destroy(l);
		return ALIGN_ENOMEM;
	}
	for (unsigned q = 0; q < d->nodes; q++) {
		l->lo[q] = (size_t)((uint64_t)q * n / d->nodes);
		l->hi[q] = (size_t)((uint64_t)(q + 1) * n / d->nodes);
	}
	*out = l;
	return 0;
}

const align_layout_desc *align_layout_desc_of(const align_layout *l)
{
	return l ? &l->d : NULL;
}

size_t align_layout_side(const align_layout *l)
{
	return l ? l->n : 0;
}

size_t align_layout_cell_bytes(const align_layout *l)
{
	return l ? l->cell : 0;
}

size_t align_layout_owned(const align_layout *l, unsigned q)
{
	if (!l || q >= l->d.nodes)
		return 0;
	if (l->d.partition == ALIGN_PART_CYCLIC)
		return l->n / l->d.nodes;
	return l->hi[q] - l->lo[q];
}

unsigned align_layout_owner(const align_layout *l, size_t slot)
{
	if (!l || slot >= l->n)
		return 0;
	if (l->d.partition == ALIGN_PART_CYCLIC)
		return (unsigned)(slot % l->d.nodes);
	/* Invert lo[q] = floor(q n / p) by a guess and a correction. */
	unsigned q = (unsigned)((uint64_t)slot * l->d.nodes / l->n);
	while (q + 1 < l->d.nodes && l->lo[q + 1] <= slot)
		q++;
	while (q > 0 && l->lo[q] > slot)
		q--;
	return q;
}

void align__layout_groups(const align_layout *l, unsigned q, size_t *groups,
                          size_t *len)
{
	size_t w = l->d.pad;
	if (l->d.partition == ALIGN_PART_CYCLIC) {
		*groups = l->n / l->d.nodes;
		*len = 2 * w + 1;
	} else {
		*groups = 1;
		*len = l->hi[q] - l->lo[q] + 2 * w;
	}
}

size_t align__layout_group_start(const align_layout *l, unsigned q, size_t g)
{
	size_t w = l->d.pad, n = l->n;
	size_t first = l->d.partition == ALIGN_PART_CYCLIC ? q + g * l->d.nodes : l->lo[q];
	return (first + n - w % n) % n;
}
