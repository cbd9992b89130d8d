/* Synthetic test volumes (align/volume.h, "Phantoms"). */
#include <math.h>
#include <string.h>
#include "internal.h"

#define PI 3.14159265358979323846
#define ML_FM 6.0
#define ML_ALPHA 0.25

static const char *const kinds[] = {
	"marschner-lobb", "sphere", "seam", "checker", "dot", "chiral", NULL,
};

const char *const *align_phantom_kinds(void)
{
	return kinds;
}

double align_marschner_lobb(double x, double y, double z)
{
	double r = sqrt(x * x + y * y);
	double rho = cos(2 * PI * ML_FM * cos(PI * r / 2));
	return (1 - sin(PI * z / 2) + ML_ALPHA * (1 + rho)) / (2 * (1 + ML_ALPHA));
}

/* Voxel i of n on [-1, 1], ends included; the centre when n = 1. */
static double unit_coord(size_t i, size_t n)
{
	return n > 1 ? -1.0 + 2.0 * (double)i / (double)(n - 1) : 0.0;
}

static void fill_ml(align_volume *v, size_t n)
{
	float *f = v->data;
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < n; y++)
			for (size_t x = 0; x < n; x++)
				*f++ = (float)align_marschner_lobb(unit_coord(x, n),
				                                   unit_coord(y, n),
				                                   unit_coord(z, n));
}

static void fill_sphere(align_volume *v, size_t n)
{
	uint8_t *p = v->data;
	double c = (double)(n - 1) / 2, r = 0.4 * (double)n;
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < n; y++)
			for (size_t x = 0; x < n; x++) {
				double dx = (double)x - c, dy = (double)y - c,
				       dz = (double)z - c;
				/* Linear over one voxel across the surface: less aliasing. */
				double a = r + 0.5 - sqrt(dx * dx + dy * dy + dz * dz);
				a = a < 0 ? 0 : a > 1 ? 1 : a;
				*p++ = (uint8_t)lround(255 * a);
			}
}

static void fill_seam(align_volume *v, size_t n)
{
	uint8_t *p = v->data;
	for (size_t zy = 0; zy < n * n; zy++) {
		p[zy * n] = 255;
		p[zy * n + n - 1] = 255;
	}
}

/* u8 phantoms drawn in cells of b = max(1, n/8) voxels: at(x, y, z, b). */
static void fill_cells(align_volume *v, size_t n, int (*at)(size_t, size_t, size_t, size_t))
{
	uint8_t *p = v->data;
	size_t b = n / 8 > 0 ? n / 8 : 1;
	for (size_t z = 0; z < n; z++)
		for (size_t y = 0; y < n; y++)
			for (size_t x = 0; x < n; x++)
				*p++ = (uint8_t)at(x, y, z, b);
}

static int checker_at(size_t x, size_t y, size_t z, size_t b)
{
	return (x / b + y / b + z / b) % 2 ? 255 : 0;
}

/* In cells of b = n/8 voxels (cell k spans [k b, (k+1) b)): an F facing +z
 * at z cell 6 (stem x 2, y 2..5; bar y 5, x 2..5; bar y 3, x 2..4), 255;
 * a block at z cell 1, x 4..6, y 1..6, 128.  Nothing in it is symmetric, so
 * a mirror image, a wrong side or a wrong up shows. */
static int chiral_at(size_t x, size_t y, size_t z, size_t b)
{
	size_t X = x / b, Y = y / b, Z = z / b;
	if (Z == 6 && ((X == 2 && Y >= 2 && Y <= 5) || (Y == 5 && X >= 2 && X <= 5) ||
	               (Y == 3 && X >= 2 && X <= 4)))
		return 255;
	if (Z == 1 && X >= 4 && X <= 6 && Y >= 1 && Y <= 6)
		return 128;
	return 0;
}

int align_phantom(align_volume **out, const char *kind, size_t n,
                  align_error *err)
{
	align_volume *v;
	int k = -1, rc;

	if (!out)
		return align__fail(err, ALIGN_EINVAL, "phantom: NULL output");
	for (int i = 0; kind && kinds[i]; i++)
		if (strcmp(kind, kinds[i]) == 0)
			k = i;
	if (k < 0)
		return align__fail(err, ALIGN_EINVAL,
		                   "unknown phantom '%.40s' "
		                   "(marschner-lobb, sphere, seam, checker, dot, chiral)",
		                   kind ? kind : "(null)");
	rc = align__volume_new(&v, n, n, n, k == 0 ? ALIGN_F32 : ALIGN_U8, err);
	if (rc)
		return rc;
	switch (k) {
	case 0: fill_ml(v, n); break;
	case 1: fill_sphere(v, n); break;
	case 2: fill_seam(v, n); break;
	case 3: fill_cells(v, n, checker_at); break;
	case 5: fill_cells(v, n, chiral_at); break;
	default:
		((uint8_t *)v->data)[n / 2 + n * (n / 2 + n * (n / 2))] = 255;
		break;
	}
	*out = v;
	return 0;
}
