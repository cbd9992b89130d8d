/*
 * The paper's comparison (Section 7, Figures 8-10) and non-destructiveness:
 * exact counts of the three models on cases small enough to work by hand,
 * the paper's qualitative claims as assertions, and the RMSE experiment.
 */
#include <math.h>
#include "testutil.h"

static align_stats cost(int algo, size_t n, unsigned p, double from, double to)
{
	align_stats st;
	AOK(align_model_step(algo, n, p, from, to, &st));
	return st;
}

/*
 * N = 4, c = 1.5, 45 degrees, every count by hand.
 *
 * Alignment 0 -> 45: P = k - 1 = (-1, 0, 1, 2), so planes move d = (1, 0,
 * -1, -2): 4 unit shifts, 3 long, 2 rounds.  Round 1 moves planes 0 (right)
 * and 2, 3 (left), round 2 plane 3.  On 4 PUs each plane-slot move crosses a
 * link with ny = 4 voxels: 4 * 4 * 4 = 64 voxels; messages: round 1 both
 * ways on 4 PUs (8), round 2 one way (4) = 12.  On 2 PUs a plane moved one
 * slot crosses the 2 slab boundaries: 4 * 2 * 4 = 32.
 *
 * Three-pass shear at 45: u(x) = round(tan(22.5)(x - 1.5)) = (-1, 0, 0, 1),
 * so the intermediate's rows z = -1..4 hold 1, 3, 4, 4, 3, 1 columns
 * (x = 0 | 0-2 | 0-3 | 0-3 | 1-3 | 3), and s(z) = round(-sin45 (z - 1.5)) =
 * (2, 1, 0, 0, -1, -2).  Unit shifts 2+1+1+2 = 6, long 4, max 2, rounds 2.
 * On 4 PUs the column-hops are 1*2 + 3*1 + 3*1 + 1*2 = 10: 40 voxels;
 * messages: 2 rounds, both ways, 4 PUs = 16.  On 2 PUs (boundaries at
 * positions 0 and 2 mod 4) each moving row crosses position 2 exactly once
 * (0->2; 1->2; 2->1; 3->1): 4 column crossings, 16 voxels, 8 messages.
 * Local: the two z-passes, 2 * 64, plus on 2 PUs the 6 hops that stayed
 * inside a slab, 6 * 4.
 *
 * Line drawing at 45: the same pattern steps at planes 0-1, 1-2, 2-3: 3
 * rounds; each moves a ray across the 3 non-wrap links per y: 3 * 3 * 4 = 36
 * accumulators, 9 messages, 16 bytes each.  On 2 PUs one link: 12.
 */
static void test_hand_n4(void **state)
{
	(void)state;
	align_stats a = cost(ALIGN_ALGO_ALIGN, 4, 4, 0, 45);
	assert_int_equal(a.unit_shifts, 4);
	assert_int_equal(a.long_shifts, 3);
	assert_int_equal(a.ring_rounds, 2);
	assert_int_equal(a.voxels_moved, 64);
	assert_int_equal(a.messages, 12);
	assert_int_equal(cost(ALIGN_ALGO_ALIGN, 4, 2, 0, 45).voxels_moved, 32);

	align_stats s = cost(ALIGN_ALGO_SHEAR3, 4, 4, 0, 45);
	assert_int_equal(s.unit_shifts, 6);
	assert_int_equal(s.long_shifts, 4);
	assert_int_equal(s.max_shift, 2);
	assert_int_equal(s.ring_rounds, 2);
	assert_int_equal(s.voxels_moved, 40);
	assert_int_equal(s.bytes_moved, 40);
	assert_int_equal(s.messages, 16);
	assert_int_equal(s.voxels_local, 128);
	s = cost(ALIGN_ALGO_SHEAR3, 4, 2, 0, 45);
	assert_int_equal(s.voxels_moved, 16);
	assert_int_equal(s.messages, 8);
	assert_int_equal(s.voxels_local, 128 + 24);

	align_stats l = cost(ALIGN_ALGO_LINE, 4, 4, 0, 45);
	assert_int_equal(l.ring_rounds, 3);
	assert_int_equal(l.unit_shifts, 3);
	assert_int_equal(l.max_shift, 1);
	assert_int_equal(l.voxels_moved, 36);
	assert_int_equal(l.messages, 9);
	assert_int_equal(l.bytes_moved, 36 * ALIGN_MODEL_RAY_BYTES);
	assert_int_equal(cost(ALIGN_ALGO_LINE, 4, 2, 0, 45).voxels_moved, 12);

	/* At 0 degrees nothing moves, whoever moves it. */
	for (int g = 0; g < ALIGN_ALGO_COUNT; g++) {
		align_stats z = cost(g, 4, 4, 0, 0);
		assert_int_equal(z.voxels_moved + z.ring_rounds + z.unit_shifts, 0);
	}
}

/*
 * N = 8, c = 3.5, 10 degrees: (k - 3.5) tan 10 = (-0.62, -0.44, -0.26,
 * -0.09, 0.09, 0.26, 0.44, 0.62), so P = (-1, 0, 0, 0, 0, 0, 0, 1).
 * Alignment 0 -> 10 moves planes 0 and 7 one slot: 2 unit shifts, 1 round,
 * 2 * 8 * 8 = 128 voxels on 8 PUs, 2 * 2 * 8 = 32 on 2; messages 2 * 8.
 * Line drawing steps twice: 2 rounds of 7 links * 8 rays = 112; on 2 PUs
 * 2 * 1 * 8 = 16.  At 45 it steps 7 times: 7 * 7 * 8 = 392.
 * Alignment 0 -> 1 moves nothing: 3.5 tan 1 = 0.06 rounds to 0.
 */
static void test_hand_n8(void **state)
{
	(void)state;
	align_stats a = cost(ALIGN_ALGO_ALIGN, 8, 8, 0, 10);
	assert_int_equal(a.unit_shifts, 2);
	assert_int_equal(a.ring_rounds, 1);
	assert_int_equal(a.voxels_moved, 128);
	assert_int_equal(a.messages, 16);
	assert_int_equal(cost(ALIGN_ALGO_ALIGN, 8, 2, 0, 10).voxels_moved, 32);
	assert_int_equal(cost(ALIGN_ALGO_ALIGN, 8, 8, 0, 1).voxels_moved, 0);

	align_stats l = cost(ALIGN_ALGO_LINE, 8, 8, 0, 10);
	assert_int_equal(l.ring_rounds, 2);
	assert_int_equal(l.voxels_moved, 112);
	assert_int_equal(cost(ALIGN_ALGO_LINE, 8, 2, 0, 10).voxels_moved, 16);
	assert_int_equal(cost(ALIGN_ALGO_LINE, 8, 8, 0, 45).voxels_moved, 392);
}

/* Alignment's numbers are the library's own: what a dvol really moves. */
static void test_align_is_measured(void **state)
{
	(void)state;
	size_t n = 16;
	align_layout_desc desc = {n, n, n, 1, 4, ALIGN_PART_SLAB, 0};
	align_layout *l;
	align_dvol *d;
	AOK(align_layout_create(&l, &desc));
	AOK(align_dvol_create(&d, l));
	unsigned char *v = calloc(n * n * n, 1);
	assert_non_null(v);
	AOK(align_dvol_load(d, v, n * n * n));
	for (int a = 5; a <= 45; a += 5) {
		align_stats got, want = cost(ALIGN_ALGO_ALIGN, n, 4, a - 5, a);
		AOK(align_dvol_align(d, a, 0, &got));
		assert_memory_equal(&got, &want, sizeof got);
	}
	free(v);
	align_dvol_destroy(d);
	align_layout_destroy(l);
}

/*
 * Figure 10: alignment's per-step load is flat.  Unit shifts per 1-degree
 * step are about (N^2 / 4) * (tan(a) - tan(a - 1)), which grows as
 * 1/cos^2(a): by a factor 2 from 1 to 45 degrees, plus a few planes of
 * rounding (~8% at N = 128).  Bound: max/min <= 2.5.  The baselines over
 * the same angles grow by 40x and more (sin and tan of 45 against 1).
 */
static void test_align_flat(void **state)
{
	(void)state;
	size_t n = 128;
	double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {0, 0, 0};
	for (int a = 1; a <= 45; a++)
		for (int g = 0; g < ALIGN_ALGO_COUNT; g++) {
			align_stats st = cost(g, n, (unsigned)n, a - 1, a);
			double v = (double)st.voxels_moved;
			if (g == ALIGN_ALGO_ALIGN)
				/* On N PUs each unit shift moves a whole plane. */
				assert_int_equal(st.voxels_moved, st.unit_shifts * n * n);
			lo[g] = v < lo[g] ? v : lo[g];
			hi[g] = v > hi[g] ? v : hi[g];
		}
	print_message("max/min over 1..45: align %.2f shear3 %.1f line %.1f\n",
	              hi[0] / lo[0], hi[1] / lo[1], hi[2] / lo[2]);
	assert_true(lo[0] > 0);
	assert_true(hi[0] / lo[0] <= 2.5);
	assert_true(hi[1] / lo[1] >= 40);
	assert_true(hi[2] / lo[2] >= 40);
}

/*
 * Figures 8 and 9: both baselines are free at 0 and cost clearly more at 45
 * than at 10 degrees: at least 3x in voxels and in rounds, where the shear
 * scales as sin (sin 45 / sin 10 = 4.1) and line drawing as tan
 * (tan 45 / tan 10 = 5.7).  Alignment's step at 45 costs under 3x its step
 * at 10 (1/cos^2: 2.1).  Past 2 degrees alignment's 1-degree step moves
 * fewer voxels than a shear frame, and past 4 takes fewer rounds than
 * either baseline.  The models are symmetric in the sign of the angle.
 */
static void test_claims(void **state)
{
	(void)state;
	size_t n = 128;
	unsigned p = (unsigned)n;
	int base[2] = {ALIGN_ALGO_SHEAR3, ALIGN_ALGO_LINE};
	for (int i = 0; i < 2; i++) {
		align_stats z = cost(base[i], n, p, 0, 0), a10 = cost(base[i], n, p, 0, 10);
		align_stats a45 = cost(base[i], n, p, 0, 45), m45 = cost(base[i], n, p, 0, -45);
		assert_int_equal(z.voxels_moved, 0);
		assert_int_equal(z.ring_rounds, 0);
		assert_true(a45.voxels_moved >= 3 * a10.voxels_moved);
		assert_true(a45.ring_rounds >= 3 * a10.ring_rounds);
		assert_int_equal(m45.voxels_moved, a45.voxels_moved);
	}
	assert_true(cost(ALIGN_ALGO_ALIGN, n, p, 44, 45).voxels_moved <
	            3 * cost(ALIGN_ALGO_ALIGN, n, p, 9, 10).voxels_moved);
	for (int a = 3; a <= 45; a++) {
		align_stats al = cost(ALIGN_ALGO_ALIGN, n, p, a - 1, a);
		align_stats sh = cost(ALIGN_ALGO_SHEAR3, n, p, 0, a);
		align_stats li = cost(ALIGN_ALGO_LINE, n, p, 0, a);
		if (al.voxels_moved >= sh.voxels_moved)
			fail_msg("%d degrees: align %llu voxels, shear3 %llu", a,
			         (unsigned long long)al.voxels_moved,
			         (unsigned long long)sh.voxels_moved);
		if (a >= 5)
			assert_true(al.ring_rounds < sh.ring_rounds && al.ring_rounds < li.ring_rounds);
	}
}

static void test_model_errors(void **state)
{
	(void)state;
	align_stats st;
	assert_int_equal(align_model_step(3, 8, 8, 0, 1, &st), ALIGN_EINVAL);
	assert_int_equal(align_model_step(-1, 8, 8, 0, 1, &st), ALIGN_EINVAL);
	assert_int_equal(align_model_step(ALIGN_ALGO_LINE, 8, 8, 0, 1, NULL), ALIGN_EINVAL);
	assert_int_equal(align_model_step(ALIGN_ALGO_SHEAR3, 0, 1, 0, 1, &st), ALIGN_EDIMS);
	assert_int_equal(align_model_step(ALIGN_ALGO_ALIGN, 5000, 8, 0, 1, &st), ALIGN_EDIMS);
	assert_int_equal(align_model_step(ALIGN_ALGO_ALIGN, 8, 0, 0, 1, &st), ALIGN_ENODES);
	assert_int_equal(align_model_step(ALIGN_ALGO_LINE, 8, 9, 0, 1, &st), ALIGN_ENODES);
	assert_int_equal(align_model_step(ALIGN_ALGO_LINE, 8, 8, NAN, 1, &st), ALIGN_EANGLE);
	assert_int_equal(align_model_step(ALIGN_ALGO_SHEAR3, 8, 8, 0, INFINITY, &st), ALIGN_EANGLE);
	assert_int_equal(align_model_step(ALIGN_ALGO_SHEAR3, 8, 8, 0, 60, &st), ALIGN_ERANGE);
	assert_int_equal(align_model_step(ALIGN_ALGO_LINE, 8, 8, 0, -50, &st), ALIGN_ERANGE);
	AOK(align_model_step(ALIGN_ALGO_ALIGN, 8, 8, 0, 200, &st)); /* any angle */
	align_stats a = cost(ALIGN_ALGO_LINE, 8, 8, 0, 370), b = cost(ALIGN_ALGO_LINE, 8, 8, 0, 10);
	assert_memory_equal(&a, &b, sizeof a);
	assert_string_equal(align_model_algo_name(ALIGN_ALGO_SHEAR3), "shear3");
	assert_null(align_model_algo_name(7));

	double r[4];
	assert_int_equal(align_model_nondestructive(8, 8, 1, 4, NULL, NULL), ALIGN_EINVAL);
	assert_int_equal(align_model_nondestructive(8, 8, 1, 0, r, r), ALIGN_EINVAL);
	assert_int_equal(align_model_nondestructive(1, 1, 1, 4, r, NULL), ALIGN_EDIMS);
	assert_int_equal(align_model_nondestructive(300, 8, 1, 4, r, NULL), ALIGN_EDIMS);
	assert_int_equal(align_model_nondestructive(8, 9, 1, 4, NULL, r), ALIGN_ENODES);
	assert_int_equal(align_model_nondestructive(8, 8, NAN, 4, r, NULL), ALIGN_EANGLE);
	assert_int_equal(align_model_nondestructive(8, 8, 46, 4, r, NULL), ALIGN_ERANGE);
	float f[8];
	assert_int_equal(align_model_rotate3(f, NULL, 2, 1, 1), ALIGN_EINVAL);
	assert_int_equal(align_model_rotate3(f, f + 4, 2, 1, NAN), ALIGN_EANGLE);
	assert_int_equal(align_model_test_volume(NULL, 4), ALIGN_EINVAL);
}

/* The resampler: quarter turns exact, small turns the right way round. */
static void test_rotate3(void **state)
{
	(void)state;
	size_t n = 9, ny = 2, count = n * ny * n;
	float *src = calloc(count, sizeof *src), *a = calloc(count, sizeof *a);
	float *b = calloc(count, sizeof *b);
	assert_true(src && a && b);
	/* A point at +2 in x from the centre (4, 4); y = 1 only. */
	src[6 + n * (1 + ny * 4)] = 1;
	AOK(align_model_rotate3(src, a, n, ny, 0));
	assert_memory_equal(a, src, count * sizeof *a);
	/* dst(p) = src(R p): at yaw 90 rays run along +x, so +x comes to +z. */
	AOK(align_model_rotate3(src, a, n, ny, 90));
	assert_true(a[4 + n * (1 + ny * 6)] == 1.0f);
	AOK(align_model_rotate3(src, a, n, ny, -270));
	assert_true(a[4 + n * (1 + ny * 6)] == 1.0f);
	AOK(align_model_rotate3(src, a, n, ny, 180));
	assert_true(a[2 + n * (1 + ny * 4)] == 1.0f);

	/* A smooth blob at (r, 0) lands at (r cos t, r sin t). */
	size_t m = 32;
	float *v = malloc(m * m * m * sizeof *v), *w = malloc(m * m * m * sizeof *w);
	assert_true(v && w);
	double c = (m - 1) / 2.0;
	for (size_t z = 0; z < m; z++)
		for (size_t y = 0; y < m; y++)
			for (size_t x = 0; x < m; x++) {
				double dx = (double)x - c - 6, dz = (double)z - c;
				v[x + m * (y + m * z)] = (float)exp(-(dx * dx + dz * dz) / 8);
			}
	AOK(align_model_rotate3(v, w, m, m, 30));
	double sw = 0, sx = 0, sz = 0;
	for (size_t z = 0; z < m; z++)
		for (size_t x = 0; x < m; x++) {
			double f = w[x + m * (0 + m * z)];
			sw += f;
			sx += f * ((double)x - c);
			sz += f * ((double)z - c);
		}
	assert_true(fabs(sx / sw - 6 * cos(M_PI / 6)) < 0.1);
	assert_true(fabs(sz / sw - 6 * sin(M_PI / 6)) < 0.1);
	free(v);
	free(w);
	free(src);
	free(a);
	free(b);
}

/*
 * Non-destructiveness: 360 steps of 1 degree and 36 of 10.  Alignment is a
 * permutation, so after every step it equals the direct alignment exactly;
 * the resampling shear equals its direct rotation after one step (the same
 * computation) and then drifts away, more after a full turn than after 10
 * steps.  Also on 5 PUs, whose slabs are uneven.
 */
static void test_nondestructive(void **state)
{
	(void)state;
	size_t n = 24;
	double sh[360], al[360];
	AOK(align_model_nondestructive(n, (unsigned)n, 1, 360, sh, al));
	for (int i = 0; i < 360; i++)
		if (al[i] != 0.0)
			fail_msg("alignment: step %d rmse %g", i + 1, al[i]);
	print_message("shear3 1-degree rmse: after 1 %g, 10 %g, 360 %g\n", sh[0], sh[9], sh[359]);
	assert_true(sh[0] == 0.0);
	assert_true(sh[9] > 0);
	assert_true(sh[359] > sh[9]);

	AOK(align_model_nondestructive(n, 5, 10, 36, sh, al));
	for (int i = 0; i < 36; i++)
		assert_true(al[i] == 0.0);
	assert_true(sh[0] == 0.0);
	assert_true(sh[35] > sh[1] && sh[1] > 0);
	AOK(align_model_nondestructive(n, 5, -10, 3, NULL, al));
	assert_true(al[2] == 0.0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_hand_n4),
		cmocka_unit_test(test_hand_n8),
		cmocka_unit_test(test_align_is_measured),
		cmocka_unit_test(test_align_flat),
		cmocka_unit_test(test_claims),
		cmocka_unit_test(test_model_errors),
		cmocka_unit_test(test_rotate3),
		cmocka_unit_test(test_nondestructive),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
