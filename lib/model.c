/* The communication model (align/model.h): rotations costed plan by plan. */
#include <math.h>
#include <string.h>
#include "internal.h"

int align_model_rotation(size_t n, double start, double end, double step,
                         align_rotation_cost *out)
{
	if (!out)
		return ALIGN_EINVAL;
	if (!isfinite(start) || !isfinite(end) || !isfinite(step))
		return ALIGN_EANGLE;
	if (n == 0 || !(step > 0) || end < start)
		return ALIGN_EINVAL;
	/* Count angles by index so 0.1-degree steps do not drift past end. */
	double span = (end - start) / step;
	if (span > 1e6)
		return ALIGN_EINVAL;
	size_t steps = (size_t)floor(span + 1e-9);
	memset(out, 0, sizeof *out);
	for (size_t i = 0; i < steps; i++) {
		align_plan *p;
		align_stats st;
		int rc = align_plan_create(&p, n, n, n, start + (double)i * step,
		                           start + (double)(i + 1) * step, 0);
		if (rc)
			return rc;
		rc = align_plan_count(p, NULL, &st);
		align_plan_destroy(p);
		if (rc)
			return rc;
		align_stats_add(&out->total, &st);
	}
	out->angles = steps + 1;
	out->unit_shifts = (double)out->total.unit_shifts / (double)out->angles;
	out->long_shifts = (double)out->total.long_shifts / (double)out->angles;
	out->ring_rounds = (double)out->total.ring_rounds / (double)out->angles;
	return 0;
}
