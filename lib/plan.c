/*
 * Plans (align.h, "Plans").  A plan is the list of states a volume passes
 * through between two angles: the start, a state at each 45-degree boundary
 * it crosses (on both sides of the switch), and the end.  Step j goes from
 * state j to state j+1; a shift when the sector stays, a switch when it
 * changes.  Inverting a plan is then just reversing the list.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "internal.h"

#define MAX_STATES 8

struct align_plan {
	size_t n, nx, nz;
	size_t nstates;
	int sector[MAX_STATES];
	int32_t *pattern[MAX_STATES]; /* n entries each */
	int32_t *shift[MAX_STATES];   /* step j's displacements, or NULL */
	unsigned rounds[MAX_STATES];
	double from, to;              /* its yaws, and in which frame at a boundary */
	int from_alt, to_alt;
};

/* Is s a step of p?  Written so that s = SIZE_MAX cannot wrap. */
static int is_step(const align_plan *p, size_t s)
{
	return p && p->nstates > 1 && s < p->nstates - 1;
}

void align_plan_destroy(align_plan *p)
{
	if (!p)
		return;
	for (size_t j = 0; j < MAX_STATES; j++) {
		free(p->pattern[j]);
		free(p->shift[j]);
	}
	free(p);
}

static int push_state(align_plan *p, int sector, double slope)
{
	if (p->nstates == MAX_STATES)
		return ALIGN_ESTATE; /* cannot happen: at most 2 boundaries */
	int32_t *P = malloc(p->n * sizeof *P);
	if (!P)
		return ALIGN_ENOMEM;
	size_t ext = align__plane_extent(sector, p->nx, p->nz);
	int rc = align_pattern(p->n, ext, slope, P);
	if (rc) {
		free(P);
		return rc;
	}
	/* A shift that moves nothing is no step at all. */
	size_t last = p->nstates - 1;
	if (p->nstates && p->sector[last] == sector &&
	    memcmp(p->pattern[last], P, p->n * sizeof *P) == 0) {
		free(P);
		return 0;
	}
	p->sector[p->nstates] = sector;
	p->pattern[p->nstates++] = P;
	return 0;
}

/* Derive each shift step's displacements and rounds from its two states. */
static int finish(align_plan *p)
{
	for (size_t j = 0; j + 1 < p->nstates; j++) {
		free(p->shift[j]);
		p->shift[j] = NULL;
		p->rounds[j] = 0;
		if (p->sector[j] != p->sector[j + 1])
			continue;
		int32_t *d = malloc(p->n * sizeof *d);
		if (!d)
			return ALIGN_ENOMEM;
		int sigma = align__sigma(p->sector[j]);
		unsigned m = 0;
		for (size_t k = 0; k < p->n; k++) {
			int32_t v = -sigma * (p->pattern[j + 1][k] - p->pattern[j][k]);
			unsigned a = (unsigned)(v < 0 ? -v : v);
			d[k] = v;
			if (a > m)
				m = a;
		}
		p->shift[j] = d;
		p->rounds[j] = m;
	}
	return 0;
}

/* The end of building a plan: derive its steps and hand it out, or free it. */
static int complete(align_plan *p, int rc, align_plan **out)
{
	if (rc == 0)
		rc = finish(p);
	if (rc) {
		align_plan_destroy(p);
		return rc;
	}
	*out = p;
	return 0;
}

/* Boundary b (0..3) lies between sectors b and b+1 at 45 + 90b degrees,
 * where the slope is +1 for even b and -1 for odd b in both frames. */
static double boundary_slope(int b)
{
	return (b & 1) ? -1.0 : 1.0;
}

/* Sector of an angle's state honouring the ALT flag at a boundary. */
static int state_of(double yaw, int alt, int *sector, double *slope)
{
	int rc = align_yaw_sector(yaw, sector, slope);
	if (rc || !alt || fabs(*slope) != 1.0 || (*sector & 1))
		return rc;
	/* A boundary: which x-major neighbour shares it? */
	double r = remainder(yaw, 360.0);
	if (r == 45.0 || r == 135.0)
		*sector = 1;
	else if (r == -45.0 || r == -135.0)
		*sector = 3;
	return 0;
}

int align_plan_create(align_plan **out, size_t n, size_t nx, size_t nz,
                      double from, double to, unsigned flags)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (!isfinite(from) || !isfinite(to))
		return ALIGN_EANGLE;
	if (n == 0 || n > align__side_max() || nx == 0 || nz == 0 || nx > n ||
	    nz > n || (flags & ~(ALIGN_FROM_ALT | ALIGN_TO_ALT)))
		return ALIGN_EINVAL;
	int sa, sb;
	double ta, tb;
	state_of(from, (flags & ALIGN_FROM_ALT) != 0, &sa, &ta);
	state_of(to, (flags & ALIGN_TO_ALT) != 0, &sb, &tb);

	align_plan *p = calloc(1, sizeof *p);
	if (!p)
		return ALIGN_ENOMEM;
	p->n = n;
	p->nx = nx;
	p->nz = nz;
	p->from = from;
	p->from_alt = (flags & ALIGN_FROM_ALT) != 0;
	p->to = to;
	p->to_alt = (flags & ALIGN_TO_ALT) != 0;
	int rc = push_state(p, sa, ta);

	/* Boundaries to cross: the shorter way round; for opposite sectors the
	 * sign of the angular difference decides. */
	int ccw = (sb - sa + 4) % 4, dir = 0, count = 0;
	if (ccw == 1 || ccw == 3) {
		dir = ccw == 1 ? 1 : -1;
		count = 1;
	} else if (ccw == 2) {
		double delta = remainder(remainder(to, 360.0) - remainder(from, 360.0), 360.0);
		dir = delta >= 0 ? 1 : -1;
		count = 2;
	}
	int s = sa;
	for (int c = 0; c < count && rc == 0; c++) {
		int b = dir > 0 ? s : (s + 3) % 4;
		int next = dir > 0 ? (s + 1) % 4 : (s + 3) % 4;
		rc = push_state(p, s, boundary_slope(b));
		if (rc == 0)
			rc = push_state(p, next, boundary_slope(b));
		s = next;
	}
	if (rc == 0)
		rc = push_state(p, sb, tb);
	return complete(p, rc, out);
}

int align_plan_create_for(align_plan **out, const align_layout *l, double from,
                          double to, unsigned flags)
{
	if (!out || !l)
		return ALIGN_EINVAL;
	const align_layout_desc *d = align_layout_desc_of(l);
	return align_plan_create(out, align_layout_side(l), d->nx, d->nz, from, to,
	                         flags);
}

int align_plan_inverse(align_plan **out, const align_plan *src)
{
	if (!out || !src)
		return ALIGN_EINVAL;
	*out = NULL;
	align_plan *p = calloc(1, sizeof *p);
	if (!p)
		return ALIGN_ENOMEM;
	p->n = src->n;
	p->nx = src->nx;
	p->nz = src->nz;
	p->from = src->to;
	p->from_alt = src->to_alt;
	p->to = src->from;
	p->to_alt = src->from_alt;
	int rc = 0;
	for (size_t j = 0; j < src->nstates && rc == 0; j++) {
		size_t from = src->nstates - 1 - j;
		p->sector[j] = src->sector[from];
		p->pattern[j] = malloc(p->n * sizeof(int32_t));
		if (!p->pattern[j])
			rc = ALIGN_ENOMEM;
		else
			memcpy(p->pattern[j], src->pattern[from], p->n * sizeof(int32_t));
		p->nstates = j + 1;
	}
	return complete(p, rc, out);
}

size_t align_plan_side(const align_plan *p)
{
	return p ? p->n : 0;
}

size_t align_plan_steps(const align_plan *p)
{
	return p && p->nstates ? p->nstates - 1 : 0;
}

int align_plan_step_kind(const align_plan *p, size_t s)
{
	if (!is_step(p, s))
		return ALIGN_EINVAL;
	return p->sector[s] == p->sector[s + 1] ? ALIGN_STEP_SHIFT : ALIGN_STEP_SWITCH;
}

const int32_t *align_plan_shifts(const align_plan *p, size_t s)
{
	return is_step(p, s) ? p->shift[s] : NULL;
}

unsigned align_plan_step_rounds(const align_plan *p, size_t s)
{
	return is_step(p, s) ? p->rounds[s] : 0;
}

int align_plan_start_sector(const align_plan *p)
{
	return p ? p->sector[0] : ALIGN_EINVAL;
}

int align_plan_end_sector(const align_plan *p)
{
	return p && p->nstates ? p->sector[p->nstates - 1] : ALIGN_EINVAL;
}

const int32_t *align_plan_start_pattern(const align_plan *p)
{
	return p ? p->pattern[0] : NULL;
}

const int32_t *align_plan_end_pattern(const align_plan *p)
{
	return p && p->nstates ? p->pattern[p->nstates - 1] : NULL;
}

void align__plan_end(const align_plan *p, double *yaw, int *alt)
{
	*yaw = p->to;
	*alt = p->to_alt;
}

/* State j (before step j) for the executors. */
int align__plan_state(const align_plan *p, size_t j, const int32_t **pattern)
{
	*pattern = p->pattern[j];
	return p->sector[j];
}

void align__plan_dims(const align_plan *p, size_t *nx, size_t *nz)
{
	*nx = p->nx;
	*nz = p->nz;
}
