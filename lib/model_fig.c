/*
 * The paper's comparison (align/model.h, "The paper's comparison"): one
 * entry point that costs a frame of any of the three algorithms.
 * Alignment is costed by the library's own plans on a real layout, so its
 * numbers are exactly what align_dvol_execute() would measure.
 */
#include <math.h>
#include "model_int.h"

const char *align_model_algo_name(int algo)
{
	switch (algo) {
	case ALIGN_ALGO_ALIGN: return "align";
	case ALIGN_ALGO_SHEAR3: return "shear3";
	case ALIGN_ALGO_LINE: return "line";
	default: return NULL;
	}
}

static int align_cost(size_t n, unsigned nodes, double from, double to,
                      align_stats *out)
{
	align_layout_desc desc = {n, n, n, 1, nodes, ALIGN_PART_SLAB, 0};
	align_layout *l;
	align_plan *p;
	int rc = align_layout_create(&l, &desc);
	if (rc)
		return rc;
	rc = align_plan_create_for(&p, l, from, to, 0);
	if (rc == 0) {
		rc = align_plan_count(p, l, out);
		align_plan_destroy(p);
	}
	align_layout_destroy(l);
	return rc;
}

int align_model_step(int algo, size_t n, unsigned nodes, double from_deg,
                     double to_deg, align_stats *out)
{
	if (!out || !align_model_algo_name(algo))
		return ALIGN_EINVAL;
	if (n == 0 || n > ALIGN__MODEL_MAX_N)
		return ALIGN_EDIMS;
	if (nodes == 0 || nodes > n)
		return ALIGN_ENODES;
	if (!isfinite(from_deg) || !isfinite(to_deg))
		return ALIGN_EANGLE;
	if (algo == ALIGN_ALGO_ALIGN)
		return align_cost(n, nodes, from_deg, to_deg, out);
	double r = remainder(to_deg, 360.0);
	if (r < -45.0 || r > 45.0)
		return ALIGN_ERANGE;
	if (algo == ALIGN_ALGO_SHEAR3)
		return align__model_shear(n, nodes, r, out);
	return align__model_line(n, nodes, r, out);
}
