/*
 * Viewing sectors and discrete line patterns (align.h, "Viewing sectors").
 *
 * Exactness matters more than anything here: the 45-degree switch is a local
 * reorder only if the pattern on both sides of it is exactly the diagonal, so
 * the boundary slopes are set to +-1 by comparison with the reduced angle,
 * never by what tan() happens to return for pi/4.
 */
#include <math.h>
#include "internal.h"

#define ALIGN__MAX_SIDE ((size_t)1 << 30)

/* tan of a in degrees, a in [-45, 45], exact at 0 and +-45. */
static double tan_deg(double a)
{
	if (a == 45.0)
		return 1.0;
	if (a == -45.0)
		return -1.0;
	if (a == 0.0)
		return 0.0;
	double t = tan(a * (3.14159265358979323846 / 180.0));
	/* An angle a hair inside +-45 may round to pi/4 on conversion. */
	return t > 1.0 ? 1.0 : t < -1.0 ? -1.0 : t;
}

int align_yaw_sector(double yaw, int *sector, double *slope)
{
	if (!isfinite(yaw))
		return ALIGN_EANGLE;
	/* remainder() is exact, and every subtraction below is exact by
	 * Sterbenz's lemma, so the sector test never rounds. */
	double r = remainder(yaw, 360.0), s;
	int sec;
	if (r >= -45.0 && r <= 45.0) {
		sec = 0;
		s = tan_deg(r);
	} else if (r > 45.0 && r < 135.0) {
		sec = 1;
		s = -tan_deg(r - 90.0); /* cot r */
	} else if (r >= 135.0 || r <= -135.0) {
		sec = 2;
		s = tan_deg(r > 0 ? r - 180.0 : r + 180.0);
	} else {
		sec = 3;
		s = -tan_deg(r + 90.0);
	}
	if (sector)
		*sector = sec;
	if (slope)
		*slope = s + 0.0; /* no negative zero */
	return 0;
}

int align_sector_major(int sector)
{
	return (sector & 1) ? ALIGN_MAJOR_X : ALIGN_MAJOR_Z;
}

int align_pattern(size_t n, size_t extent, double slope, int32_t *P)
{
	if (!P || n == 0 || n > ALIGN__MAX_SIDE || extent == 0 || extent > n ||
	    !(slope >= -1.0 && slope <= 1.0))
		return ALIGN_EINVAL;
	/* (k - c) * s + 1/2 with c = (extent-1)/2, written over the integer
	 * 2k - (extent-1) so that slopes 0 and +-1 are computed exactly. */
	double off = (double)extent - 1.0;
	for (size_t k = 0; k < n; k++)
		P[k] = (int32_t)floor(((2.0 * (double)k - off) * slope + 1.0) * 0.5);
	return 0;
}

size_t align__side_max(void)
{
	return ALIGN__MAX_SIDE;
}

/* Pattern extent: the volume's length along the plane axis of a sector. */
size_t align__plane_extent(int sector, size_t nx, size_t nz)
{
	return align_sector_major(sector) == ALIGN_MAJOR_Z ? nz : nx;
}

/* Intercept shown by slot i in a sector's frame (align.h table), mod n. */
size_t align__intercept(int sector, size_t i, size_t n, size_t nx, size_t nz)
{
	int64_t ax = ((int64_t)nx - 1) / 2, az = ((int64_t)nz - 1) / 2;
	int64_t bx = (int64_t)nx / 2, bz = (int64_t)nz / 2, e;
	switch (sector) {
	case 0: e = (int64_t)i; break;
	case 1: e = ax + az - (int64_t)i; break;
	case 2: e = ax + az + bx - bz - (int64_t)i; break;
	default: e = (int64_t)i + bz - bx; break;
	}
	int64_t m = e % (int64_t)n;
	return (size_t)(m < 0 ? m + (int64_t)n : m);
}

/* +1 where slot numbers grow with the intercept, -1 where they fall. */
int align__sigma(int sector)
{
	return (sector == 1 || sector == 2) ? -1 : 1;
}
