/*
 * Scale invariance: a volume of spacing s, seen at zoom 1/s with an
 * opacity unit of s, is the frame of spacing 1 -- for s across the double
 * range -- and where the numbers cannot be held the renderer refuses with
 * ALIGN_ERANGE instead of writing NaN or a wrong frame.  A light's
 * direction is a direction whatever its length.
 */
#include <float.h>
#include <math.h>
#include "testutil.h"

#define SIDE 40

static int render(const align_volume *v, const align_tf *tf, const align_render_opts *o,
                  const align_view_angles *va, double zoom, align_frame *f)
{
	align_renderer *r;
	int rc = align_renderer_create(&r, v, 1, ALIGN_PART_SLAB, tf, o);
	if (rc)
		return rc;
	AOK(align_renderer_threads(r, 1));
	rc = align_renderer_frame(r, va, zoom, f, NULL);
	align_renderer_destroy(r);
	return rc;
}

static void set_spacing(align_volume *v, double sx, double sy, double sz)
{
	v->sx = sx, v->sy = sy, v->sz = sz;
}

static size_t nonfinite(const align_frame *f)
{
	size_t n = 0;
	for (size_t i = 0; i < 4 * f->w * f->h; i++)
		n += !isfinite(f->rgba[i]);
	return n;
}

static void test_scale_invariance(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	AOK(align_phantom(&v, "marschner-lobb", 20, NULL));
	AOK(align_tf_ramp(&tf, 0, 1));
	align_frame *ref, *f;
	AOK(align_frame_create(&ref, SIDE, SIDE));
	AOK(align_frame_create(&f, SIDE, SIDE));
	/* Yaw 30 pitch 20 marches z, pitch 60 marches y; anisotropic too. */
	const align_view_angles views[] = {{30, 20, 10}, {-70, 60, 0}};
	const double aniso[3] = {1, 2, 0.5};
	const int exps[] = {-300, -200, -155, -30, 30, 154, 155, 200, 300, 307};
	for (int mode = 0; mode < 2; mode++)
		for (int sampling = 0; sampling <= 2; sampling += 2)
			for (size_t vi = 0; vi < 2; vi++) {
				align_render_opts o;
				align_render_opts_default(&o);
				o.mode = mode, o.sampling = sampling, o.ert = 0, o.samples = 2;
				set_spacing(v, aniso[0], aniso[1], aniso[2]);
				AOK(render(v, tf, &o, &views[vi], 1, ref));
				double sum = 0;
				for (size_t i = 0; i < SIDE * SIDE; i++)
					sum += ref->rgba[4 * i + 3];
				assert_true(sum > 50); /* something to compare */
				for (size_t k = 0; k < sizeof exps / sizeof *exps; k++) {
					double s = pow(10, exps[k]);
					set_spacing(v, s * aniso[0], s * aniso[1], s * aniso[2]);
					o.opacity_unit = s;
					AOK(render(v, tf, &o, &views[vi], 1 / s, f));
					for (size_t i = 0; i < 4 * SIDE * SIDE; i++)
						if (!(fabs(f->rgba[i] - ref->rgba[i]) <= 1e-6))
							fail_msg("mode %d sampling %d view %zu s 1e%d: value %zu "
							         "%.9g, at s = 1 %.9g", mode, sampling, vi,
							         exps[k], i, f->rgba[i], ref->rgba[i]);
				}
			}
	align_frame_destroy(f);
	align_frame_destroy(ref);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* What cannot be represented is refused, and the frame keeps no NaN. */
static void test_unrepresentable_refused(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	AOK(align_phantom(&v, "sphere", 8, NULL));
	AOK(align_tf_ramp(&tf, 0, 1));
	align_frame *f;
	AOK(align_frame_create(&f, 16, 16));
	align_render_opts o;
	align_render_opts_default(&o);
	align_view_angles va = {45, 0, 0};
	/* A step of 1e-300 world units is 1e-600 opacity units. */
	set_spacing(v, 1e-300, 1e-300, 1e-300);
	o.opacity_unit = 1e300;
	assert_int_equal(render(v, tf, &o, &va, 1e300, f), ALIGN_ERANGE);
	/* ... and 1e300 at an opacity unit of 1e-300, 1e600. */
	set_spacing(v, 1e300, 1e300, 1e300);
	o.opacity_unit = 1e-300;
	assert_int_equal(render(v, tf, &o, &va, 1e-300, f), ALIGN_ERANGE);
	/* MIP has no opacity: the same is fine there. */
	o.mode = ALIGN_MODE_MIP;
	AOK(render(v, tf, &o, &va, 1e-300, f));
	assert_int_equal(nonfinite(f), 0);
	o.mode = ALIGN_MODE_COMPOSITE;
	o.opacity_unit = 1;
	/* A diagonal step of 1.5e308 sqrt 2 is past DBL_MAX. */
	set_spacing(v, 1.5e308, 1.5e308, 1.5e308);
	assert_int_equal(render(v, tf, &o, &va, 1e-308, f), ALIGN_ERANGE);
	/* Pixels 1e300 voxels apart are beyond voxel coordinates' range. */
	set_spacing(v, 1e-300, 1e-300, 1e-300);
	o.opacity_unit = 1e-300;
	assert_int_equal(render(v, tf, &o, &va, 1e-300, f), ALIGN_ERANGE);
	/* Spacings the volume does not allow: not positive, not finite, or
	 * with no finite reciprocal. */
	align_base_geom g;
	const double bad[] = {0, -1, NAN, INFINITY, 1e-310};
	for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
		set_spacing(v, 1, bad[i], 1);
		assert_int_equal(align_base_geometry(v, &va, &g), ALIGN_ERANGE);
	}
	/* The default frame size of a tiny or vast volume: out of range. */
	size_t w, h;
	set_spacing(v, 1e-200, 1e-200, 1e-200);
	assert_int_equal(align_frame_default_size(v, &w, &h), ALIGN_EDIMS);
	set_spacing(v, 1e200, 1e200, 1e200);
	assert_int_equal(align_frame_default_size(v, &w, &h), ALIGN_EDIMS);
	align_frame_destroy(f);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* The step's length is the hypotenuse, not sqrt of squares that
 * underflow or overflow. */
static void test_step_length(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_volume_create(&v, 4, 4, 4, ALIGN_U8));
	align_view_angles va = {45, 0, 0};
	align_base_geom g;
	const double s[] = {1e-300, 1e-200, 1, 1e200, 1e300};
	for (size_t i = 0; i < sizeof s / sizeof *s; i++) {
		set_spacing(v, s[i], s[i], s[i]);
		AOK(align_base_geometry(v, &va, &g));
		assert_true(fabs(g.step / s[i] - sqrt(2)) < 1e-15);
	}
	align_volume_destroy(v);
}

/* A light (s x, s y, s z) is the light (x, y, z), bit for bit. */
static void test_light_length(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	AOK(align_phantom(&v, "marschner-lobb", 16, NULL));
	AOK(align_tf_ramp(&tf, 0, 1));
	align_frame *ref, *f;
	AOK(align_frame_create(&ref, 28, 28));
	AOK(align_frame_create(&f, 28, 28));
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	o.nlights = 1;
	const double dir[2][3] = {{1, 0, 0}, {0.3, -0.5, 1}};
	const double s[] = {1e-300, 1e-200, 1e-155, 1e155, 1e200, 1e300};
	align_view_angles va = {30, 20, 0};
	for (int d = 0; d < 2; d++) {
		memcpy(o.light[0], dir[d], sizeof dir[d]);
		AOK(render(v, tf, &o, &va, 1, ref));
		for (size_t k = 0; k < sizeof s / sizeof *s; k++) {
			for (int i = 0; i < 3; i++)
				o.light[0][i] = dir[d][i] * s[k];
			AOK(render(v, tf, &o, &va, 1, f));
			if (!align_frame_equal(f, ref))
				fail_msg("light %g x (%g, %g, %g) is another light", s[k], dir[d][0],
				         dir[d][1], dir[d][2]);
		}
	}
	/* The longest and shortest directions there are; none, or infinite. */
	const double ok[2][3] = {{DBL_MAX, DBL_MAX, -DBL_MAX}, {0, 0x1p-1074, 0}};
	for (int d = 0; d < 2; d++) {
		memcpy(o.light[0], ok[d], sizeof ok[d]);
		AOK(render(v, tf, &o, &va, 1, f));
	}
	const double bad[3][3] = {{0, 0, 0}, {INFINITY, 0, 0}, {1, NAN, 0}};
	for (int d = 0; d < 3; d++) {
		memcpy(o.light[0], bad[d], sizeof bad[d]);
		assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	}
	align_frame_destroy(f);
	align_frame_destroy(ref);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* An opacity of 1 is opaque at once, however short the step in opacity
 * units (post-classification: the table's entries). */
static void test_opaque_short_steps(void **state)
{
	(void)state;
	align_volume *v;
	AOK(align_phantom(&v, "sphere", 8, NULL));
	const char *text = "0 1 1 1 1\n1 1 1 1 1\n";
	align_tf *tf;
	AOK(align_tf_parse(text, strlen(text), &tf, NULL));
	align_frame *f;
	AOK(align_frame_create(&f, 8, 8));
	align_render_opts o;
	align_render_opts_default(&o);
	o.ert = 0;
	align_view_angles va = {0, 0, 0};
	const double s[] = {1, 1e-20, 1e-40, 1e-200, 1e-300};
	for (size_t k = 0; k < sizeof s / sizeof *s; k++) {
		set_spacing(v, s[k], s[k], s[k]);
		AOK(render(v, tf, &o, &va, 1 / s[k], f));
		float a = f->rgba[4 * (4 * 8 + 4) + 3];
		if (a != 1)
			fail_msg("spacing %g: an opacity of 1 gives %.9g", s[k], a);
	}
	align_frame_destroy(f);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_scale_invariance),
		cmocka_unit_test(test_unrepresentable_refused),
		cmocka_unit_test(test_step_length),
		cmocka_unit_test(test_light_length),
		cmocka_unit_test(test_opaque_short_steps),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
