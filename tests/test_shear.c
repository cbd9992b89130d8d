/*
 * Plans executed on simulated rings: every shear is a permutation, every
 * path to an angle lands on the same bits, and rays end up local.
 */
#include <math.h>
#include "dvtest.h"

/* 2-D (ny = 1) and 3-D, slab and cyclic, p dividing n or not, pads, nx != nz. */
static const cfg cfgs[] = {
	{16, 1, 16, 1, ALIGN_PART_SLAB, 0},  {16, 1, 16, 4, ALIGN_PART_SLAB, 0},
	{17, 3, 17, 5, ALIGN_PART_SLAB, 1},  {12, 2, 12, 12, ALIGN_PART_SLAB, 2},
	{16, 2, 16, 3, ALIGN_PART_CYCLIC, 0}, {15, 1, 15, 4, ALIGN_PART_CYCLIC, 2},
	{20, 2, 11, 3, ALIGN_PART_SLAB, 2},  {9, 3, 14, 2, ALIGN_PART_SLAB, 1},
	{10, 1, 7, 7, ALIGN_PART_CYCLIC, 1}, {13, 2, 13, 2, ALIGN_PART_SLAB, 3},
	{11, 2, 11, 5, ALIGN_PART_CYCLIC, 3},
};
#define NCFG (sizeof cfgs / sizeof cfgs[0])

static void open_cfg(dvt *t, const cfg *c)
{
	dvt_open(t, c->nx, c->ny, c->nz, c->p, c->part, c->pad);
}

static void test_plan_then_inverse_restores(void **state)
{
	(void)state;
	uint64_t seed = 7;
	for (size_t i = 0; i < NCFG; i++) {
		dvt a, b;
		open_cfg(&a, &cfgs[i]);
		open_cfg(&b, &cfgs[i]);
		for (int it = 0; it < 6; it++) {
			double from = 720 * tu_unit(&seed) - 360, to = 720 * tu_unit(&seed) - 360;
			AOK(align_dvol_align(a.d, from, 0, NULL));
			AOK(align_dvol_align(b.d, from, 0, NULL));
			align_plan *p, *inv;
			AOK(align_plan_create_for(&p, a.l, from, to, 0));
			AOK(align_plan_inverse(&inv, p));
			AOK(align_dvol_execute(a.d, p, NULL));
			dvt_check_mapping(&a);
			AOK(align_dvol_execute(a.d, inv, NULL));
			dvt_assert_same(&a, &b);
			align_plan_destroy(p);
			align_plan_destroy(inv);
		}
		dvt_close(&a);
		dvt_close(&b);
	}
}

/* Align a fresh volume straight from the initial state. */
static void direct(dvt *t, const cfg *c, double yaw)
{
	open_cfg(t, c);
	AOK(align_dvol_align(t->d, yaw, 0, NULL));
}

static void test_full_turn_in_degrees(void **state)
{
	(void)state;
	for (size_t i = 0; i < NCFG; i++) {
		dvt a, init;
		open_cfg(&a, &cfgs[i]);
		open_cfg(&init, &cfgs[i]);
		for (int deg = 1; deg <= 360; deg++) {
			AOK(align_dvol_align(a.d, deg, 0, NULL));
			if (deg % 45 == 0 || deg % 45 == 1 || deg % 45 == 44) {
				dvt_check_mapping(&a);
				dvt d;
				direct(&d, &cfgs[i], deg);
				dvt_assert_same(&a, &d);
				dvt_close(&d);
			}
		}
		dvt_assert_same(&a, &init); /* 360 is 0: bit for bit */
		dvt_close(&a);
		dvt_close(&init);
	}
}

static void test_random_walk(void **state)
{
	(void)state;
	static const cfg walks[] = {
		{16, 2, 16, 4, ALIGN_PART_SLAB, 2},
		{13, 1, 9, 3, ALIGN_PART_CYCLIC, 1},
	};
	uint64_t seed = 2026;
	for (size_t i = 0; i < 2; i++) {
		dvt a, init;
		open_cfg(&a, &walks[i]);
		open_cfg(&init, &walks[i]);
		double yaw = 0;
		for (int it = 0; it < 10000; it++) {
			double u = tu_unit(&seed), step;
			if (u < 0.25)
				step = (tu_unit(&seed) - 0.5) * 2e-6;     /* below 1e-6 degrees */
			else if (u < 0.5)
				step = tu_unit(&seed) < 0.5 ? 10 : -10;   /* 10-degree steps */
			else if (u < 0.75) {                            /* onto, across, off a boundary */
				double b = 45 + 90 * (double)(tu_rand(&seed) % 4);
				double off[] = {0, 1e-9, -1e-9, 0.5, -0.5, 1e-13};
				step = b + off[tu_rand(&seed) % 6] - remainder(yaw, 360.0);
			} else
				step = (tu_unit(&seed) - 0.5) * 4;
			yaw += step;
			AOK(align_dvol_align(a.d, yaw, 0, NULL));
			if (it % 1000 == 0)
				dvt_check_mapping(&a);
		}
		dvt_check_mapping(&a);
		dvt d;
		direct(&d, &walks[i], yaw);
		dvt_assert_same(&a, &d);
		dvt_close(&d);
		AOK(align_dvol_align(a.d, 360, 0, NULL));
		dvt_assert_same(&a, &init);
		dvt_close(&a);
		dvt_close(&init);
	}
}

/* Every PU keeps its cell count, the owned cells of all PUs are a
 * permutation of the torus, and for a cube every PU keeps exactly as many
 * voxels as it started with. */
static void test_balanced_permutation(void **state)
{
	(void)state;
	double yaws[] = {0, 17, 44.5, 45, 60, 135, 200, 300, -1e-12};
	for (size_t i = 0; i < NCFG; i++) {
		for (size_t a = 0; a < sizeof yaws / sizeof yaws[0]; a++) {
			dvt t;
			direct(&t, &cfgs[i], yaws[a]);
			size_t total = t.nx * t.ny * t.nz;
			unsigned char *seen = calloc(total + 1, 1);
			assert_non_null(seen);
			for (unsigned q = 0; q < t.p; q++) {
				const align_slab *s = align_dvol_slab_c(t.d, q);
				size_t owned = align_layout_owned(t.l, q), real = 0;
				for (size_t h = 0; h < owned; h++)
					for (size_t k = 0; k < t.n; k++) {
						const uint32_t *c = align_slab_cell(s, align_slab_held_slot(s, h), k);
						for (size_t y = 0; y < t.ny; y++) {
							if (c[y] == 0)
								continue;
							assert_int_equal(seen[c[y]], 0);
							seen[c[y]] = 1;
							real++;
						}
					}
				if (t.nx == t.nz && t.n == t.nx)
					assert_int_equal(real, owned * t.n * t.ny);
			}
			for (size_t v = 1; v <= total; v++)
				assert_int_equal(seen[v], 1);
			free(seen);
			dvt_close(&t);
		}
	}
}

/*
 * Independent of the library's frames: walk each discrete ray at the angle
 * with long double arithmetic, major axis chosen from |tan|, and check all
 * its voxels sit in one slot of one PU.
 */
static void check_rays_local(const dvt *t, double yaw)
{
	size_t cells = t->nx * t->nz;
	long *where = malloc(cells * sizeof *where);
	assert_non_null(where);
	for (unsigned q = 0; q < t->p; q++) {
		const align_slab *s = align_dvol_slab_c(t->d, q);
		for (size_t h = 0; h < align_layout_owned(t->l, q); h++) {
			size_t slot = align_slab_held_slot(s, h);
			for (size_t k = 0; k < t->n; k++) {
				uint32_t id = *(const uint32_t *)align_slab_cell(s, slot, k);
				if (id) /* the cell's y = 0 voxel: id - 1 = x + nx*ny*z */
					where[(id - 1) % t->nx + t->nx * ((id - 1) / (t->nx * t->ny))] = (long)slot;
			}
		}
	}
	long double r = remainderl((long double)yaw, 360.0L);
	long double rad = r * 3.14159265358979323846264338327950288L / 180.0L;
	long double ta = fabsl(r) == 45 || fabsl(r) == 135 ? (r == 45 || r == -135 ? 1 : -1) : tanl(rad);
	int zmajor = fabsl(ta) <= 1;
	long double slope = zmajor ? ta : 1 / ta;
	size_t along = zmajor ? t->nz : t->nx, across = zmajor ? t->nx : t->nz;
	long double c = ((long double)along - 1) / 2;
	for (long x0 = -(long)t->n; x0 < 2 * (long)t->n; x0++) {
		long slot = -1;
		for (size_t k = 0; k < along; k++) {
			long u = x0 + (long)floorl(((long double)k - c) * slope + 0.5L);
			if (u < 0 || u >= (long)across)
				continue;
			size_t x = zmajor ? (size_t)u : k, z = zmajor ? k : (size_t)u;
			long w = where[x + t->nx * z];
			if (slot < 0)
				slot = w;
			else if (w != slot)
				fail_msg("yaw %g: ray %ld leaves slot %ld for %ld at plane %zu", yaw, x0,
				         slot, w, k);
		}
	}
	free(where);
}

static void test_rays_are_local(void **state)
{
	(void)state;
	double yaws[] = {0, 1, 13, 30, 44, 45, 46, 89, 90, 91, 134, 135, 136, 180,
	                 210, 225, 250, 270, 300, 315, 330, 359.5, -30, 45 + 1e-12,
	                 45 - 1e-12};
	for (size_t i = 0; i < NCFG; i++)
		for (size_t a = 0; a < sizeof yaws / sizeof yaws[0]; a++) {
			dvt t;
			open_cfg(&t, &cfgs[i]);
			/* Incrementally in 7-degree steps, then to the angle. */
			for (double y = 0; y < yaws[a]; y += 7)
				AOK(align_dvol_align(t.d, y, 0, NULL));
			AOK(align_dvol_align(t.d, yaws[a], 0, NULL));
			check_rays_local(&t, yaws[a]);
			dvt_close(&t);
		}
}

static int cmp_u32(const void *a, const void *b)
{
	uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
	return (x > y) - (x < y);
}

/* The multiset of voxels on every PU is the same in both frames at each
 * boundary, whichever side the volume came from; only the order differs. */
static void test_switch_both_sides(void **state)
{
	(void)state;
	double bounds[] = {45, 135, 225, 315};
	for (size_t i = 0; i < NCFG; i++)
		for (size_t b = 0; b < 4; b++) {
			dvt z, x;
			open_cfg(&z, &cfgs[i]);
			open_cfg(&x, &cfgs[i]);
			AOK(align_dvol_align(z.d, bounds[b] - 3, 0, NULL));
			AOK(align_dvol_align(z.d, bounds[b], 0, NULL));
			AOK(align_dvol_align(x.d, bounds[b] + 3, 0, NULL));
			AOK(align_dvol_align(x.d, bounds[b], ALIGN_TO_ALT, NULL));
			assert_int_equal(align_slab_sector(align_dvol_slab_c(z.d, 0)) & 1, 0);
			assert_int_equal(align_slab_sector(align_dvol_slab_c(x.d, 0)) & 1, 1);
			dvt_check_mapping(&z);
			dvt_check_mapping(&x);
			for (unsigned q = 0; q < z.p; q++) {
				const align_slab *sz = align_dvol_slab_c(z.d, q), *sx = align_dvol_slab_c(x.d, q);
				for (size_t h = 0; h < align_slab_held(sz); h++) {
					size_t slot = align_slab_held_slot(sz, h);
					/* The same voxels, compared as sorted sets. */
					uint32_t *ids[2];
					ids[0] = malloc(z.n * z.ny * sizeof(uint32_t));
					ids[1] = malloc(z.n * z.ny * sizeof(uint32_t));
					assert_true(ids[0] && ids[1]);
					for (size_t k = 0; k < z.n; k++) {
						memcpy(ids[0] + k * z.ny, align_slab_cell(sz, slot, k), z.ny * 4);
						memcpy(ids[1] + k * z.ny, align_slab_cell(sx, slot, k), z.ny * 4);
					}
					qsort(ids[0], z.n * z.ny, 4, cmp_u32);
					qsort(ids[1], z.n * z.ny, 4, cmp_u32);
					assert_memory_equal(ids[0], ids[1], z.n * z.ny * 4);
					free(ids[0]);
					free(ids[1]);
				}
			}
			/* Leaving through the other frame still lands on the same bits. */
			AOK(align_dvol_align(z.d, bounds[b] + 20, 0, NULL));
			AOK(align_dvol_align(x.d, bounds[b] + 20, 0, NULL));
			dvt_assert_same(&z, &x);
			dvt_close(&z);
			dvt_close(&x);
		}
}

/* The accounting a plan predicts is what the ring measured. */
static void test_accounting_matches(void **state)
{
	(void)state;
	uint64_t seed = 99;
	for (size_t i = 0; i < NCFG; i++) {
		dvt t;
		open_cfg(&t, &cfgs[i]);
		double yaw = 0;
		for (int it = 0; it < 12; it++) {
			double to = yaw + (tu_unit(&seed) - 0.3) * 100;
			align_plan *p;
			AOK(align_plan_create_for(&p, t.l, yaw, to, 0));
			align_stats model, measured;
			AOK(align_plan_count(p, t.l, &model));
			AOK(align_dvol_execute(t.d, p, &measured));
			assert_memory_equal(&model, &measured, sizeof model);
			if (t.p > 1 && model.unit_shifts)
				assert_true(model.bytes_moved > 0);
			if (t.p == 1)
				assert_int_equal(model.bytes_moved, 0);
			/* Every plane that moves reaches every PU once per unit. */
			assert_int_equal(model.voxels_moved,
			                 t.p == 1 ? 0 : model.unit_shifts * t.ny *
			                 (cfgs[i].part == ALIGN_PART_SLAB ? t.p : t.n));
			align_plan_destroy(p);
			yaw = remainder(to, 360.0);
		}
		dvt_close(&t);
	}
}

static void test_hard_inputs(void **state)
{
	(void)state;
	align_layout *l = NULL;
	align_layout_desc d = {8, 8, 8, 4, 9, ALIGN_PART_SLAB, 0};
	assert_int_equal(align_layout_create(&l, &d), ALIGN_ENODES); /* p > nx */
	d.nodes = 0;
	assert_int_equal(align_layout_create(&l, &d), ALIGN_ENODES);
	d.nodes = 2;
	d.nx = 0;
	assert_int_equal(align_layout_create(&l, &d), ALIGN_EDIMS);
	d.nx = d.ny = d.nz = (size_t)1 << 30;
	assert_int_equal(align_layout_create(&l, &d), ALIGN_EOVERFLOW);
	d.nx = d.nz = 8;
	d.ny = 8;
	d.pad = 4;
	assert_int_equal(align_layout_create(&l, &d), ALIGN_EINVAL);
	d.pad = 0;
	d.voxel_bytes = 3;
	assert_int_equal(align_layout_create(&l, &d), ALIGN_EINVAL);
	assert_null(l);

	align_plan *p = NULL;
	assert_int_equal(align_plan_create(&p, 8, 8, 8, 0, NAN, 0), ALIGN_EANGLE);
	assert_int_equal(align_plan_create(&p, 8, 8, 8, INFINITY, 0, 0), ALIGN_EANGLE);
	assert_int_equal(align_plan_create(&p, 8, 8, 8, 0, -INFINITY, 0), ALIGN_EANGLE);
	assert_int_equal(align_plan_create(&p, 8, 9, 8, 0, 1, 0), ALIGN_EINVAL);
	assert_int_equal(align_plan_create(&p, 8, 8, 8, 0, 1, 4), ALIGN_EINVAL);
	assert_null(p);

	/* A rejected angle leaves the volume as it was and usable. */
	dvt t, ref;
	dvt_open(&t, 10, 2, 10, 3, ALIGN_PART_SLAB, 1);
	dvt_open(&ref, 10, 2, 10, 3, ALIGN_PART_SLAB, 1);
	AOK(align_dvol_align(t.d, 30, 0, NULL));
	AOK(align_dvol_align(ref.d, 30, 0, NULL));
	assert_int_equal(align_dvol_align(t.d, NAN, 0, NULL), ALIGN_EANGLE);
	assert_int_equal(align_dvol_align(t.d, INFINITY, 0, NULL), ALIGN_EANGLE);
	dvt_assert_same(&t, &ref);
	/* A plan from another state is refused, nothing moves. */
	AOK(align_plan_create_for(&p, t.l, 0, 10, 0));
	assert_int_equal(align_dvol_execute(t.d, p, NULL), ALIGN_ESTATE);
	align_plan_destroy(p);
	dvt_assert_same(&t, &ref);
	/* Angles far from [0, 360) reduce exactly. */
	double odd[] = {-720, 1e9, -1e9, 90, 45, -45, 45 + 1e-12, -45 - 1e-12, 1e-300};
	for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++) {
		dvt a, b;
		AOK(align_dvol_align(t.d, odd[i], 0, NULL));
		dvt_check_mapping(&t);
		direct(&a, &(cfg){10, 2, 10, 3, ALIGN_PART_SLAB, 1}, remainder(odd[i], 360.0));
		dvt_open(&b, 10, 2, 10, 3, ALIGN_PART_SLAB, 1);
		AOK(align_dvol_align(b.d, odd[i], 0, NULL));
		dvt_assert_same(&t, &a);
		dvt_assert_same(&t, &b);
		dvt_close(&a);
		dvt_close(&b);
	}
	dvt_close(&t);
	dvt_close(&ref);

	/* N = 1, and p = nx with the thickest pads. */
	dvt one;
	dvt_open(&one, 1, 1, 1, 1, ALIGN_PART_SLAB, 2);
	for (int deg = 0; deg <= 360; deg += 15)
		AOK(align_dvol_align(one.d, deg, 0, NULL));
	dvt_check_mapping(&one);
	dvt_close(&one);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_plan_then_inverse_restores),
		cmocka_unit_test(test_full_turn_in_degrees),
		cmocka_unit_test(test_random_walk),
		cmocka_unit_test(test_balanced_permutation),
		cmocka_unit_test(test_rays_are_local),
		cmocka_unit_test(test_switch_both_sides),
		cmocka_unit_test(test_accounting_matches),
		cmocka_unit_test(test_hard_inputs),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
