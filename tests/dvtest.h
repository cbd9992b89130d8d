/*
 * Helpers for tests of distributed volumes: volumes whose every voxel holds
 * its own index + 1 (0 marks the padding of the square torus), snapshots of
 * all PUs and an independent check that every cell holds what the frame
 * says it shows.
 */
#ifndef ALIGN_DVTEST_H
#define ALIGN_DVTEST_H

#include "testutil.h"

/* A configuration of the tables of cases: dimensions, PUs, partition, pad. */
typedef struct cfg {
	size_t nx, ny, nz;
	unsigned p;
	int part;
	unsigned pad;
} cfg;

typedef struct dvt {
	align_layout *l;
	align_dvol *d;
	size_t nx, ny, nz, n;
	unsigned p;
} dvt;

static inline void dvt_open(dvt *t, size_t nx, size_t ny, size_t nz, unsigned p,
                            int part, unsigned pad)
{
	align_layout_desc desc = {nx, ny, nz, 4, p, part, pad};
	memset(t, 0, sizeof *t);
	AOK(align_layout_create(&t->l, &desc));
	AOK(align_dvol_create(&t->d, t->l));
	t->nx = nx;
	t->ny = ny;
	t->nz = nz;
	t->n = align_layout_side(t->l);
	t->p = p;
	size_t count = nx * ny * nz;
	uint32_t *v = malloc(count * sizeof *v);
	assert_non_null(v);
	for (size_t i = 0; i < count; i++)
		v[i] = (uint32_t)i + 1;
	AOK(align_dvol_load(t->d, v, count * sizeof *v));
	free(v);
}

static inline void dvt_close(dvt *t)
{
	align_dvol_destroy(t->d);
	align_layout_destroy(t->l);
}

/* Every held cell of every PU holds the voxel (x, z) its frame names. */
static inline void dvt_check_mapping(const dvt *t)
{
	for (unsigned q = 0; q < t->p; q++) {
		const align_slab *s = align_dvol_slab_c(t->d, q);
		for (size_t h = 0; h < align_slab_held(s); h++) {
			size_t slot = align_slab_held_slot(s, h);
			for (size_t k = 0; k < t->n; k++) {
				size_t x, z;
				AOK(align_slab_cell_voxel(s, slot, k, &x, &z));
				const uint32_t *c = align_slab_cell(s, slot, k);
				assert_non_null(c);
				for (size_t y = 0; y < t->ny; y++) {
					uint32_t want = x < t->nx && z < t->nz
					        ? (uint32_t)(x + t->nx * (y + t->ny * z)) + 1 : 0;
					if (c[y] != want)
						fail_msg("PU %u slot %zu plane %zu y %zu: holds %u, frame says %u",
						         q, slot, k, y, c[y], want);
				}
			}
		}
	}
}

/* Two distributed volumes hold the same bits in the same places. */
static inline void dvt_assert_same(const dvt *a, const dvt *b)
{
	assert_int_equal(a->p, b->p);
	for (unsigned q = 0; q < a->p; q++) {
		const align_slab *s = align_dvol_slab_c(a->d, q), *r = align_dvol_slab_c(b->d, q);
		assert_int_equal(align_slab_sector(s), align_slab_sector(r));
		assert_int_equal(align_slab_held(s), align_slab_held(r));
		size_t cb = align_layout_cell_bytes(a->l);
		for (size_t h = 0; h < align_slab_held(s); h++) {
			size_t slot = align_slab_held_slot(s, h);
			for (size_t k = 0; k < a->n; k++)
				if (memcmp(align_slab_cell(s, slot, k), align_slab_cell(r, slot, k), cb))
					fail_msg("PU %u slot %zu plane %zu differs", q, slot, k);
		}
	}
}

#endif
