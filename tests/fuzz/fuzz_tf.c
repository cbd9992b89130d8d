/*
 * The transfer-function parser on arbitrary bytes, and the queries on what
 * it accepts.  Checked beyond "no crash": an error leaves *out untouched
 * and explains itself; the points are in order, with colours in [0, 1] and
 * finite opacity >= 0; align_tf_eval() stays within its neighbours' range
 * and align_tf_max_alpha(); and empty-space skipping never calls an
 * interval empty where align_tf_eval() finds opacity -- a wrong "empty"
 * would drop visible samples from a frame.
 */
#include <float.h>
#include <math.h>
#include <string.h>
#include "align.h"
#include "fuzz.h"

static void eval_ok(const align_tf *tf, double x)
{
	float c[4];
	align_tf_eval(tf, x, c);
	for (int k = 0; k < 3; k++)
		FUZZ_CHECK(c[k] >= 0 && c[k] <= 1);
	FUZZ_CHECK(c[3] >= 0 && c[3] <= align_tf_max_alpha(tf));
	if (c[3] > 0) {
		FUZZ_CHECK(!align_tf_empty(tf, x, x));
		FUZZ_CHECK(!align_tf_empty(tf, x, HUGE_VAL));
		FUZZ_CHECK(!align_tf_empty(tf, -HUGE_VAL, x));
	}
}

/* Where an interval [lo, hi] is called empty, sample it. */
static void empty_ok(const align_tf *tf, double lo, double hi)
{
	if (!align_tf_empty(tf, lo, hi))
		return;
	FUZZ_CHECK(align_tf_empty(tf, hi, lo));
	const double at[] = {lo, hi, lo * 0.5 + hi * 0.5, nextafter(lo, hi),
	                     nextafter(hi, lo)};
	for (size_t i = 0; i < sizeof at / sizeof at[0]; i++) {
		float c[4];
		align_tf_eval(tf, at[i], c);
		FUZZ_CHECK(c[3] == 0);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static char untouched;
	align_tf *tf = (align_tf *)(void *)&untouched;
	align_error err = {0, ""};
	int rc = align_tf_parse((const char *)data, size, &tf, &err);
	if (rc) {
		FUZZ_CHECK(rc < 0 && tf == (align_tf *)(void *)&untouched);
		FUZZ_CHECK(err.code == rc && err.msg[0] != '\0');
		FUZZ_CHECK(memchr(err.msg, '\0', sizeof err.msg) != NULL);
		return 0;
	}
	size_t n = align_tf_points(tf);
	FUZZ_CHECK(n >= 1 && n <= ALIGN_TF_MAX_POINTS);
	FUZZ_CHECK(align_tf_point(tf, n, NULL, NULL) == ALIGN_EINVAL);
	double prev = -HUGE_VAL, amax = 0;
	for (size_t i = 0; i < n; i++) {
		double v;
		float c[4];
		FUZZ_CHECK(align_tf_point(tf, i, &v, c) == 0);
		FUZZ_CHECK(isfinite(v) && v >= prev);
		for (int k = 0; k < 3; k++)
			FUZZ_CHECK(c[k] >= 0 && c[k] <= 1);
		FUZZ_CHECK(c[3] >= 0 && c[3] <= FLT_MAX);
		if (c[3] > amax)
			amax = c[3];
		prev = v;
	}
	FUZZ_CHECK(align_tf_max_alpha(tf) == amax);
	/* Sample at, between and just beside the points (the first 256: the
	 * queries are O(log n), the loop need not be O(n^2) to find bugs). */
	size_t m = n < 256 ? n : 256;
	double first, last;
	align_tf_point(tf, 0, &first, NULL);
	align_tf_point(tf, n - 1, &last, NULL);
	eval_ok(tf, -HUGE_VAL);
	eval_ok(tf, HUGE_VAL);
	eval_ok(tf, first - 1);
	eval_ok(tf, last + 1);
	float c[4];
	align_tf_eval(tf, NAN, c);
	FUZZ_CHECK(c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0);
	FUZZ_CHECK(!align_tf_empty(tf, NAN, 0) && !align_tf_empty(tf, 0, NAN));
	for (size_t i = 0; i < m; i++) {
		double v, w;
		align_tf_point(tf, i, &v, NULL);
		eval_ok(tf, v);
		eval_ok(tf, nextafter(v, -HUGE_VAL));
		eval_ok(tf, nextafter(v, HUGE_VAL));
		empty_ok(tf, v, v);
		empty_ok(tf, nextafter(v, -HUGE_VAL), v);
		empty_ok(tf, v, nextafter(v, HUGE_VAL));
		empty_ok(tf, -HUGE_VAL, v);
		empty_ok(tf, v, HUGE_VAL);
		if (i + 1 < n) {
			align_tf_point(tf, i + 1, &w, NULL);
			eval_ok(tf, v * 0.5 + w * 0.5);
			empty_ok(tf, v, w);
			empty_ok(tf, nextafter(v, HUGE_VAL), nextafter(w, -HUGE_VAL));
			empty_ok(tf, v * 0.5 + w * 0.5, w);
		}
	}
	align_tf_destroy(tf);
	return 0;
}
