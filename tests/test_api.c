/*
 * Defects found by calling the library through its public header as a
 * stranger would: a dvol executing a plan of its own must know where it
 * ended, and step indices near SIZE_MAX must not wrap the range checks.
 */
#include "dvtest.h"

/* After align_dvol_execute() the dvol is at the plan's end: its yaw says
 * so and align_dvol_align() goes on from there, to the same bits as a
 * dvol that only ever aligned. */
static void test_execute_then_align(void **state)
{
	(void)state;
	dvt a, b;
	dvt_open(&a, 14, 3, 11, 3, ALIGN_PART_SLAB, 1);
	dvt_open(&b, 14, 3, 11, 3, ALIGN_PART_SLAB, 1);
	align_plan *p, *inv;
	AOK(align_plan_create_for(&p, a.l, 0, 100, 0));
	AOK(align_dvol_execute(a.d, p, NULL));
	assert_true(align_dvol_yaw(a.d) == 100);
	AOK(align_dvol_align(a.d, 130, 0, NULL));
	AOK(align_dvol_align(b.d, 130, 0, NULL));
	dvt_assert_same(&a, &b);
	dvt_check_mapping(&a);
	/* Back through an inverse plan, and on from its end. */
	align_plan_destroy(p);
	AOK(align_plan_create_for(&p, a.l, 0, 130, 0));
	AOK(align_plan_inverse(&inv, p));
	AOK(align_dvol_execute(a.d, inv, NULL));
	assert_true(align_dvol_yaw(a.d) == 0);
	AOK(align_dvol_align(a.d, -20, 0, NULL));
	AOK(align_dvol_align(b.d, -20, 0, NULL));
	dvt_assert_same(&a, &b);
	/* A plan ending at a boundary in the x-major frame, then on. */
	align_plan_destroy(p);
	AOK(align_plan_create_for(&p, a.l, -20, 45, ALIGN_TO_ALT));
	AOK(align_dvol_execute(a.d, p, NULL));
	AOK(align_dvol_align(b.d, 45, ALIGN_TO_ALT, NULL));
	AOK(align_dvol_align(a.d, 50, 0, NULL));
	AOK(align_dvol_align(b.d, 50, 0, NULL));
	dvt_assert_same(&a, &b);
	/* A failed execution (wrong start state) changes nothing. */
	assert_int_equal(align_dvol_execute(a.d, inv, NULL), ALIGN_ESTATE);
	assert_true(align_dvol_yaw(a.d) == 50);
	align_plan_destroy(inv);
	align_plan_destroy(p);
	dvt_close(&a);
	dvt_close(&b);
}

/* Step indices past the end, SIZE_MAX and SIZE_MAX - 1 among them, are
 * refused everywhere, never read. */
static void test_step_index_range(void **state)
{
	(void)state;
	dvt t;
	dvt_open(&t, 12, 2, 12, 2, ALIGN_PART_SLAB, 1);
	align_plan *p, *none;
	AOK(align_plan_create_for(&p, t.l, 0, 100, 0));
	AOK(align_plan_create_for(&none, t.l, 0, 0, 0));
	assert_int_equal(align_plan_steps(none), 0);
	align_slab *s = align_dvol_slab(t.d, 0);
	unsigned char buf[64];
	const size_t bad[] = {SIZE_MAX, SIZE_MAX - 1, align_plan_steps(p), 1000};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		size_t st = bad[i];
		for (int j = 0; j < 2; j++) {
			const align_plan *q = j ? none : p;
			assert_int_equal(align_plan_step_kind(q, st), ALIGN_EINVAL);
			assert_null(align_plan_shifts(q, st));
			assert_int_equal(align_plan_step_rounds(q, st), 0);
			assert_int_equal(align_slab_round_bytes(s, q, st, 1, 1), 0);
			assert_int_equal(align_slab_round_bytes(s, q, st, 1, -1), 0);
			assert_int_equal(align_slab_round_pack(s, q, st, 1, 1, buf, 0), ALIGN_EINVAL);
			assert_int_equal(align_slab_round_apply(s, q, st, 1, NULL, 0, NULL, 0),
			                 ALIGN_EINVAL);
			assert_int_equal(align_slab_step_end(s, q, st), ALIGN_EINVAL);
		}
	}
	/* Nothing changed: the real plan still runs. */
	assert_int_equal(align_plan_end_sector(none), align_plan_start_sector(none));
	AOK(align_dvol_execute(t.d, p, NULL));
	dvt_check_mapping(&t);
	align_plan_destroy(none);
	align_plan_destroy(p);
	dvt_close(&t);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_execute_then_align),
		cmocka_unit_test(test_step_index_range),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
