/*
 * Distributed volumes simulated in one process (align.h, "Distributed
 * volumes").  The ring is p slabs and two message buffers per PU; a round
 * packs every outgoing message before any slab applies its incoming ones,
 * exactly as a real ring sends before it receives.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

struct align_dvol {
	const align_layout *l;
	unsigned p;
	align_slab **slab;
	unsigned char **out; /* [2q]: to q+1, [2q+1]: to q-1 */
	size_t *cap, *len;
	uint64_t *link;      /* bytes per directed link, this execution */
	double yaw;
	int alt;
};

void align_dvol_destroy(align_dvol *d)
{
	if (!d)
		return;
	for (unsigned q = 0; q < d->p; q++) {
		if (d->slab)
			align_slab_destroy(d->slab[q]);
		if (d->out) {
			free(d->out[2 * q]);
			free(d->out[2 * q + 1]);
		}
	}
	free(d->slab);
	free(d->out);
	free(d->cap);
	free(d->len);
	free(d->link);
	free(d);
}

int align_dvol_create(align_dvol **out, const align_layout *l)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (!l)
		return ALIGN_EINVAL;
	align_dvol *d = calloc(1, sizeof *d);
	if (!d)
		return ALIGN_ENOMEM;
	d->l = l;
	d->p = align_layout_desc_of(l)->nodes;
	d->slab = calloc(d->p, sizeof *d->slab);
	d->out = calloc(2 * (size_t)d->p, sizeof *d->out);
	d->cap = calloc(2 * (size_t)d->p, sizeof *d->cap);
	d->len = calloc(2 * (size_t)d->p, sizeof *d->len);
	d->link = calloc(2 * (size_t)d->p, sizeof *d->link);
	int rc = ALIGN_ENOMEM;
	if (!d->slab || !d->out || !d->cap || !d->len || !d->link)
		goto fail;
	for (unsigned q = 0; q < d->p; q++)
		if ((rc = align_slab_create(&d->slab[q], l, q)) != 0)
			goto fail;
	*out = d;
	return 0;
fail:
	align_dvol_destroy(d);
	return rc;
}

int align_dvol_load(align_dvol *d, const void *vol, size_t bytes)
{
	if (!d)
		return ALIGN_EINVAL;
	for (unsigned q = 0; q < d->p; q++) {
		int rc = align_slab_load(d->slab[q], vol, bytes);
		if (rc)
			return rc; /* only on bad arguments, caught by slab 0 */
	}
	d->yaw = 0;
	d->alt = 0;
	return 0;
}

align_slab *align_dvol_slab(align_dvol *d, unsigned q)
{
	return d && q < d->p ? d->slab[q] : NULL;
}

const align_slab *align_dvol_slab_c(const align_dvol *d, unsigned q)
{
	return d && q < d->p ? d->slab[q] : NULL;
}

double align_dvol_yaw(const align_dvol *d)
{
	return d ? d->yaw : 0;
}

/* Grow every message buffer to what round 1 of any step needs (rounds only
 * shrink), so that nothing can fail once slabs start to change. */
static int reserve(align_dvol *d, const align_plan *p)
{
	for (size_t st = 0; st < align_plan_steps(p); st++) {
		if (align_plan_step_kind(p, st) != ALIGN_STEP_SHIFT)
			continue;
		for (unsigned i = 0; i < 2 * d->p; i++) {
			size_t need = align_slab_round_bytes(d->slab[i / 2], p, st, 1,
			                                     (i & 1) ? -1 : 1);
			if (need > d->cap[i]) {
				unsigned char *b = realloc(d->out[i], need);
				if (!b)
					return ALIGN_ENOMEM;
				d->out[i] = b;
				d->cap[i] = need;
			}
		}
	}
	return 0;
}

static int run_round(align_dvol *d, const align_plan *p, size_t st, unsigned r,
                     align_stats *acc)
{
	unsigned P = d->p;
	for (unsigned i = 0; i < 2 * P; i++) {
		int dir = (i & 1) ? -1 : 1;
		d->len[i] = align_slab_round_bytes(d->slab[i / 2], p, st, r, dir);
		int rc = P == 1 ? 0 : align_slab_round_pack(d->slab[i / 2], p, st, r, dir,
		                                            d->out[i], d->len[i]);
		if (rc)
			return rc;
	}
	/* A ring of one is its own neighbour: its cells need no messages. */
	if (P == 1) {
		int rc = align__slab_round_self(d->slab[0], p, st, r);
		if (rc)
			return rc;
	}
	for (unsigned q = 0; P > 1 && q < P; q++) {
		unsigned left = (q + P - 1) % P, right = (q + 1) % P;
		int rc = align_slab_round_apply(d->slab[q], p, st, r, d->out[2 * left],
		                                d->len[2 * left], d->out[2 * right + 1],
		                                d->len[2 * right + 1]);
		if (rc)
			return rc;
	}
	/* Measure what crossed: a ring of one sends only to itself. */
	size_t vb = align_layout_desc_of(d->l)->voxel_bytes;
	for (unsigned i = 0; i < 2 * P; i++) {
		unsigned q = i / 2;
		uint64_t cells = d->len[i] / align_layout_cell_bytes(d->l);
		uint64_t vox = d->len[i] / vb;
		/* The model's local cost: each cell received enters one group of
		 * the receiver, whose other len-1 cells move up by one (the slab
		 * itself writes only the entering cell, lib/slab.c). */
		const align_slab *to = d->slab[(i & 1) ? (q + P - 1) % P : (q + 1) % P];
		size_t local = align__slab_local_cells(to);
		size_t groups = align__slab_columns(to) - local;
		acc->voxels_local += cells * (local / groups) * (vox / (cells ? cells : 1));
		if (P == 1) {
			acc->voxels_local += vox;
			continue;
		}
		acc->messages += d->len[i] != 0;
		acc->voxels_moved += vox;
		acc->bytes_moved += d->len[i];
		d->link[i] += d->len[i];
	}
	return 0;
}

int align_dvol_execute(align_dvol *d, const align_plan *p, align_stats *st)
{
	if (!d || !p)
		return ALIGN_EINVAL;
	for (unsigned q = 0; q < d->p; q++) {
		int rc = align_slab_check_start(d->slab[q], p);
		if (rc)
			return rc;
	}
	int rc = reserve(d, p);
	if (rc)
		return rc;
	align_stats acc;
	memset(&acc, 0, sizeof acc);
	memset(d->link, 0, 2 * (size_t)d->p * sizeof *d->link);
	size_t n = align_plan_side(p), ny = align_layout_desc_of(d->l)->ny;
	for (size_t s = 0; s < align_plan_steps(p) && rc == 0; s++) {
		if (align_plan_step_kind(p, s) == ALIGN_STEP_SWITCH) {
			acc.switches++;
			for (unsigned q = 0; q < d->p; q++)
				acc.voxels_local += (uint64_t)align__slab_columns(d->slab[q]) * n * ny;
		} else {
			const int32_t *sh = align_plan_shifts(p, s);
			unsigned R = align_plan_step_rounds(p, s);
			for (size_t k = 0; k < n; k++) {
				uint32_t a = (uint32_t)(sh[k] < 0 ? -(int64_t)sh[k] : sh[k]);
				acc.unit_shifts += a;
				acc.long_shifts += a != 0;
				if (a > acc.max_shift)
					acc.max_shift = a;
			}
			acc.ring_rounds += R;
			for (unsigned r = 1; r <= R && rc == 0; r++)
				rc = run_round(d, p, s, r, &acc);
		}
		for (unsigned q = 0; q < d->p && rc == 0; q++)
			rc = align_slab_step_end(d->slab[q], p, s);
	}
	for (unsigned i = 0; i < 2 * d->p; i++)
		if (d->link[i] > acc.link_bytes)
			acc.link_bytes = d->link[i];
	if (st)
		*st = acc;
	/* The volume is now where the plan ends: the next plan starts there. */
	if (rc == 0) {
		align__plan_end(p, &d->yaw, &d->alt);
		d->yaw = remainder(d->yaw, 360.0);
	}
	return rc;
}

int align_dvol_align(align_dvol *d, double yaw, unsigned flags, align_stats *st)
{
	if (!d)
		return ALIGN_EINVAL;
	if (flags & ~ALIGN_TO_ALT)
		return ALIGN_EINVAL;
	align_plan *p;
	int rc = align_plan_create_for(&p, d->l, d->yaw, yaw,
	                               flags | (d->alt ? ALIGN_FROM_ALT : 0));
	if (rc)
		return rc;
	rc = align_dvol_execute(d, p, st);
	align_plan_destroy(p);
	return rc;
}
