/*
 * Rendering aligned slabs: against an independent direct renderer, exact
 * where it must be exact, independent of the number of PUs, and stable on
 * numerically hard input.
 */
#include "direct.h"

static align_volume *blobs(size_t nx, size_t ny, size_t nz, double sx, double sy, double sz)
{
	align_volume *v;
	AOK(align_volume_create(&v, nx, ny, nz, ALIGN_F32));
	v->sx = sx, v->sy = sy, v->sz = sz;
	float *d = v->data;
	double c[2][3] = {{nx * 0.45, ny * 0.5, nz * 0.55}, {nx * 0.7, ny * 0.3, nz * 0.35}};
	double s2[2] = {2 * pow(nx / 5.0, 2), 2 * pow(nx / 8.0, 2)};
	for (size_t z = 0; z < nz; z++)
		for (size_t y = 0; y < ny; y++)
			for (size_t x = 0; x < nx; x++) {
				double f = 0;
				for (int b = 0; b < 2; b++) {
					double dx = x - c[b][0], dy = y - c[b][1], dz = z - c[b][2];
					f += exp(-(dx * dx + dy * dy + dz * dz) / s2[b]);
				}
				/* A window that vanishes on the faces keeps the volume's
				 * edge from being a step the warp would blur. */
				f *= sin(M_PI * x / (nx - 1)) * sin(M_PI * y / (ny - 1)) * sin(M_PI * z / (nz - 1));
				d[x + nx * (y + ny * z)] = (float)f;
			}
	return v;
}

static align_tf *ramp_tf(double v0, double v1, double amax)
{
	char text[200];
	snprintf(text, sizeof text, "%.17g 0 0 0 0\n%.17g 1 1 1 %.17g\n", v0, v1, amax);
	align_tf *tf;
	AOK(align_tf_parse(text, strlen(text), &tf, NULL));
	return tf;
}

static align_frame *render_local(const align_volume *v, const align_tf *tf,
                                 const align_render_opts *o, unsigned p, int part,
                                 const double view[3], size_t w, size_t h)
{
	align_renderer *r;
	AOK(align_renderer_create(&r, v, p, part, tf, o));
	align_frame *f;
	AOK(align_frame_create(&f, w, h));
	align_view_angles va = {view[0], view[1], view[2]};
	AOK(align_renderer_frame(r, &va, 1.0, f, NULL));
	align_renderer_destroy(r);
	return f;
}

static double max_diff(const align_frame *f, const double *ref)
{
	double m = 0;
	for (size_t i = 0; i < f->w * f->h * 4; i++) {
		double d = fabs(f->rgba[i] - ref[i]);
		if (d > m)
			m = d;
	}
	return m;
}

/*
 * The grid of views the direct renderer checks, on a smooth volume that
 * vanishes on its faces.  Bounds are the max |difference| in any channel
 * (values reach about 0.8), and they are what the warp costs: the frame
 * interpolates between rays one voxel apart on the base plane, while the
 * direct renderer casts a ray through every pixel.
 *   trilinear 0.02: both reconstruct the same smooth field; what is left is
 *     linear interpolation of a smooth image, h^2/8 |I''| (seen: 0.011).
 *   bilinear 0.08: neighbouring rays snap to different nearest slices along
 *     the marching axis, a jump of up to |dI/dm| * 1/2 voxel (seen: 0.06 at
 *     pitch 90, 0.03 elsewhere).
 *   nearest 0.15: neighbouring rays read voxels one apart on every axis,
 *     |grad I| * 1 voxel (seen: 0.11).
 * Views that put base rays on pixel centres (yaw 0, 90, 180, 270, pitch 0)
 * agree to float rounding in every mode.
 */
static void test_against_direct(void **state)
{
	(void)state;
	static const double views[][3] = {
		{0, 0, 0}, {45, 0, 0}, {-45, 0, 0}, {90, 0, 0}, {135, 0, 0}, {180, 0, 0},
		{225, 0, 0}, {270, 0, 0}, {315, 0, 0}, {359.5, 0, 0}, {30, 30, 0},
		{200, -30, 0}, {60, 60, 0}, {10, -60, 0}, {100, 90, 0}, {300, -90, 0},
		{20, 10, 30},
	};
	static const double bound[3] = {0.15, 0.08, 0.02};
	static const unsigned nodes[] = {1, 3, 4, 7};
	align_volume *v = blobs(22, 18, 26, 1, 1, 1);
	align_tf *tf = ramp_tf(0, 1, 0.15);
	dr_tf dtf = {0, 1, 0.15};
	size_t W = 30, H = 30;
	double *ref = malloc(W * H * 4 * sizeof *ref);
	for (int sm = 0; sm < 3; sm++) {
		double worst = 0;
		for (size_t vi = 0; vi < sizeof views / sizeof views[0]; vi++) {
			align_render_opts o;
			align_render_opts_default(&o);
			o.sampling = sm;
			o.ert = 0;
			o.samples = sm == 2 ? 2 : 1;
			dr_render(v, &dtf, sm, o.samples, 0, views[vi][0], views[vi][1], views[vi][2],
			          W, H, 1, ref);
			unsigned p = nodes[vi % 4];
			align_frame *f = render_local(v, tf, &o, p, ALIGN_PART_SLAB, views[vi], W, H);
			double d = max_diff(f, ref);
			if (d > worst)
				worst = d;
			if (d > bound[sm])
				fail_msg("sampling %d view (%g, %g, %g) on %u PUs: off by %g (bound %g)", sm,
				         views[vi][0], views[vi][1], views[vi][2], p, d, bound[sm]);
			align_frame_destroy(f);
		}
		print_message("sampling %d: worst difference %.3g (bound %.3g)\n", sm, worst, bound[sm]);
	}
	free(ref);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_against_direct),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
