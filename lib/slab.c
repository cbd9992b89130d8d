/*
 * Slabs (align.h, "Slabs"): one PU's cells and the rounds that move them.
 *
 * Storage is row-major by plane: row k holds the PU's groups one after the
 * other, each group `len` consecutive slots, each slot one cell of ny voxels.
 * A whole plane of the PU is contiguous, which is what both the shift and
 * the network want.
 *
 * During a shift step each (plane, group) run is a ring buffer: head[] says
 * which physical column holds its logical column 0, so a unit shift is the
 * one cell that enters from the neighbour, written over the one that leaves,
 * instead of moving the other len - 1.  step_end rotates every run back to
 * head 0 in one pass, so outside a step storage is plain: column c of group
 * g holds slot gstart[g] + c, and nothing else needs to know about heads.
 */
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define NONE ((size_t)-1)

typedef struct colref {
	size_t g, c; /* column c of group g */
} colref;

struct align_slab {
	const align_layout *l;
	unsigned q, p;
	size_t n, cell, groups, len, rowstride;
	size_t *gstart;      /* first slot of each group */
	size_t *slot_col;    /* n: storage column of a slot, or NONE */
	size_t *held;        /* held slots: owned first, then pads */
	size_t nheld, nowned;
	colref *send_r;      /* my column for each group of q+1 (cells moving right) */
	colref *send_l;      /* my column for each group of q-1 (cells moving left) */
	size_t ng_r, ng_l;
	unsigned char *data; /* n rows of rowstride bytes */
	unsigned char *tmp;  /* max(n, len) cells, for reorders and rotations */
	uint32_t *head;      /* n * groups: physical column of each run's logical 0 */
	int sector;
	int32_t *pattern;
	const align_plan *run; /* shift step in progress: plan, step, rounds done */
	size_t run_step;
	unsigned run_round;
};

void align_slab_destroy(align_slab *s)
{
	if (!s)
		return;
	free(s->gstart);
	free(s->slot_col);
	free(s->held);
	free(s->send_r);
	free(s->send_l);
	free(s->data);
	free(s->tmp);
	free(s->head);
	free(s->pattern);
	free(s);
}

/* For each group of PU `to`, the column of this slab holding the slot just
 * outside that group on the side facing us. */
static int sender_columns(align_slab *s, unsigned to, int dir, colref **cols,
                          size_t *count)
{
	size_t g, len;
	align__layout_groups(s->l, to, &g, &len);
	*cols = malloc(g * sizeof **cols);
	if (!*cols)
		return ALIGN_ENOMEM;
	*count = g;
	for (size_t i = 0; i < g; i++) {
		size_t start = align__layout_group_start(s->l, to, i);
		size_t slot = dir > 0 ? (start + s->n - 1) % s->n : (start + len) % s->n;
		size_t col = s->slot_col[slot];
		if (col == NONE)
			return ALIGN_ESTATE; /* the layout broke its promise */
		(*cols)[i] = (colref){col / s->len, col % s->len};
	}
	return 0;
}

int align_slab_create(align_slab **out, const align_layout *l, unsigned q)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (!l)
		return ALIGN_EINVAL;
	const align_layout_desc *d = align_layout_desc_of(l);
	if (q >= d->nodes)
		return ALIGN_ENODES;
	align_slab *s = calloc(1, sizeof *s);
	if (!s)
		return ALIGN_ENOMEM;
	s->l = l;
	s->q = q;
	s->p = d->nodes;
	s->n = align_layout_side(l);
	s->cell = align_layout_cell_bytes(l);
	align__layout_groups(l, q, &s->groups, &s->len);
	s->rowstride = s->groups * s->len * s->cell;
	int rc = ALIGN_ENOMEM;
	s->gstart = malloc(s->groups * sizeof *s->gstart);
	s->slot_col = malloc(s->n * sizeof *s->slot_col);
	s->held = malloc(s->n * sizeof *s->held);
	s->pattern = calloc(s->n, sizeof *s->pattern);
	s->tmp = malloc((s->len > s->n ? s->len : s->n) * s->cell);
	s->head = calloc(s->n * s->groups, sizeof *s->head);
	s->data = calloc(s->n, s->rowstride); /* sizes checked by the layout */
	if (!s->gstart || !s->slot_col || !s->held || !s->pattern || !s->tmp || !s->head ||
	    !s->data)
		goto fail;
	for (size_t i = 0; i < s->n; i++)
		s->slot_col[i] = NONE;
	for (size_t g = 0; g < s->groups; g++)
		s->gstart[g] = align__layout_group_start(l, q, g);
	/* Owned slots first (the inner columns of each group), then pads. */
	size_t w = d->pad;
	for (size_t g = 0; g < s->groups; g++)
		for (size_t c = w; c < s->len - w; c++) {
			size_t slot = (s->gstart[g] + c) % s->n;
			s->slot_col[slot] = g * s->len + c;
			s->held[s->nheld++] = slot;
		}
	s->nowned = s->nheld;
	for (size_t g = 0; g < s->groups; g++)
		for (size_t c = 0; c < s->len; c++) {
			size_t slot = (s->gstart[g] + c) % s->n;
			if (s->slot_col[slot] == NONE) {
				s->slot_col[slot] = g * s->len + c;
				s->held[s->nheld++] = slot;
			}
		}
	rc = sender_columns(s, (q + 1) % s->p, +1, &s->send_r, &s->ng_r);
	if (rc == 0)
		rc = sender_columns(s, (q + s->p - 1) % s->p, -1, &s->send_l, &s->ng_l);
	if (rc)
		goto fail;
	*out = s;
	return 0;
fail:
	align_slab_destroy(s);
	return rc;
}

const align_layout *align_slab_layout(const align_slab *s)
{
	return s ? s->l : NULL;
}

unsigned align_slab_node(const align_slab *s)
{
	return s ? s->q : 0;
}

int align_slab_reset(align_slab *s)
{
	if (!s)
		return ALIGN_EINVAL;
	memset(s->data, 0, s->n * s->rowstride);
	memset(s->pattern, 0, s->n * sizeof *s->pattern);
	memset(s->head, 0, s->n * s->groups * sizeof *s->head);
	s->sector = 0;
	s->run = NULL;
	return 0;
}

/* Physical column col of plane k. */
static unsigned char *cell_at(const align_slab *s, size_t k, size_t col)
{
	return s->data + k * s->rowstride + col * s->cell;
}

/* Logical column c of group g at plane k: where the heads say it is. */
static unsigned char *run_cell(const align_slab *s, size_t k, size_t g, size_t c)
{
	c += s->head[k * s->groups + g];
	return cell_at(s, k, g * s->len + (c < s->len ? c : c - s->len));
}

int align_slab_load_slice(align_slab *s, size_t x, const void *slice, size_t bytes)
{
	const align_layout_desc *d = s ? align_layout_desc_of(s->l) : NULL;
	return align_slab_load_rows(s, x, 0, d ? d->nz : 0, slice, bytes);
}

int align_slab_load_rows(align_slab *s, size_t x, size_t z0, size_t nz, const void *rows,
                         size_t bytes)
{
	if (!s || !rows)
		return ALIGN_EINVAL;
	const align_layout_desc *d = align_layout_desc_of(s->l);
	if (x >= d->nx || z0 > d->nz || nz > d->nz - z0 || bytes != nz * s->cell)
		return ALIGN_EINVAL;
	if (s->sector != 0 || s->run)
		return ALIGN_ESTATE;
	for (size_t k = 0; k < s->n; k++)
		if (s->pattern[k])
			return ALIGN_ESTATE;
	/* In the initial state slot i shows slice x = i; the slot may be held
	 * in more than one column when the window wraps onto itself. */
	for (size_t col = 0; col < s->groups * s->len; col++) {
		size_t g = col / s->len, c = col % s->len;
		if ((s->gstart[g] + c) % s->n != x)
			continue;
		for (size_t k = 0; k < nz; k++)
			memcpy(cell_at(s, z0 + k, col), (const unsigned char *)rows + k * s->cell, s->cell);
	}
	return 0;
}

int align_slab_load(align_slab *s, const void *vol, size_t bytes)
{
	if (!s || !vol)
		return ALIGN_EINVAL;
	const align_layout_desc *d = align_layout_desc_of(s->l);
	size_t vb = d->voxel_bytes, want = d->nx * d->ny * d->nz * vb;
	if (bytes != want)
		return ALIGN_EINVAL;
	align_slab_reset(s);
	const unsigned char *v = vol;
	for (size_t col = 0; col < s->groups * s->len; col++) {
		size_t x = (s->gstart[col / s->len] + col % s->len) % s->n;
		if (x >= d->nx)
			continue;
		for (size_t k = 0; k < d->nz; k++) {
			unsigned char *dst = cell_at(s, k, col);
			for (size_t y = 0; y < d->ny; y++)
				memcpy(dst + y * vb, v + (x + d->nx * (y + d->ny * k)) * vb, vb);
		}
	}
	return 0;
}

int align_slab_sector(const align_slab *s)
{
	return s ? s->sector : ALIGN_EINVAL;
}

const int32_t *align_slab_pattern(const align_slab *s)
{
	return s ? s->pattern : NULL;
}

size_t align_slab_held(const align_slab *s)
{
	return s ? s->nheld : 0;
}

size_t align_slab_held_slot(const align_slab *s, size_t h)
{
	return s && h < s->nheld ? s->held[h] : NONE;
}

int align_slab_is_owned(const align_slab *s, size_t slot)
{
	if (!s || slot >= s->n)
		return 0;
	for (size_t h = 0; h < s->nowned; h++)
		if (s->held[h] == slot)
			return 1;
	return 0;
}

const void *align_slab_cell(const align_slab *s, size_t slot, size_t k)
{
	if (!s || slot >= s->n || k >= s->n || s->slot_col[slot] == NONE)
		return NULL;
	size_t col = s->slot_col[slot];
	return run_cell(s, k, col / s->len, col % s->len);
}

/* v mod n in [0, n): of a slot's intercept plus a plane's pattern entry,
 * the voxel's coordinate along the slots' axis. */
static size_t wrap(int64_t v, size_t n)
{
	if (v < 0 || v >= (int64_t)n)
		v = (v % (int64_t)n + (int64_t)n) % (int64_t)n;
	return (size_t)v;
}

/* (slot, plane) -> footprint voxel in a given frame. */
static void voxel_of(const align_slab *s, int sector, const int32_t *P, size_t slot,
                     size_t k, size_t *x, size_t *z)
{
	const align_layout_desc *d = align_layout_desc_of(s->l);
	size_t u = wrap((int64_t)align__intercept(sector, slot, s->n, d->nx, d->nz) + P[k], s->n);
	if (align_sector_major(sector) == ALIGN_MAJOR_Z) {
		*x = u;
		*z = k;
	} else {
		*x = k;
		*z = u;
	}
}

int align_slab_cell_voxel(const align_slab *s, size_t slot, size_t k, size_t *x,
                          size_t *z)
{
	if (!s || !x || !z || slot >= s->n || k >= s->n)
		return ALIGN_EINVAL;
	voxel_of(s, s->sector, s->pattern, slot, k, x, z);
	return 0;
}

static int in_state(const align_slab *s, const align_plan *p, size_t j)
{
	const int32_t *P;
	int sec = align__plan_state(p, j, &P);
	return sec == s->sector && memcmp(P, s->pattern, s->n * sizeof *P) == 0;
}

int align_slab_check_start(const align_slab *s, const align_plan *p)
{
	if (!s || !p)
		return ALIGN_EINVAL;
	if (align_plan_side(p) != s->n)
		return ALIGN_EMISMATCH;
	return !s->run && in_state(s, p, 0) ? 0 : ALIGN_ESTATE;
}

/* Is round r of shift step st the next thing this slab may do with p? */
static int check_round(const align_slab *s, const align_plan *p, size_t st, unsigned r)
{
	if (!s || !p)
		return ALIGN_EINVAL;
	if (align_plan_side(p) != s->n)
		return ALIGN_EMISMATCH;
	if (align_plan_step_kind(p, st) != ALIGN_STEP_SHIFT || r == 0 ||
	    r > align_plan_step_rounds(p, st))
		return ALIGN_EINVAL;
	if (s->run)
		return s->run == p && s->run_step == st && s->run_round == r - 1 ? 0 : ALIGN_ESTATE;
	return r == 1 && in_state(s, p, st) ? 0 : ALIGN_ESTATE;
}

size_t align_slab_round_bytes(const align_slab *s, const align_plan *p, size_t st,
                              unsigned r, int dir)
{
	if (!s || !p || (dir != 1 && dir != -1) ||
	    align_plan_step_kind(p, st) != ALIGN_STEP_SHIFT || align_plan_side(p) != s->n)
		return 0;
	size_t groups = dir > 0 ? s->ng_r : s->ng_l;
	return align__moving(align_plan_shifts(p, st), s->n, r, dir) * groups * s->cell;
}

/* Plane k's cells leaving toward dir, one per group of the receiver, to o. */
static void leave(const align_slab *s, size_t k, int dir, unsigned char *o)
{
	const colref *cols = dir > 0 ? s->send_r : s->send_l;
	size_t ng = dir > 0 ? s->ng_r : s->ng_l;
	for (size_t g = 0; g < ng; g++, o += s->cell)
		memcpy(o, run_cell(s, k, cols[g].g, cols[g].c), s->cell);
}

/* Moving right, a run's last cell leaves and the one entering takes its
 * place as the new first; moving left, the first leaves and the entering
 * one becomes the last.  Moves the head of plane k's group g; returns where
 * the entering cell goes. */
static unsigned char *advance(align_slab *s, size_t k, size_t g, int dir)
{
	uint32_t *h = s->head + k * s->groups + g;
	size_t at = *h;
	if (dir > 0)
		*h = (uint32_t)(at = (at ? at : s->len) - 1);
	else
		*h = (uint32_t)(at + 1 < s->len ? at + 1 : 0);
	return cell_at(s, k, g * s->len + at);
}

/* The cells entering plane k from dir's side, one per group, from in. */
static const unsigned char *enter(align_slab *s, size_t k, int dir, const unsigned char *in)
{
	for (size_t g = 0; g < s->groups; g++, in += s->cell)
		memcpy(advance(s, k, g, dir), in, s->cell);
	return in;
}

/* Which way plane k moves in round r of a step with shifts d, or 0. */
static int moves(const int32_t *d, size_t k, unsigned r)
{
	return d[k] >= (int32_t)r ? 1 : d[k] <= -(int32_t)r ? -1 : 0;
}

/* Round r of step st is done: next comes r + 1 or the step's end. */
static void record_round(align_slab *s, const align_plan *p, size_t st, unsigned r)
{
	s->run = p;
	s->run_step = st;
	s->run_round = r;
}

int align_slab_round_pack(const align_slab *s, const align_plan *p, size_t st,
                          unsigned r, int dir, void *buf, size_t len)
{
	int rc = check_round(s, p, st, r);
	if (rc)
		return rc;
	if ((dir != 1 && dir != -1) || len != align_slab_round_bytes(s, p, st, r, dir) ||
	    (len && !buf))
		return ALIGN_EINVAL;
	const int32_t *d = align_plan_shifts(p, st);
	unsigned char *o = buf;
	for (size_t k = 0; k < s->n; k++)
		if (moves(d, k, r) == dir) {
			leave(s, k, dir, o);
			o += (dir > 0 ? s->ng_r : s->ng_l) * s->cell;
		}
	return 0;
}

int align_slab_round_apply(align_slab *s, const align_plan *p, size_t st, unsigned r,
                           const void *from_left, size_t left_len,
                           const void *from_right, size_t right_len)
{
	int rc = check_round(s, p, st, r);
	if (rc)
		return rc;
	const int32_t *d = align_plan_shifts(p, st);
	size_t want_l = align__moving(d, s->n, r, +1) * s->groups * s->cell;
	size_t want_r = align__moving(d, s->n, r, -1) * s->groups * s->cell;
	if (left_len != want_l || right_len != want_r)
		return ALIGN_EPROTO;
	if ((want_l && !from_left) || (want_r && !from_right))
		return ALIGN_EINVAL;
	const unsigned char *inl = from_left, *inr = from_right;
	for (size_t k = 0; k < s->n; k++) {
		int dir = moves(d, k, r);
		if (dir > 0)
			inl = enter(s, k, dir, inl);
		else if (dir < 0)
			inr = enter(s, k, dir, inr);
	}
	record_round(s, p, st, r);
	return 0;
}

int align__slab_round_self(align_slab *s, const align_plan *p, size_t st, unsigned r)
{
	int rc = check_round(s, p, st, r);
	if (rc)
		return rc;
	if (s->p != 1)
		return ALIGN_EINVAL;
	const int32_t *d = align_plan_shifts(p, st);
	for (size_t k = 0; k < s->n; k++) {
		int dir = moves(d, k, r);
		if (!dir)
			continue;
		if (s->groups == 1) {
			/* The entering cell is one of the run's own, read before the
			 * head moves; without pads it is the leaving cell itself. */
			const colref *c = dir > 0 ? s->send_r : s->send_l;
			const unsigned char *from = run_cell(s, k, c->g, c->c);
			unsigned char *to = advance(s, k, 0, dir);
			if (to != from)
				memcpy(to, from, s->cell);
		} else {
			leave(s, k, dir, s->tmp); /* groups <= n: tmp holds them */
			enter(s, k, dir, s->tmp);
		}
	}
	record_round(s, p, st, r);
	return 0;
}

/* Every run back to head 0: a rotation through tmp of the shorter side. */
static void unwind(align_slab *s)
{
	size_t cb = s->cell;
	for (size_t k = 0; k < s->n; k++)
		for (size_t g = 0; g < s->groups; g++) {
			size_t h = s->head[k * s->groups + g], m = s->len - h;
			if (!h)
				continue;
			unsigned char *b = cell_at(s, k, g * s->len);
			if (h <= m) {
				memcpy(s->tmp, b, h * cb);
				memmove(b, b + h * cb, m * cb);
				memcpy(b + m * cb, s->tmp, h * cb);
			} else {
				memcpy(s->tmp, b + h * cb, m * cb);
				memmove(b + m * cb, b, h * cb);
				memcpy(b, s->tmp, m * cb);
			}
			s->head[k * s->groups + g] = 0;
		}
}

/* The major-axis switch: each column's planes are renumbered by the
 * coordinate along the new plane axis, which at a boundary is a rotation or
 * reflection of the rows; nothing leaves the PU.  That coordinate is the one
 * voxel_of() derives from the slot, (intercept + P[k]) mod n, whichever the
 * old major axis was. */
static void reorder(align_slab *s, int from_sector, const int32_t *P)
{
	const align_layout_desc *d = align_layout_desc_of(s->l);
	for (size_t col = 0; col < s->groups * s->len; col++) {
		size_t slot = (s->gstart[col / s->len] + col % s->len) % s->n;
		int64_t ic = (int64_t)align__intercept(from_sector, slot, s->n, d->nx, d->nz);
		for (size_t k = 0; k < s->n; k++)
			memcpy(s->tmp + wrap(ic + P[k], s->n) * s->cell, cell_at(s, k, col), s->cell);
		for (size_t k = 0; k < s->n; k++)
			memcpy(cell_at(s, k, col), s->tmp + k * s->cell, s->cell);
	}
}

int align_slab_step_end(align_slab *s, const align_plan *p, size_t st)
{
	if (!s || !p)
		return ALIGN_EINVAL;
	if (align_plan_side(p) != s->n)
		return ALIGN_EMISMATCH;
	int kind = align_plan_step_kind(p, st);
	if (kind < 0)
		return kind;
	unsigned rounds = align_plan_step_rounds(p, st);
	if (s->run) {
		if (s->run != p || s->run_step != st || s->run_round != rounds)
			return ALIGN_ESTATE;
	} else if (!in_state(s, p, st) || (kind == ALIGN_STEP_SHIFT && rounds)) {
		return ALIGN_ESTATE;
	}
	const int32_t *P;
	int before = s->sector;
	int sec = align__plan_state(p, st + 1, &P);
	unwind(s);
	if (kind == ALIGN_STEP_SWITCH)
		reorder(s, before, s->pattern);
	s->sector = sec;
	memcpy(s->pattern, P, s->n * sizeof *P);
	s->run = NULL;
	return 0;
}

/* Cells a PU moves inside its own memory per unit shift of one plane. */
size_t align__slab_local_cells(const align_slab *s)
{
	return s->groups * (s->len - 1);
}

size_t align__slab_columns(const align_slab *s)
{
	return s->groups * s->len;
}

size_t align__slab_rowstride(const align_slab *s)
{
	return s->rowstride;
}

/* Mid-step a column's cells are not rowstride apart, nor in any frame. */
const unsigned char *align__slab_column(const align_slab *s, size_t slot)
{
	if (slot >= s->n || s->slot_col[slot] == NONE || s->run)
		return NULL;
	return cell_at(s, 0, s->slot_col[slot]);
}

/* Mid-step the runs are rotated: callers check align__slab_busy(). */
const unsigned char *align__slab_data(const align_slab *s, size_t *len)
{
	*len = s->n * s->rowstride;
	return s->data;
}

int align__slab_busy(const align_slab *s)
{
	return s->run != NULL;
}

int align__slab_set_data(align_slab *s, const unsigned char *data, size_t len)
{
	if (len != s->n * s->rowstride)
		return ALIGN_EMISMATCH;
	align_slab_reset(s);
	memcpy(s->data, data, len);
	return 0;
}
