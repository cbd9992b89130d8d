/*
 * The paper's Table 1 (Cohen-Or and Fleishman), reproduced from our plans:
 * average unit shifts within 3%, long shifts within 8%, maximum shift
 * within 1, for N = 128, 256 and steps of 1, 2, 5, 10 degrees over 0..45.
 */
#include <math.h>
#include "testutil.h"

static const struct { double step; size_t n; double unit, lng; unsigned max; } paper[] = {
	{1, 128, 89, 75, 3},     {1, 256, 356, 203, 5},
	{2, 128, 172, 99, 5},    {2, 256, 684, 222, 8},
	{5, 128, 409, 106, 11},  {5, 256, 1648, 222, 21},
	{10, 128, 678, 98, 16},  {10, 256, 2739, 201, 33},
};

static void test_table1(void **state)
{
	(void)state;
	for (size_t i = 0; i < sizeof paper / sizeof paper[0]; i++) {
		align_rotation_cost c;
		AOK(align_model_rotation(paper[i].n, 0, 45, paper[i].step, &c));
		print_message("step %2g N %3zu: unit %7.1f (paper %4g)  long %6.1f (paper %3g)"
		              "  max %2u (paper %2u)  rounds %5.2f\n",
		              paper[i].step, paper[i].n, c.unit_shifts, paper[i].unit,
		              c.long_shifts, paper[i].lng, c.total.max_shift, paper[i].max,
		              c.ring_rounds);
		assert_true(fabs(c.unit_shifts - paper[i].unit) <= 0.03 * paper[i].unit);
		assert_true(fabs(c.long_shifts - paper[i].lng) <= 0.08 * paper[i].lng);
		assert_true(abs((int)c.total.max_shift - (int)paper[i].max) <= 1);
		/* Rounds batch every plane's unit shifts: never more rounds than
		 * long shifts, and at least one round per step that moves. */
		assert_true(c.ring_rounds <= c.long_shifts);
		assert_true(c.total.ring_rounds >= c.angles - 1);
	}
}

/* The averages count the start angle: 1-degree steps visit 46 angles and
 * 10-degree steps stop at 40. */
static void test_angles_visited(void **state)
{
	(void)state;
	align_rotation_cost c;
	AOK(align_model_rotation(64, 0, 45, 1, &c));
	assert_int_equal(c.angles, 46);
	AOK(align_model_rotation(64, 0, 45, 10, &c));
	assert_int_equal(c.angles, 5);
	AOK(align_model_rotation(64, 0, 45, 0.1, &c));
	assert_int_equal(c.angles, 451);
	/* Unit shifts telescope: each plane ends |P_end[k]| from where it began. */
	int32_t P[64];
	double s;
	AOK(align_yaw_sector(40, NULL, &s));
	AOK(align_pattern(64, 64, s, P));
	uint64_t sum = 0;
	for (int k = 0; k < 64; k++)
		sum += (uint64_t)abs(P[k]);
	AOK(align_model_rotation(64, 0, 45, 10, &c));
	assert_int_equal(c.total.unit_shifts, sum);
	assert_int_equal(align_model_rotation(64, 0, 45, 0, &c), ALIGN_EINVAL);
	assert_int_equal(align_model_rotation(64, 0, NAN, 1, &c), ALIGN_EANGLE);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_table1),
		cmocka_unit_test(test_angles_visited),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
