/*
 * Cutting away: the crop box, clip planes and the view plane.  A crop is
 * the frame of a volume zeroed outside the box (nearest: every view, bit
 * for bit); a plane through the centre keeps exactly its half; six planes
 * are the box; frames do not depend on the PUs; a cut is a render-stage
 * change and costs no samples outside.
 */
#include <math.h>
#include "testutil.h"
#include "../lib/render_int.h"

/* A volume of values in (0.1, 1] everywhere, smooth, not symmetric. */
static align_volume *field(size_t nx, size_t ny, size_t nz)
{
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, ALIGN_F32));
	float *d = v->data;
	for (size_t z = 0; z < nz; z++)
		for (size_t y = 0; y < ny; y++)
			for (size_t x = 0; x < nx; x++)
				d[x + nx * (y + ny * z)] =
				    (float)(0.55 + 0.45 * sin(0.37 * x + 0.21 * y * y / (double)ny) *
				                       cos(0.29 * z - 0.13 * x));
	return v;
}

/* Transparent at 0 (and below 0.05), so that zeroed voxels add nothing. */
static align_tf *tf_make(void)
{
	static const char text[] = "0 0 0 0 0\n0.05 0 0 0 0\n0.5 1 0.4 0.2 0.3\n1 0.3 0.6 1 0.5\n";
	align_tf *tf;
	AOK(align_tf_parse(text, strlen(text), &tf, NULL));
	return tf;
}

static align_frame *frame_of(const align_volume *v, const align_tf *tf, const align_render_opts *o,
                             unsigned p, int part, const double view[3], size_t w, size_t h,
                             align_frame_stats *st)
{
	align_renderer *r;
	AOK(align_renderer_create(&r, v, p, part, tf, o));
	align_frame *f;
	AOK(align_frame_create(&f, w, h));
	AOK(align_renderer_frame(r, &(align_view_angles){view[0], view[1], view[2]}, 1.0, f, st));
	align_renderer_destroy(r);
	return f;
}

/* v with every voxel outside box (voxel coordinates) set to 0. */
static align_volume *zeroed(const align_volume *v, const double box[6])
{
	align_volume *z;
	AOK(align_volume_create(&z, v->nx, v->ny, v->nz, v->type));
	memcpy(z->data, v->data, align_volume_bytes(v));
	for (size_t k = 0; k < v->nz; k++)
		for (size_t j = 0; j < v->ny; j++)
			for (size_t i = 0; i < v->nx; i++)
				if (!(i >= box[0] && i <= box[1] && j >= box[2] && j <= box[3] &&
				      k >= box[4] && k <= box[5]))
					align_volume_set(z, i, j, k, 0);
	return z;
}

static const double views[][3] = {
	{0, 0, 0}, {30, 20, 0}, {45, 0, 0}, {100, -30, 10}, {200, 10, 0}, {300, 35, 0},
	{30, 70, 0}, /* steep: rays along y, the per-ray march */
	{-120, -80, 0},
};
#define NVIEWS (sizeof views / sizeof views[0])

/* Nearest: cropping is zeroing the voxels outside, bit for bit, for any
 * view, samples per slice, classification and number of PUs. */
static void test_crop_is_zeroed_volume_nearest(void **state)
{
	(void)state;
	align_volume *v = field(26, 22, 24);
	align_tf *tf = tf_make();
	const double box[6] = {5, 19, 3, 15, 7, 21};
	align_volume *z = zeroed(v, box);
	for (size_t vi = 0; vi < NVIEWS; vi++)
		for (unsigned K = 1; K <= 2; K++)
			for (int cls = 0; cls < 2; cls++) {
				align_render_opts o;
				align_render_opts_default(&o);
				o.samples = K;
				o.classify = cls;
				align_frame *ref = frame_of(z, tf, &o, 1, ALIGN_PART_SLAB, views[vi], 40, 38, NULL);
				o.crop = 1;
				memcpy(o.crop_box, box, sizeof box);
				align_frame *f = frame_of(v, tf, &o, 1 + (unsigned)vi % 3, (int)vi & 1, views[vi],
				                          40, 38, NULL);
				if (!align_frame_equal(f, ref))
					fail_msg("view %zu K %u classify %d: crop differs from the zeroed volume", vi,
					         K, cls);
				align_frame_destroy(f);
				align_frame_destroy(ref);
			}
	align_volume_destroy(z);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Bilinear and trilinear: where samples sit on voxel centres (yaw a
 * multiple of 90, pitch 0) the box edge cuts between voxels or on them,
 * and cropping is zeroing, to float rounding. */
static void test_crop_is_zeroed_volume_linear(void **state)
{
	(void)state;
	align_volume *v = field(20, 18, 22);
	align_tf *tf = tf_make();
	static const double boxes[][6] = {{3.5, 14.5, 2.5, 11.5, 4.5, 17.5}, {3, 14, 2, 11, 4, 17}};
	for (int b = 0; b < 2; b++) {
		align_volume *z = zeroed(v, boxes[b]);
		for (int sm = 1; sm <= 2; sm++)
			for (int yaw = 0; yaw < 360; yaw += 90) {
				align_render_opts o;
				align_render_opts_default(&o);
				o.sampling = sm;
				const double view[3] = {yaw, 0, 0};
				align_frame *ref = frame_of(z, tf, &o, 2, ALIGN_PART_SLAB, view, 30, 30, NULL);
				o.crop = 1;
				memcpy(o.crop_box, boxes[b], sizeof boxes[b]);
				align_frame *f = frame_of(v, tf, &o, 2, ALIGN_PART_SLAB, view, 30, 30, NULL);
				for (size_t i = 0; i < 30 * 30 * 4; i++)
					if (fabsf(f->rgba[i] - ref->rgba[i]) > 1e-6f)
						fail_msg("box %d sampling %d yaw %d: value %zu %g, zeroed %g", b, sm,
						         yaw, i, f->rgba[i], ref->rgba[i]);
				align_frame_destroy(f);
				align_frame_destroy(ref);
			}
		align_volume_destroy(z);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A world plane through the centre at yaw 0 keeps exactly its half of the
 * frame (pixels on rays: W = nx), and the opposite plane the other half;
 * the view plane at depth 0 is the plane z <= centre there. */
static void test_clip_keeps_its_half(void **state)
{
	(void)state;
	align_volume *v = field(24, 20, 22);
	v->ox = 10, v->oy = -4, v->oz = 2.5; /* world = origin + index */
	align_tf *tf = tf_make();
	const double view[3] = {0, 0, 0};
	for (int sm = 0; sm < 3; sm++) {
		align_render_opts o;
		align_render_opts_default(&o);
		o.sampling = sm;
		align_frame *full = frame_of(v, tf, &o, 2, ALIGN_PART_SLAB, view, 24, 20, NULL);
		double cx = v->ox + 11.5; /* the centre, between columns 11 and 12 */
		for (int side = 0; side < 2; side++) {
			align_render_opts c = o;
			const double w[4] = {side ? -1 : 1, 0, 0, side ? -cx : cx};
			c.nclips = 1;
			AOK(align_clip_from_world(v, w, c.clip[0]));
			align_frame *f = frame_of(v, tf, &c, 3, ALIGN_PART_CYCLIC, view, 24, 20, NULL);
			int any = 0;
			for (size_t j = 0; j < 20; j++)
				for (size_t i = 0; i < 24; i++) {
					int kept = side ? i >= 12 : i <= 11;
					const float *p = f->rgba + 4 * (j * 24 + i), *q = full->rgba + 4 * (j * 24 + i);
					for (int k = 0; k < 4; k++) {
						if (kept ? p[k] != q[k] : p[k] != 0)
							fail_msg("sampling %d side %d: pixel %zu,%zu channel %d is %g, "
							         "full %g", sm, side, i, j, k, p[k], q[k]);
						any |= kept && p[k] > 0;
					}
				}
			assert_true(any);
			align_frame_destroy(f);
		}
		/* The view plane at depth 0, yaw 0: rays run along -z, so what is
		 * kept is z <= the centre. */
		align_render_opts a = o, b = o;
		a.clip_view = 1, a.clip_depth = 0;
		b.nclips = 1;
		const double wz[4] = {0, 0, 1, v->oz + 10.5};
		AOK(align_clip_from_world(v, wz, b.clip[0]));
		align_frame *fa = frame_of(v, tf, &a, 1, ALIGN_PART_SLAB, view, 24, 20, NULL);
		align_frame *fb = frame_of(v, tf, &b, 1, ALIGN_PART_SLAB, view, 24, 20, NULL);
		assert_true(align_frame_equal(fa, fb));
		assert_false(align_frame_equal(fa, full));
		align_frame_destroy(fa);
		align_frame_destroy(fb);
		align_frame_destroy(full);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Six planes forming a box are the crop with that box, bit for bit: every
 * sampling, shading, MIP, steep views. */
static void test_six_planes_are_the_box(void **state)
{
	(void)state;
	align_volume *v = field(21, 19, 23);
	v->sx = 1.2, v->sy = 0.9, v->sz = 1;
	align_tf *tf = tf_make();
	const double box[6] = {4.5, 16, 2, 14.25, 5, 19.5};
	for (size_t vi = 0; vi < NVIEWS; vi++)
		for (int sm = 0; sm < 3; sm++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.samples = 1 + (unsigned)(vi % 2);
			o.mode = vi == 3 ? ALIGN_MODE_MIP : ALIGN_MODE_COMPOSITE;
			if (vi % 3 == 1) {
				o.nlights = 1;
				o.light[0][0] = 1, o.light[0][1] = 0.5, o.light[0][2] = -1;
			}
			align_render_opts c = o, p = o;
			c.crop = 1;
			memcpy(c.crop_box, box, sizeof box);
			p.nclips = 6;
			for (int a = 0; a < 3; a++) {
				p.clip[2 * a][a] = -1, p.clip[2 * a][3] = -box[2 * a];
				p.clip[2 * a + 1][a] = 1, p.clip[2 * a + 1][3] = box[2 * a + 1];
			}
			align_frame_stats sc, sp, so;
			align_frame *fc = frame_of(v, tf, &c, 2, ALIGN_PART_SLAB, views[vi], 36, 34, &sc);
			align_frame *fp = frame_of(v, tf, &p, 3, ALIGN_PART_CYCLIC, views[vi], 36, 34, &sp);
			align_frame *fo = frame_of(v, tf, &o, 1, ALIGN_PART_SLAB, views[vi], 36, 34, &so);
			if (!align_frame_equal(fc, fp))
				fail_msg("view %zu sampling %d: six planes differ from the box", vi, sm);
			assert_false(align_frame_equal(fc, fo));
			/* What is cut away costs no sample and is no skip. */
			assert_true(sc.render.samples + sc.render.skipped < so.render.samples + so.render.skipped);
			assert_int_equal(sc.render.samples, sp.render.samples);
			align_frame_destroy(fc);
			align_frame_destroy(fp);
			align_frame_destroy(fo);
		}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Box, oblique planes and the view plane together: 1..4 PUs, slab and
 * cyclic, give the same frame. */
static void test_cut_independent_of_nodes(void **state)
{
	(void)state;
	align_volume *v = field(23, 17, 20);
	align_tf *tf = tf_make();
	for (size_t vi = 0; vi < NVIEWS; vi++)
		for (int sm = 0; sm < 3; sm++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.crop = 1;
			const double box[6] = {2, 20, 1.5, 15, 0, 17};
			memcpy(o.crop_box, box, sizeof box);
			o.nclips = 2;
			const double p0[4] = {1, 0.7, -0.4, 14}, p1[4] = {-0.2, 1, 0.3, 12};
			memcpy(o.clip[0], p0, sizeof p0);
			memcpy(o.clip[1], p1, sizeof p1);
			o.clip_view = 1, o.clip_depth = -3;
			align_frame *ref = frame_of(v, tf, &o, 1, ALIGN_PART_SLAB, views[vi], 33, 31, NULL);
			for (unsigned p = 2; p <= 4; p++)
				for (int part = 0; part < 2; part++) {
					align_frame *f = frame_of(v, tf, &o, p, part, views[vi], 33, 31, NULL);
					if (!align_frame_equal(f, ref))
						fail_msg("view %zu sampling %d: %u PUs (%s) differ from 1", vi, sm, p,
						         part ? "cyclic" : "slab");
					align_frame_destroy(f);
				}
			align_frame_destroy(ref);
		}
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A cut changes the render stage only: no alignment, nothing moved. */
static void test_cut_is_a_render_change(void **state)
{
	(void)state;
	align_volume *v = field(16, 12, 14);
	align_tf *tf = tf_make();
	align_render_opts o;
	align_render_opts_default(&o);
	align_renderer *r;
	AOK(align_renderer_create(&r, v, 2, ALIGN_PART_SLAB, tf, &o));
	align_frame *f;
	AOK(align_frame_create(&f, 24, 24));
	align_frame_stats st;
	align_view_angles va = {25, 10, 0};
	AOK(align_renderer_frame(r, &va, 1, f, &st));
	assert_true(st.aligned);
	o.crop = 1;
	const double box[6] = {2, 10, 0, 11, 3, 9};
	memcpy(o.crop_box, box, sizeof box);
	AOK(align_renderer_set(r, NULL, &o));
	AOK(align_renderer_frame(r, &va, 1, f, &st));
	assert_false(st.aligned);
	assert_true(st.rendered);
	assert_int_equal(st.shift.bytes_moved, 0);
	align_frame_destroy(f);
	align_renderer_destroy(r);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Bad cuts are refused with their codes; world conversions are exact on
 * simple numbers. */
static void test_cut_errors_and_world(void **state)
{
	(void)state;
	align_render_opts o;
	align_render_opts_default(&o);
	assert_int_equal(o.crop + (int)o.nclips + o.clip_view, 0);
	o.nclips = ALIGN_MAX_CLIPS + 1;
	o.clip[0][0] = 1;
	assert_int_equal(align_render_pad(&o), ALIGN_EINVAL);
	align_render_opts_default(&o);
	o.nclips = 1; /* a normal of zero */
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	o.clip[0][1] = 1, o.clip[0][3] = NAN;
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	o.clip[0][3] = 2;
	assert_int_equal(align_render_pad(&o), 0);
	o.crop = 1;
	const double bad[6] = {3, 2, 0, 1, 0, 1};
	memcpy(o.crop_box, bad, sizeof bad);
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	o.crop_box[1] = INFINITY;
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);
	o.crop = 2;
	assert_int_equal(align_render_pad(&o), ALIGN_EINVAL);
	align_render_opts_default(&o);
	o.clip_view = 1, o.clip_depth = NAN;
	assert_int_equal(align_render_pad(&o), ALIGN_ERANGE);

	align_volume vol = {.nx = 4, .ny = 4, .nz = 4, .type = ALIGN_U8, .sx = 2, .sy = 0.5, .sz = 1,
	                    .ox = 10, .oy = -1, .oz = 0};
	const double wb[6] = {12, 16, -1, 0, 3, 3};
	double b[6];
	AOK(align_crop_from_world(&vol, wb, b));
	const double want[6] = {1, 3, 0, 2, 3, 3};
	for (int i = 0; i < 6; i++)
		assert_true(b[i] == want[i]);
	const double wp[4] = {1, 2, 0, 14}; /* x + 2y <= 14 */
	double p[4];
	AOK(align_clip_from_world(&vol, wp, p));
	/* x = 10 + 2i, y = -1 + 0.5j: 2i + j <= 14 - 10 + 2 */
	assert_true(p[0] == 2 && p[1] == 1 && p[2] == 0 && p[3] == 6);
	assert_int_equal(align_crop_from_world(&vol, bad, b), ALIGN_ERANGE);
	const double zero[4] = {0, 0, 0, 1};
	assert_int_equal(align_clip_from_world(&vol, zero, p), ALIGN_ERANGE);
	assert_int_equal(align_clip_from_world(NULL, wp, p), ALIGN_EINVAL);
}

/* The column march's run of rays per position is exactly the rays the
 * test keeps, planes crossing exactly at a ray included (ties), against
 * every ray tested one by one. */
static void test_cut_rows_exact(void **state)
{
	(void)state;
	uint64_t seed = 17;
	for (int it = 0; it < 20000; it++) {
		env e;
		memset(&e, 0, sizeof e);
		e.ua = it & 1 ? 2 : 0;
		e.ncut = 1 + (int)(tu_rand(&seed) % 3);
		double u = (tu_unit(&seed) - 0.3) * 50, m = tu_unit(&seed) * 40;
		double ay = it % 5 == 0 ? 0 : tu_unit(&seed);
		int32_t off = (int32_t)(tu_rand(&seed) % 60) - 30;
		for (int c = 0; c < e.ncut; c++) {
			double *p = e.cut[c];
			for (int k = 0; k < 3; k++)
				p[k] = (tu_unit(&seed) - 0.5) * (it % 7 == 0 ? 1e-3 : 4);
			if (it % 11 == 0)
				p[1] = 0;
			if (it % 13 == 0)
				p[1] = (tu_unit(&seed) - 0.5) * 1e-12;
			/* Through ray qt's position exactly, as the test computes it. */
			int64_t qt = (int64_t)(tu_rand(&seed) % 50) - 5;
			double y = (double)(qt + off) + ay;
			double x = e.ua == 0 ? u : m, z = e.ua == 0 ? m : u;
			p[3] = p[0] * x + p[1] * y + p[2] * z;
			if (it % 3 == 0)
				p[3] += (tu_unit(&seed) - 0.5) * 3;
		}
		int64_t q0 = (int64_t)(tu_rand(&seed) % 10), qn = q0 + (int64_t)(tu_rand(&seed) % 40);
		int64_t a = q0, b = qn;
		int any = align__cut_rows(&e, u, m, off, ay, &a, &b);
		int64_t first = -1, last = -2;
		for (int64_t q = q0; q <= qn; q++)
			if (cut_keeps(&e, u, (double)(q + off) + ay, m)) {
				if (first < 0)
					first = q;
				last = q;
			}
		for (int64_t q = first; first >= 0 && q <= last; q++)
			assert_true(cut_keeps(&e, u, (double)(q + off) + ay, m)); /* convex */
		assert_int_equal(any, first >= 0);
		if (any && (a != first || b != last))
			fail_msg("iteration %d: rays %lld..%lld, the test keeps %lld..%lld", it,
			         (long long)a, (long long)b, (long long)first, (long long)last);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_crop_is_zeroed_volume_nearest),
		cmocka_unit_test(test_crop_is_zeroed_volume_linear),
		cmocka_unit_test(test_clip_keeps_its_half),
		cmocka_unit_test(test_six_planes_are_the_box),
		cmocka_unit_test(test_cut_independent_of_nodes),
		cmocka_unit_test(test_cut_is_a_render_change),
		cmocka_unit_test(test_cut_errors_and_world),
		cmocka_unit_test(test_cut_rows_exact),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
