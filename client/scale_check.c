/*
 * alignctl model scale --check: the model's prediction for rings on this
 * machine -- P alignd on 127.0.0.1 sharing its processors, loopback links
 * -- against `render --ring --stats` on such rings, started here as bench
 * speed starts them.  The error is (predicted - measured) / measured.
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "bench_speed.h"
#include "scale.h"

/* Angles step, 2 step, ... <= 45: the model's frames. */
static int write_turn(const char *path, const scale_frames *fr, double step)
{
	FILE *f = fopen(path, "w");
	if (!f)
		return cli_error("%s: cannot write", path);
	for (size_t i = 1; i <= fr->frames; i++)
		fprintf(f, "%.9g\n", (double)i * step);
	return fclose(f) ? cli_error("%s: write error", path) : CLI_OK;
}

static void *spin(void *arg)
{
	double *cpu = arg, end = scale_clock(0) + 0.25;
	while (scale_clock(0) < end)
		;
	*cpu = scale_clock(1);
	return NULL;
}

/* Processors that p busy threads get now, together: what the machine's
 * other work leaves a ring of p nodes (up to min(p, processors)). */
static double cpu_share(unsigned p)
{
	pthread_t th[LOCALRING_MAX];
	double cpu[LOCALRING_MAX] = {0}, sum = 0, w0 = scale_clock(0);
	unsigned started = 0;
	while (started < p && pthread_create(&th[started], NULL, spin, &cpu[started]) == 0)
		started++;
	for (unsigned i = 0; i < started; i++) {
		pthread_join(th[i], NULL);
		sum += cpu[i];
	}
	return sum / (scale_clock(0) - w0);
}

typedef struct run {
	double fps, share, pred;
	scale_cost cost;
} run;

/* `runs` renders of the turn on ring r, each predicted with the share of
 * the processors p nodes get (the mean of a probe before and after it); the run with
 * the most frames per second into *best.  0 or -1. */
static int measure(bench *b, const localring *r, const char *tf, const char *angles,
                   const scale_calib *c, const scale_params *pp, const scale_frames *fr,
                   const scale_counts *ct, unsigned runs, run *best)
{
	char *argv[] = {(char *)b->alignctl, "render", "--ring", (char *)r->file, "--tf", (char *)tf,
	                "--angles", (char *)angles, "--out", "-", "--stats", NULL};
	best->fps = -1;
	for (unsigned i = 0; i < runs; i++) {
		run x;
		double wall, before = cpu_share(ct->nodes);
		x.fps = bench_run_fps(b, argv, (unsigned)fr->frames, &wall, "check");
		if (isnan(x.fps))
			return -1;
		x.share = (before + cpu_share(ct->nodes)) / 2;
		/* This machine: loopback links, the processors the share says. */
		scale_link here = {0, x.share};
		scale_cost cost[SCALE_NALGO];
		scale_predict(c, pp, fr, ct, &here, cost);
		x.cost = cost[SCALE_ALIGN];
		x.pred = 1 / x.cost.total;
		if (x.fps > best->fps)
			*best = x;
	}
	return 0;
}

int scale_check(const scale_calib *c, const scale_params *pp, const char *alignd,
                const size_t *sizes, size_t nsizes, unsigned maxp, unsigned runs, int csv)
{
	bench b;
	if (scale_scratch(&b, alignd))
		return CLI_FAIL;
	char tf[300], angles[300];
	snprintf(tf, sizeof tf, "%s/sphere.tf", b.tmp);
	snprintf(angles, sizeof angles, "%s/turn", b.tmp);
	FILE *tff = fopen(tf, "w");
	if (!tff || fputs(SCALE_TF, tff) < 0 || fclose(tff))
		return scale_scratch_done(&b, cli_error("%s: cannot write", tf));
	if (csv)
		printf("n,nodes,cpu_share,measured_fps,predicted_fps,error_pct,predicted_ms,render_ms,"
		       "local_ms,comm_ms,warp_ms,display_ms\n");
	else
		printf("\nCheck: render --ring --stats on P alignd on 127.0.0.1 (loopback links),"
		       " the sphere phantom turned 0..45 by %g degrees; the best of %u runs, each\n"
		       "predicted for the processors P busy threads got just before and after it"
		       " (cpu: other work takes the rest of %g);\nerror = (predicted - measured) / measured\n\n"
		       "    N  P   cpu  measured fps  predicted fps   error   predicted ms"
		       " = render + local + comm + warp + display\n", pp->step, runs, c->cores);
	int rc = CLI_OK;
	for (size_t s = 0; s < nsizes && rc == CLI_OK; s++) {
		scale_frames fr;
		int e = scale_frames_of(sizes[s], pp, &fr);
		if (e)
			return scale_scratch_done(&b, cli_align_error(e, "model scale --check"));
		if (write_turn(angles, &fr, pp->step))
			return scale_scratch_done(&b, CLI_FAIL);
		for (unsigned p = 1; p <= maxp && rc == CLI_OK; p++) {
			scale_counts ct;
			if ((e = scale_count(pp, &fr, p, &ct)) != 0)
				return scale_scratch_done(&b, cli_align_error(e, "model scale --check"));
			localring r;
			if (bench_ring_start(&b, &r, p)) {
				rc = CLI_FAIL;
				break;
			}
			run x = {0, 0, 0, {0}};
			if (bench_submit(&b, &r, fr.n, "slab", 0) ||
			    measure(&b, &r, tf, angles, c, pp, &fr, &ct, runs, &x)) {
				localring_stop(&r);
				rc = CLI_FAIL;
				break;
			}
			localring_stop(&r);
			localring_remove(&r);
			const scale_cost *o = &x.cost;
			double err = (x.pred - x.fps) / x.fps * 100;
			if (csv)
				printf("%zu,%u,%.3f,%.4g,%.4g,%.2f,%.4g,%.4g,%.4g,%.4g,%.4g,%.4g\n", fr.n, p,
				       x.share, x.fps, x.pred, err, o->total * 1e3, o->render * 1e3,
				       o->local * 1e3, o->comm * 1e3, o->warp * 1e3, o->display * 1e3);
			else
				printf("%5zu %2u %5.2f %13.2f %14.2f %+6.1f%% %13.2f = %.2f + %.2f + %.2f + "
				       "%.2f + %.2f\n", fr.n, p, x.share, x.fps, x.pred, err, o->total * 1e3,
				       o->render * 1e3, o->local * 1e3, o->comm * 1e3, o->warp * 1e3,
				       o->display * 1e3);
			fflush(stdout);
		}
	}
	return scale_scratch_done(&b, rc);
}
