/*
 * Ring rounds against the straightforward algorithm: every plane's group
 * moved one cell per round by memmove.  The slab keeps its runs as ring
 * buffers during a step (lib/slab.c); this reference does not.  Each
 * message, each cell seen mid-step and the whole storage after every step
 * must be the same bytes.
 */
#include <math.h>
#include "dvtest.h"
#include "../lib/internal.h"

/* p = 1..5, slab and cyclic, pads 0..3, runs longer than the side. */
static const cfg cfgs[] = {
	{16, 2, 16, 1, ALIGN_PART_SLAB, 0},   {17, 3, 17, 1, ALIGN_PART_SLAB, 2},
	{1, 1, 1, 1, ALIGN_PART_SLAB, 2},     {2, 1, 2, 1, ALIGN_PART_CYCLIC, 3},
	{12, 1, 9, 1, ALIGN_PART_CYCLIC, 1},  {16, 2, 16, 2, ALIGN_PART_CYCLIC, 1},
	{19, 2, 13, 3, ALIGN_PART_SLAB, 1},   {15, 1, 15, 4, ALIGN_PART_CYCLIC, 2},
	{23, 2, 23, 5, ALIGN_PART_SLAB, 3},   {20, 1, 20, 5, ALIGN_PART_CYCLIC, 0},
	{12, 2, 12, 12, ALIGN_PART_SLAB, 2},  {30, 1, 30, 5, ALIGN_PART_SLAB, 0},
};
#define NCFG (sizeof cfgs / sizeof cfgs[0])
#define NONE ((size_t)-1)

/* One PU as the old code kept it: G groups of L cells per plane, column
 * g*L + c showing slot start[g] + c, owned columns first in slot_col. */
typedef struct ref {
	size_t G, L, *start, *slot_col;
	unsigned char *cells; /* n planes of G*L cells */
} ref;

typedef struct ring {
	dvt t, twin;         /* twin: the same plans through align_dvol_execute() */
	size_t cb;
	ref *pu;
	unsigned char **msg; /* [2q]: to q+1, [2q+1]: to q-1 */
	size_t *len;
	size_t max_d_over_len, mixed; /* what the steps covered */
} ring;

static void ref_open(ring *g, unsigned q)
{
	ref *R = &g->pu[q];
	const align_layout_desc *d = align_layout_desc_of(g->t.l);
	size_t n = g->t.n, w = d->pad;
	size_t lo = (size_t)((uint64_t)q * n / d->nodes), hi = (size_t)((uint64_t)(q + 1) * n / d->nodes);
	int cyc = d->partition == ALIGN_PART_CYCLIC;
	R->G = cyc ? n / d->nodes : 1;
	R->L = cyc ? 2 * w + 1 : hi - lo + 2 * w;
	R->start = malloc(R->G * sizeof *R->start);
	R->slot_col = malloc(n * sizeof *R->slot_col);
	assert_true(R->start && R->slot_col);
	for (size_t i = 0; i < R->G; i++)
		R->start[i] = ((cyc ? q + i * d->nodes : lo) + n - w % n) % n;
	for (size_t s = 0; s < n; s++)
		R->slot_col[s] = NONE;
	for (int pass = 0; pass < 2; pass++)
		for (size_t i = 0; i < R->G; i++)
			for (size_t c = 0; c < R->L; c++) {
				int owned = c >= w && c < R->L - w;
				size_t s = (R->start[i] + c) % n;
				if (owned == !pass && R->slot_col[s] == NONE)
					R->slot_col[s] = i * R->L + c;
			}
	/* The initial storage is align_slab_load()'s, which this does not test. */
	size_t bytes;
	const unsigned char *data = align__slab_data(align_dvol_slab_c(g->t.d, q), &bytes);
	assert_int_equal(bytes, n * R->G * R->L * g->cb);
	R->cells = malloc(bytes);
	assert_non_null(R->cells);
	memcpy(R->cells, data, bytes);
}

static unsigned char *ref_cell(const ring *g, const ref *R, size_t k, size_t col)
{
	return R->cells + (k * R->G * R->L + col) * g->cb;
}

static void ring_open(ring *g, const cfg *c)
{
	memset(g, 0, sizeof *g);
	dvt_open(&g->t, c->nx, c->ny, c->nz, c->p, c->part, c->pad);
	dvt_open(&g->twin, c->nx, c->ny, c->nz, c->p, c->part, c->pad);
	g->cb = align_layout_cell_bytes(g->t.l);
	g->pu = calloc(c->p, sizeof *g->pu);
	g->msg = calloc(2 * (size_t)c->p, sizeof *g->msg);
	g->len = calloc(2 * (size_t)c->p, sizeof *g->len);
	assert_true(g->pu && g->msg && g->len);
	for (unsigned q = 0; q < c->p; q++)
		ref_open(g, q);
}

static void ring_close(ring *g)
{
	for (unsigned q = 0; q < g->t.p; q++) {
		free(g->pu[q].start);
		free(g->pu[q].slot_col);
		free(g->pu[q].cells);
		free(g->msg[2 * q]);
		free(g->msg[2 * q + 1]);
	}
	free(g->pu);
	free(g->msg);
	free(g->len);
	dvt_close(&g->t);
	dvt_close(&g->twin);
}

/* The message PU q's reference sends toward dir in round r. */
static void ref_pack(const ring *g, unsigned q, const int32_t *d, unsigned r, int dir,
                     unsigned char *out, size_t len)
{
	unsigned P = g->t.p, to = dir > 0 ? (q + 1) % P : (q + P - 1) % P;
	const ref *R = &g->pu[q], *T = &g->pu[to];
	size_t n = g->t.n, at = 0;
	for (size_t k = 0; k < n; k++) {
		if (dir > 0 ? d[k] < (int32_t)r : d[k] > -(int32_t)r)
			continue;
		for (size_t i = 0; i < T->G; i++, at += g->cb) {
			size_t slot = dir > 0 ? (T->start[i] + n - 1) % n : (T->start[i] + T->L) % n;
			assert_true(at + g->cb <= len);
			assert_int_not_equal(R->slot_col[slot], NONE);
			memcpy(out + at, ref_cell(g, R, k, R->slot_col[slot]), g->cb);
		}
	}
	assert_int_equal(at, len);
}

/* The old round: each moving plane's every group memmoved by one cell. */
static void ref_apply(ring *g, unsigned q, const int32_t *d, unsigned r,
                      const unsigned char *inl, const unsigned char *inr)
{
	ref *R = &g->pu[q];
	size_t span = (R->L - 1) * g->cb;
	for (size_t k = 0; k < g->t.n; k++) {
		int dir = d[k] >= (int32_t)r ? 1 : d[k] <= -(int32_t)r ? -1 : 0;
		for (size_t i = 0; dir && i < R->G; i++) {
			unsigned char *base = ref_cell(g, R, k, i * R->L);
			if (dir > 0) {
				memmove(base + g->cb, base, span);
				memcpy(base, inl, g->cb);
				inl += g->cb;
			} else {
				memmove(base, base + g->cb, span);
				memcpy(base + span, inr, g->cb);
				inr += g->cb;
			}
		}
	}
}

/* The old switch: each column's planes renumbered by the new plane axis,
 * read from the slab's frame before it changes. */
static void ref_switch(ring *g, unsigned q)
{
	ref *R = &g->pu[q];
	const align_slab *s = align_dvol_slab_c(g->t.d, q);
	size_t n = g->t.n;
	unsigned char *col = malloc(n * g->cb);
	assert_non_null(col);
	for (size_t c = 0; c < R->G * R->L; c++) {
		size_t slot = (R->start[c / R->L] + c % R->L) % n;
		for (size_t k = 0; k < n; k++) {
			size_t x, z;
			AOK(align_slab_cell_voxel(s, slot, k, &x, &z));
			size_t nk = align_sector_major(align_slab_sector(s)) == ALIGN_MAJOR_Z ? x : z;
			memcpy(col + nk * g->cb, ref_cell(g, R, k, c), g->cb);
		}
		for (size_t k = 0; k < n; k++)
			memcpy(ref_cell(g, R, k, c), col + k * g->cb, g->cb);
	}
	free(col);
}

/* Every cell the slab shows is the reference's (mid-step too). */
static void check_cells(const ring *g)
{
	for (unsigned q = 0; q < g->t.p; q++) {
		const align_slab *s = align_dvol_slab_c(g->t.d, q);
		const ref *R = &g->pu[q];
		for (size_t h = 0; h < align_slab_held(s); h++) {
			size_t slot = align_slab_held_slot(s, h);
			for (size_t k = 0; k < g->t.n; k++)
				if (memcmp(align_slab_cell(s, slot, k), ref_cell(g, R, k, R->slot_col[slot]), g->cb))
					fail_msg("PU %u slot %zu plane %zu differs mid-step", q, slot, k);
		}
	}
}

/* Outside a step, storage is byte for byte the reference's. */
static void check_storage(const ring *g)
{
	for (unsigned q = 0; q < g->t.p; q++) {
		size_t bytes;
		const align_slab *s = align_dvol_slab_c(g->t.d, q);
		const unsigned char *data = align__slab_data(s, &bytes);
		assert_false(align__slab_busy(s));
		assert_memory_equal(data, g->pu[q].cells, bytes);
	}
}

/* Run SHIFT step st by hand, round by round, against the reference. */
static void shift_step(ring *g, const align_plan *pl, size_t st)
{
	unsigned P = g->t.p, R = align_plan_step_rounds(pl, st);
	const int32_t *d = align_plan_shifts(pl, st);
	int neg = 0, pos = 0;
	for (size_t k = 0; k < g->t.n; k++) {
		neg |= d[k] < 0;
		pos |= d[k] > 0;
	}
	g->mixed += neg && pos;
	for (unsigned q = 0; q < P; q++)
		if (R > g->pu[q].L)
			g->max_d_over_len++;
	unsigned char *want = NULL;
	for (unsigned r = 1; r <= R; r++) {
		for (unsigned i = 0; i < 2 * P; i++) {
			align_slab *s = align_dvol_slab(g->t.d, i / 2);
			int dir = (i & 1) ? -1 : 1;
			g->len[i] = align_slab_round_bytes(s, pl, st, r, dir);
			g->msg[i] = realloc(g->msg[i], g->len[i] + 1);
			want = realloc(want, g->len[i] + 1);
			assert_true(g->msg[i] && want);
			AOK(align_slab_round_pack(s, pl, st, r, dir, g->msg[i], g->len[i]));
			ref_pack(g, i / 2, d, r, dir, want, g->len[i]);
			if (memcmp(g->msg[i], want, g->len[i]))
				fail_msg("step %zu round %u: PU %u's message toward %d differs", st, r,
				         i / 2, dir);
		}
		for (unsigned q = 0; q < P; q++) {
			unsigned left = (q + P - 1) % P, right = (q + 1) % P;
			align_slab *s = align_dvol_slab(g->t.d, q);
			/* A wrong length is refused and changes nothing. */
			assert_int_equal(align_slab_round_apply(s, pl, st, r, g->msg[2 * left],
			                                        g->len[2 * left] + 1, g->msg[2 * right + 1],
			                                        g->len[2 * right + 1]),
			                 ALIGN_EPROTO);
			AOK(align_slab_round_apply(s, pl, st, r, g->msg[2 * left], g->len[2 * left],
			                           g->msg[2 * right + 1], g->len[2 * right + 1]));
			ref_apply(g, q, d, r, g->msg[2 * left], g->msg[2 * right + 1]);
			/* Mid-step the columns are not in storage order: no renderer. */
			assert_null(align__slab_column(s, align_slab_held_slot(s, 0)));
		}
		check_cells(g);
	}
	free(want);
}

/* Execute a plan by hand; storage and frames are checked after each step. */
static void run_plan(ring *g, const align_plan *pl)
{
	for (unsigned q = 0; q < g->t.p; q++)
		AOK(align_slab_check_start(align_dvol_slab_c(g->t.d, q), pl));
	for (size_t st = 0; st < align_plan_steps(pl); st++) {
		int switching = align_plan_step_kind(pl, st) == ALIGN_STEP_SWITCH;
		if (!switching)
			shift_step(g, pl, st);
		for (unsigned q = 0; q < g->t.p; q++) {
			if (switching)
				ref_switch(g, q);
			AOK(align_slab_step_end(align_dvol_slab(g->t.d, q), pl, st));
		}
		check_storage(g);
		for (unsigned q = 0; q < g->t.p; q++) {
			const align_slab *s = align_dvol_slab_c(g->t.d, q);
			assert_non_null(align__slab_column(s, align_slab_held_slot(s, 0)));
		}
	}
	dvt_check_mapping(&g->t);
}

static void go(ring *g, double from, double to)
{
	align_plan *pl;
	AOK(align_plan_create_for(&pl, g->t.l, from, to, 0));
	run_plan(g, pl);
	/* align_dvol_execute() (on a ring of one: no messages) lands on the
	 * same storage. */
	AOK(align_dvol_execute(g->twin.d, pl, NULL));
	for (unsigned q = 0; q < g->t.p; q++) {
		size_t la, lb;
		const unsigned char *a = align__slab_data(align_dvol_slab_c(g->t.d, q), &la);
		const unsigned char *b = align__slab_data(align_dvol_slab_c(g->twin.d, q), &lb);
		assert_memory_equal(a, b, la);
	}
	align_plan_destroy(pl);
}

static void test_random_steps(void **state)
{
	(void)state;
	uint64_t seed = 31337;
	size_t over = 0, mixed = 0;
	for (size_t i = 0; i < NCFG; i++) {
		ring g;
		ring_open(&g, &cfgs[i]);
		double yaw = 0;
		for (int it = 0; it < 25; it++) {
			double to = 720 * tu_unit(&seed) - 360;
			go(&g, yaw, to);
			yaw = remainder(to, 360.0);
		}
		over += g.max_d_over_len;
		mixed += g.mixed;
		ring_close(&g);
	}
	/* The plans did cover what the ring buffers must get right. */
	assert_true(over > 0);
	assert_true(mixed > 0);
}

/* 40-degree jumps round the circle bring every byte of storage home. */
static void test_full_turn(void **state)
{
	(void)state;
	for (size_t i = 0; i < NCFG; i++) {
		ring g;
		ring_open(&g, &cfgs[i]);
		size_t bytes;
		const unsigned char *data = align__slab_data(align_dvol_slab_c(g.t.d, 0), &bytes);
		unsigned char *home = malloc(bytes);
		assert_non_null(home);
		memcpy(home, data, bytes);
		for (int deg = 0; deg < 360; deg += 40)
			go(&g, deg, deg + 40 > 360 ? 360 : deg + 40);
		assert_memory_equal(align__slab_data(align_dvol_slab_c(g.t.d, 0), &bytes), home, bytes);
		free(home);
		ring_close(&g);
	}
}

/* A reset in the middle of a step leaves plain storage: a reload and a
 * plan then land where a fresh volume does. */
static void test_reset_mid_step(void **state)
{
	(void)state;
	for (size_t i = 0; i < NCFG; i++) {
		dvt a, b;
		dvt_open(&a, cfgs[i].nx, cfgs[i].ny, cfgs[i].nz, cfgs[i].p, cfgs[i].part, cfgs[i].pad);
		dvt_open(&b, cfgs[i].nx, cfgs[i].ny, cfgs[i].nz, cfgs[i].p, cfgs[i].part, cfgs[i].pad);
		align_plan *pl;
		AOK(align_plan_create_for(&pl, a.l, 0, 30, 0));
		int moves = align_plan_steps(pl) && align_plan_step_kind(pl, 0) == ALIGN_STEP_SHIFT &&
		            align_plan_step_rounds(pl, 0);
		/* Leave every slab a round into the step (heads moved), then reload. */
		for (unsigned q = 0; moves && q < a.p; q++) {
			align_slab *s = align_dvol_slab(a.d, q);
			size_t bl = align_slab_round_bytes(align_dvol_slab(a.d, (q + a.p - 1) % a.p), pl, 0, 1, 1);
			size_t br = align_slab_round_bytes(align_dvol_slab(a.d, (q + 1) % a.p), pl, 0, 1, -1);
			unsigned char *m = calloc(bl + br + 1, 1);
			assert_non_null(m);
			AOK(align_slab_round_apply(s, pl, 0, 1, m, bl, m + bl, br));
			assert_true(align__slab_busy(s));
			free(m);
		}
		align_plan_destroy(pl);
		size_t count = cfgs[i].nx * cfgs[i].ny * cfgs[i].nz;
		uint32_t *v = malloc(count * sizeof *v);
		assert_non_null(v);
		for (size_t j = 0; j < count; j++)
			v[j] = (uint32_t)j + 1;
		AOK(align_dvol_load(a.d, v, count * sizeof *v));
		free(v);
		AOK(align_dvol_align(a.d, 50, 0, NULL));
		AOK(align_dvol_align(b.d, 50, 0, NULL));
		dvt_assert_same(&a, &b);
		for (unsigned q = 0; q < a.p; q++) {
			size_t la, lb;
			const unsigned char *da = align__slab_data(align_dvol_slab_c(a.d, q), &la);
			const unsigned char *db = align__slab_data(align_dvol_slab_c(b.d, q), &lb);
			assert_memory_equal(da, db, la);
		}
		dvt_close(&a);
		dvt_close(&b);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_random_steps),
		cmocka_unit_test(test_full_turn),
		cmocka_unit_test(test_reset_mid_step),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
