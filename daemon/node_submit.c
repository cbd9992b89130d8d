/*
 * Receiving a volume (node.h).  The origin streams the client's slices
 * right, each in pieces of rows as the client reads the volume a few
 * z-planes at a time; every node loads the pieces it holds -- owned slots
 * and pads -- and passes a piece on, as it comes, only while some node
 * further along still holds its slice, so no node ever holds more than its
 * slab and the pieces in flight.  Once every slice it holds has its rows
 * up to some z, the planes below are complete, and the store writes them
 * then (node_store's fill) rather than the whole slab at the prepare.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "node_priv.h"

static int geometry(const node *n, const align_msg *m, align_layout **l, char *why,
                    size_t len)
{
	align_layout_desc d = {m->u.submit.nx, m->u.submit.ny, m->u.submit.nz,
	                       m->u.submit.voxel_bytes, n->p, (int)m->u.submit.partition,
	                       m->u.submit.pad};
	int rc = align_layout_create(l, &d);
	if (rc) {
		snprintf(why, len, "volume %ux%ux%u of %u-byte voxels on %u nodes: %s",
		         m->u.submit.nx, m->u.submit.ny, m->u.submit.nz, m->u.submit.voxel_bytes,
		         n->p, align_strerror(rc));
		return rc;
	}
	/* Dimensions are below 2^30 each, so these products fit in 64 bits;
	 * the torus's bytes are compared a factor at a time. */
	uint64_t slice = (uint64_t)d.ny * d.nz * d.voxel_bytes;
	uint64_t total = slice * d.nx, max = n->pr.max_volume;
	uint64_t side = align_layout_side(*l), row = side * d.ny * d.voxel_bytes;
	if (total > max) {
		snprintf(why, len, "volume of %llu bytes exceeds max-volume (%zu)",
		         (unsigned long long)total, n->pr.max_volume);
		rc = ALIGN_ELIMIT;
	} else if (row > max || row > max / side) {
		/* What the ring stores: a square torus of side max(nx, nz). */
		snprintf(why, len, "volume %ux%ux%u is stored as a %llux%llu torus of %u-voxel cells, "
		         "%.4g bytes (its side at least the larger of x and z): more than max-volume "
		         "(%zu)", (unsigned)d.nx, (unsigned)d.ny, (unsigned)d.nz,
		         (unsigned long long)side, (unsigned long long)side, (unsigned)d.ny,
		         (double)row * (double)side, n->pr.max_volume);
		rc = ALIGN_ELIMIT;
	} else if (slice / d.nz + 8 > n->pr.max_message) {
		snprintf(why, len, "a row of %llu bytes exceeds max-message (%zu)",
		         (unsigned long long)(slice / d.nz), n->pr.max_message);
		rc = ALIGN_ELIMIT;
	}
	if (rc) {
		align_layout_destroy(*l);
		*l = NULL;
	}
	return rc;
}

int node__submit_check(const node *n, const align_msg *m, char *why, size_t len)
{
	align_layout *l;
	int rc = geometry(n, m, &l, why, len);
	align_layout_destroy(l);
	return rc;
}

static void drop(node *n, int keep_files)
{
	int had = n->sub.l != NULL;
	align_slab_destroy(n->sub.s);
	align_layout_destroy(n->sub.l);
	free(n->sub.rows);
	free(n->sub.held);
	memset(&n->sub, 0, sizeof n->sub);
	if (!keep_files) {
		node__store_discard(n);
		n->pend_id = 0;
		n->pend_seq = 0;
		n->pend_origin = 0;
	}
	if (had)
		node__trim(n);
}

void node__submit_abort(node *n)
{
	drop(n, 0);
}

void node__submit_suspend(node *n)
{
	if (n->sub.active && n->sub.prepared) {
		n->pend_seq = n->sub.seq;
		n->pend_origin = n->sub.origin;
	}
	/* Without a submit running, what is kept is a pending commit's. */
	drop(n, !n->sub.active || n->sub.prepared);
}

/* Does node q hold slot x in the initial state?  It does when one of its
 * owned slots is within pad of x: that is its window, slab or cyclic. */
static int holds(const align_layout *l, size_t x, unsigned q)
{
	size_t side = align_layout_side(l);
	long pad = (long)align_layout_desc_of(l)->pad;
	for (long o = -pad; o <= pad; o++)
		if (align_layout_owner(l, (x + side + (size_t)(o + (long)side)) % side) == q)
			return 1;
	return 0;
}

/* How far along the ring from the origin the last holder of x sits. */
static unsigned farthest(const node *n, size_t x)
{
	const align_layout *l = n->sub.l;
	size_t side = align_layout_side(l);
	long pad = (long)align_layout_desc_of(l)->pad;
	unsigned far = 0;
	for (long o = -pad; o <= pad; o++) {
		unsigned q = align_layout_owner(l, (x + side + (size_t)(o + (long)side)) % side);
		unsigned d = (q + n->p - n->sub.origin) % n->p;
		if (d > far)
			far = d;
	}
	return far;
}

int node__submit_begin(node *n, const align_msg *m, uint32_t seq)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1];
	node__submit_abort(n);
	node__exec_abort(n);
	/* The volume held stays, served and saved, until the commit. */
	submit *s = &n->sub;
	int rc = geometry(n, m, &s->l, why, sizeof why);
	if (rc) {
		node__log(n, NODE_LOG_WARN, "submit: %s", why);
		return rc;
	}
	s->nx = m->u.submit.nx;
	/* A new slab is zero and at yaw 0 already: its pages are only taken
	 * as slices fill them, so a SUBMIT_BEGIN alone costs no memory. */
	if ((rc = align_slab_create(&s->s, s->l, n->q)) != 0 || !(s->rows = calloc(s->nx, sizeof *s->rows)) ||
	    !(s->held = malloc(s->nx * sizeof *s->held))) {
		node__submit_abort(n);
		return rc ? rc : ALIGN_ENOMEM;
	}
	for (size_t x = 0; x < s->nx; x++)
		if (holds(s->l, x, n->q))
			s->held[s->nheld++] = (uint32_t)x;
	s->at_low = s->nheld;
	s->active = 1;
	s->info.nx = m->u.submit.nx;
	s->info.ny = m->u.submit.ny;
	s->info.nz = m->u.submit.nz;
	s->info.type = (int)m->u.submit.vtype;
	s->info.sx = m->u.submit.spacing[0];
	s->info.sy = m->u.submit.spacing[1];
	s->info.sz = m->u.submit.spacing[2];
	s->origin = m->u.submit.origin;
	s->seq = seq;
	s->volume = m->u.submit.volume;
	node__log(n, NODE_LOG_INFO, "receiving a %ux%ux%u volume from node %u", m->u.submit.nx, m->u.submit.ny,
	         m->u.submit.nz, s->origin);
	return 0;
}

/* The last held slice at the low mark has gone past it: the planes below
 * the new mark are complete here, and the store may write them now. */
static void filled(node *n)
{
	submit *s = &n->sub;
	s->low = UINT32_MAX;
	for (size_t i = 0; i < s->nheld; i++) {
		uint32_t r = s->rows[s->held[i]];
		if (r < s->low)
			s->low = r, s->at_low = 0;
		s->at_low += r == s->low;
	}
	node__store_fill(n, s->s, s->low);
}

int node__submit_slice(node *n, const align_msg *m)
{
	submit *s = &n->sub;
	if (!s->active)
		return ALIGN_ESTATE;
	const align_layout_desc *d = align_layout_desc_of(s->l);
	uint32_t x = m->u.slice.x, z = m->u.slice.z;
	size_t row = d->ny * d->voxel_bytes, len = m->u.slice.len, k = len / row;
	/* Rows of a slice in order, each once: what arrived is a count. */
	if (x >= d->nx || len == 0 || len % row || z != s->rows[x] || k > d->nz - z)
		return ALIGN_EFORMAT;
	if (farthest(n, x) > (n->q + n->p - s->origin) % n->p) {
		align_msg f = *m;
		f.id = s->seq;
		if (node__send_ring(n, +1, &f))
			return ALIGN_ECONN;
	}
	int mine = holds(s->l, x, n->q);
	if (mine) {
		int rc = align_slab_load_rows(s->s, x, z, k, m->u.slice.data, len);
		if (rc)
			return rc;
	}
	s->rows[x] += (uint32_t)k;
	if (mine && z == s->low && --s->at_low == 0)
		filled(n);
	return 0;
}

int node__submit_prepare(node *n, char *why, size_t len)
{
	submit *s = &n->sub;
	if (!s->active) {
		snprintf(why, len, "node %u: no volume is being received", n->q);
		return ALIGN_ESTATE;
	}
	if (s->prepared) /* saved when the PREPARE passed, before the REPORT */
		return 0;
	size_t missing = 0;
	for (size_t x = 0; x < s->nx; x++)
		missing += s->rows[x] != s->info.nz && (s->origin == n->q || holds(s->l, x, n->q));
	if (missing) {
		snprintf(why, len, "node %u: %zu of the slices it needs did not arrive", n->q,
		         missing);
		return ALIGN_ETRUNCATED;
	}
	char e[ALIGN_WIRE_TEXT_MAX + 1];
	int rc = node__store_prepare(n, s->l, s->s, &s->info, s->volume, e, sizeof e);
	if (rc) {
		snprintf(why, len, "node %u: cannot save the new volume: %.200s", n->q, e);
		return rc;
	}
	s->prepared = 1;
	return 0;
}

int node__submit_commit(node *n, char *why, size_t len)
{
	submit *s = &n->sub;
	if (!s->active) {
		snprintf(why, len, "node %u: a commit, but no volume prepared", n->q);
		return ALIGN_ESTATE;
	}
	char e[ALIGN_WIRE_TEXT_MAX + 1];
	int rc = node__store_commit(n, e, sizeof e);
	if (rc) {
		snprintf(why, len, "node %u: cannot commit the new volume: %.200s", n->q, e);
		return rc;
	}
	node__drop_volume(n);
	n->l = s->l;
	n->s = s->s;
	n->have = 1;
	n->info = s->info;
	n->vol_id = s->volume;
	n->vol_gen++;
	n->fault[0] = '\0';
	free(s->rows);
	free(s->held);
	memset(s, 0, sizeof *s);
	node__log(n, NODE_LOG_INFO, "volume %016llx loaded and saved: %zu slots owned, %zu held",
	         (unsigned long long)n->vol_id, align_layout_owned(n->l, n->q),
	         align_slab_held(n->s));
	return 0;
}
