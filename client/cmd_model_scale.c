/* alignctl model scale: the scaling model's table, calibration and check. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "localring.h"
#include "scale.h"

static void usage(FILE *f)
{
	fprintf(f,
	"usage: alignctl model scale [--calibration FILE | --calibrate FILE] [--check]\n"
	"         [--n LIST] [--nodes LIST] [--links LIST] [--step DEG] [--voxel-bytes B]\n"
	"         [--pixel-bytes B] [--frame-bytes B] [--check-n LIST] [--check-nodes P]\n"
	"         [--runs K] [--alignd PATH] [--csv]\n"
	"\n"
	"Predicted time per frame and frames per second of an N^3 u8 volume turned\n"
	"0..45 degrees by DEG (default 1; frames DEG, 2 DEG, ... 45, means over them) on\n"
	"P machines joined by links of the given rates, for incremental alignment as\n"
	"alignd runs it (align), the three-pass shear (shear3) and sort-last rendering\n"
	"with binary-swap (bswap) or radix-k (radixk) compositing as IceT does them.\n"
	"  --n LIST          volume sides (default 256,512,1024,2048)\n"
	"  --nodes LIST      machines (default 1,2,4,8,16,32,64; at most N)\n"
	"  --links LIST      link rates in Gbit/s (default 1,10,100)\n"
	"  --voxel-bytes B   bytes per voxel (default 1); --pixel-bytes B: per ray of a\n"
	"                    tile or pixel of a sort-last image (default 16, RGBA float);\n"
	"                    --frame-bytes B: per pixel of the frame sent to the client\n"
	"                    (default 16, as the ring sends it now)\n"
	"  --calibration FILE  this machine's costs from FILE (written by --calibrate);\n"
	"                    without it they are measured first (about 10 s; alignd is\n"
	"                    started for the ring's round time)\n"
	"  --calibrate FILE  measure (or with --calibration, read), write FILE ('-':\n"
	"                    nowhere), print it, stop\n"
	"  --check           then start rings of 1..P alignd on 127.0.0.1 (--check-nodes,\n"
	"                    default 4), render the same turn of a sphere phantom of each\n"
	"                    --check-n size (default 128,256) with 'render --ring --stats',\n"
	"                    best of --runs K (default 3), and print measured and predicted\n"
	"                    fps and the error per P; each run is predicted for loopback\n"
	"                    links and the processors P busy threads got just before and\n"
	"                    after it\n"
	"                    (other work on the machine takes the rest)\n"
	"  --alignd PATH     the daemon (default: ALIGND, or beside this alignctl)\n"
	"  --csv             one row per algorithm, N, P, link: algo,n,nodes,link_gbps,\n"
	"                    frame_ms,fps,render_ms,local_ms,comm_ms,composite_ms,warp_ms,\n"
	"                    display_ms,rounds,hops,link_bytes,plan_bytes,plan_link_bytes,\n"
	"                    radix (with --check, its table's CSV follows)\n"
	"\n");
	fprintf(f,
	"Costs (calibration; 'model scale --calibrate -' lists them), processor time\n"
	"and the best of a few runs, so that other work on the machine counts little:\n"
	"ns per sample of a 1-thread local render of the sphere phantom at 128^3 in\n"
	"1-degree steps (and its samples per voxel: the scene's transparency), ns per\n"
	"cell of a moving plane for alignment inside a node, ns per pixel of the warp,\n"
	"of an RGBA 'over', of the client's decode and write, ns per voxel of a linear\n"
	"resampling pass; wall time: one ring round between 2 alignd on loopback\n"
	"(alpha), raw TCP's rate on loopback.\n"
	"\n"
	"Assumptions, every algorithm alike:\n"
	"  one core per machine renders (alignd renders on one thread); the frames'\n"
	"  samples are those of the calibration scene scaled by N^3 and shared evenly by\n"
	"  the P machines (sort-last is given the same samples, so early ray termination\n"
	"  is not lost across bricks, and images are dense: no bounding boxes or\n"
	"  run-length encoding -- both favour or disfavour it by the scene); every message\n"
	"  costs alpha (the same software on every link speed: a switch adds 1-50 us);\n"
	"  a byte costs the larger of 8/rate and 1/(loopback TCP rate); a node sends on\n"
	"  one link at a time; stages and frames do not overlap; the view reaches the\n"
	"  machines and the frame goes to the client over a link of the same rate (the\n"
	"  display column, the same for all).\n"
	"align   the view goes round the ring (P-1 hops); alignment rounds and the\n"
	"        busiest link's bytes from the library's plans (align_model_step), each\n"
	"        frame from the one before; local moves at ns_local; ray casting; tiles\n"
	"        (base image columns, nu x nv x pixel bytes) go to the entry the\n"
	"        shorter way round, store and forward, into its two links at once:\n"
	"        floor(P/2)(alpha + tile bytes) on the busier; the warp at the entry.\n"
	"shear3  every frame from the initial state (it is not incremental): three\n"
	"        resampling passes of N^3 voxels shared by the nodes; the middle one's\n"
	"        rounds and busiest link from ALIGN_ALGO_SHEAR3 (a lower bound: no\n"
	"        interpolation pad); then as align, without a warp.\n"
	"bswap   no data moves; the view goes down a tree (log2 P hops); W x H images\n"
	"        (the default frame, ceil of the diagonal); log2 P rounds, each\n"
	"        alpha + half the piece's bytes + compositing that half; P not a power\n"
	"        of two first folds the extra nodes' whole images (one more round);\n"
	"        then the pieces are gathered at one node: (P-1)(alpha + piece).\n"
	"radixk  rounds of k_i with prod k_i = P, chosen per P and link as the cheapest\n"
	"        ordered factorisation: k-1 messages of a k-th of the piece in turn, the\n"
	"        compositing of each overlapped with receiving the next (k = 2 is a\n"
	"        binary-swap round); the same gather.\n");
}

/* A list of positive numbers, at most cap (cli_parse_reals); count or -1. */
static int parse_list(const char *s, double *out, int cap, int whole)
{
	int k = cli_parse_reals(s, out, cap);
	for (int i = 0; i < k; i++)
		if (!(out[i] > 0) || (whole && out[i] != floor(out[i])))
			return -1;
	return k;
}

typedef struct opts {
	double n[16], nodes[64], links[8], check_n[8];
	int nn, nnodes, nlinks, ncheck;
	size_t check_p, runs;
	scale_params pp;
	const char *calibration, *calibrate, *alignd;
	int check, csv;
} opts;

/* The parameter a real-valued option sets, or NULL. */
static double *real_opt(const char *a, scale_params *pp)
{
	return strcmp(a, "--step") == 0 ? &pp->step
	       : strcmp(a, "--voxel-bytes") == 0 ? &pp->voxel_bytes
	       : strcmp(a, "--pixel-bytes") == 0 ? &pp->pixel_bytes
	       : strcmp(a, "--frame-bytes") == 0 ? &pp->frame_bytes : NULL;
}

/* 0, -1 after --help, or a CLI_ code. */
static int parse(int argc, char **argv, opts *o)
{
	static const struct option lo[] = {
		{"help", no_argument, NULL, 'h'}, {"csv", no_argument, NULL, 'c'},
		{"check", no_argument, NULL, 'C'},
#define V(name) {name, required_argument, NULL, 'v'}
		V("n"), V("nodes"), V("links"), V("check-n"), V("check-nodes"), V("runs"),
		V("calibration"), V("calibrate"), V("alignd"), V("step"), V("voxel-bytes"),
		V("pixel-bytes"), V("frame-bytes"),
#undef V
		{NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "model", "model scale", usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		if (c < 0)
			return c == CLI_OPT_HELP ? -1 : CLI_USAGE;
		if (c == 'c' || c == 'C') {
			*(c == 'c' ? &o->csv : &o->check) = 1;
			continue;
		}
		const char *v = g.arg;
		char a[32];
		snprintf(a, sizeof a, "--%s", lo[g.index].name);
		int k = 0, bad = 0;
		double d, *dst;
		if (strcmp(a, "--n") == 0)
			bad = (k = o->nn = parse_list(v, o->n, 16, 1)) < 0;
		else if (strcmp(a, "--nodes") == 0)
			bad = (k = o->nnodes = parse_list(v, o->nodes, 64, 1)) < 0;
		else if (strcmp(a, "--links") == 0)
			bad = (k = o->nlinks = parse_list(v, o->links, 8, 0)) < 0;
		else if (strcmp(a, "--check-n") == 0)
			bad = (k = o->ncheck = parse_list(v, o->check_n, 8, 1)) < 0;
		else if (strcmp(a, "--check-nodes") == 0)
			bad = cli_parse_size(v, &o->check_p) || o->check_p == 0 ||
			      o->check_p > LOCALRING_MAX;
		else if (strcmp(a, "--runs") == 0)
			bad = cli_parse_size(v, &o->runs) || o->runs == 0 || o->runs > 20;
		else if (strcmp(a, "--calibration") == 0)
			o->calibration = v;
		else if (strcmp(a, "--calibrate") == 0)
			o->calibrate = v;
		else if (strcmp(a, "--alignd") == 0)
			o->alignd = v;
		else if ((dst = real_opt(a, &o->pp)) != NULL) {
			bad = cli_parse_double(v, &d) || !(d > 0) || d > (dst == &o->pp.step ? 45 : 1e3);
			*dst = d;
		}
		if (bad || k < 0)
			return cli_usage("model", "model scale: bad value '%s' for %s", v, a);
	}
	for (int i = 0; i < o->nn; i++)
		if (o->n[i] < 2 || o->n[i] > 4096)
			return cli_usage("model", "model scale: --n %g is not in 2..4096", o->n[i]);
	for (int i = 0; i < o->nnodes; i++)
		if (o->nodes[i] > 4096)
			return cli_usage("model", "model scale: --nodes %g is more than 4096", o->nodes[i]);
	/* A size's rows stop at P = N: some pair must be left to print. */
	double least = o->nnodes ? o->nodes[0] : 1, most = 0;
	for (int i = 0; i < o->nnodes; i++)
		least = o->nodes[i] < least ? o->nodes[i] : least;
	for (int i = 0; i < o->nn; i++)
		most = o->n[i] > most ? o->n[i] : most;
	if (o->nn && o->nnodes && least > most)
		return cli_usage("model", "model scale: every --nodes is above every --n (%g > %g): "
		                 "a ring has at most N machines, so there is no row", least, most);
	for (int i = 0; i < o->ncheck; i++)
		if (o->check_n[i] < 16 || o->check_n[i] > 512)
			return cli_usage("model", "model scale: --check-n %g is not in 16..512",
			                 o->check_n[i]);
	return 0;
}

static void print_block(const scale_frames *fr, double gbps, const scale_calib *c,
                        const scale_cost (*cost)[SCALE_NALGO], const double *nodes, int np)
{
	double n3 = (double)fr->n * fr->n * fr->n;
	printf("\nN = %zu (frame %.0f x %.0f, base image %.0f rays, %.3g M samples per frame),"
	       " %g Gbit/s links\n"
	       "       ------------- align (ours), ms per frame ------------  shear3"
	       "    bswap          radixk\n"
	       "   P   frame    fps  render  local    comm   warp  display     fps"
	       "      fps rounds      fps  k\n",
	       fr->n, sqrt(fr->pixels), sqrt(fr->pixels), fr->base_rays,
	       c->samples_per_voxel * n3 / 1e6, gbps);
	for (int i = 0; i < np; i++) {
		const scale_cost *o = cost[i];
		const scale_cost *a = &o[SCALE_ALIGN];
		printf("%4.0f %7.4g %6.3g %7.4g %6.3g %7.3g %6.3g %8.3g %7.3g %8.3g %6.0f %8.3g  %s\n",
		       nodes[i], a->total * 1e3, 1 / a->total, a->render * 1e3, a->local * 1e3,
		       a->comm * 1e3, a->warp * 1e3, a->display * 1e3, 1 / o[SCALE_SHEAR3].total,
		       1 / o[SCALE_BSWAP].total, o[SCALE_BSWAP].rounds, 1 / o[SCALE_RADIXK].total,
		       o[SCALE_RADIXK].radix);
	}
}

static void print_csv(const scale_frames *fr, double gbps, const scale_cost *o, double nodes)
{
	for (int a = 0; a < SCALE_NALGO; a++, o++)
		printf("%s,%zu,%.0f,%g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
		       "%.6g,%s\n", scale_algo_name(a), fr->n, nodes, gbps, o->total * 1e3,
		       1 / o->total, o->render * 1e3, o->local * 1e3, o->comm * 1e3,
		       o->composite * 1e3, o->warp * 1e3, o->display * 1e3, o->rounds, o->hops,
		       o->link_bytes, o->plan_bytes, o->plan_link_bytes, o->radix);
}

/* Every N, P, link of o; CLI_OK or CLI_FAIL. */
static int table(const opts *o, const scale_calib *c)
{
	if (o->csv)
		printf("algo,n,nodes,link_gbps,frame_ms,fps,render_ms,local_ms,comm_ms,composite_ms,"
		       "warp_ms,display_ms,rounds,hops,link_bytes,plan_bytes,plan_link_bytes,radix\n");
	scale_cost (*cost)[SCALE_NALGO] = malloc(64 * sizeof *cost);
	scale_counts *ct = malloc(64 * sizeof *ct);
	double nodes[64];
	int rc = cost && ct ? 0 : ALIGN_ENOMEM;
	for (int i = 0; rc == 0 && i < o->nn; i++) {
		scale_frames fr;
		int np = 0;
		rc = scale_frames_of((size_t)o->n[i], &o->pp, &fr);
		/* The library's counts once per P: the shear's take a while. */
		for (int j = 0; rc == 0 && j < o->nnodes; j++)
			if (o->nodes[j] <= o->n[i]) {
				nodes[np] = o->nodes[j];
				rc = scale_count(&o->pp, &fr, (unsigned)o->nodes[j], &ct[np++]);
			}
		for (int l = 0; rc == 0 && l < o->nlinks; l++) {
			scale_link link = {o->links[l], 0};
			for (int j = 0; j < np; j++) {
				scale_predict(c, &o->pp, &fr, &ct[j], &link, cost[j]);
				if (o->csv)
					print_csv(&fr, link.gbps, cost[j], nodes[j]);
			}
			if (!o->csv)
				print_block(&fr, link.gbps, c, (const scale_cost(*)[SCALE_NALGO])cost, nodes,
				            np);
		}
	}
	free(cost);
	free(ct);
	return rc ? cli_align_error(rc, "model scale") : CLI_OK;
}

int cmd_model_scale(int argc, char **argv)
{
	opts o = {.n = {256, 512, 1024, 2048}, .nn = 4, .nodes = {1, 2, 4, 8, 16, 32, 64},
	          .nnodes = 7, .links = {1, 10, 100}, .nlinks = 3, .check_n = {128, 256},
	          .ncheck = 2, .check_p = 4, .runs = 3, .pp = {1, 1, 16, 16}};
	int rc = parse(argc, argv, &o);
	if (rc)
		return rc < 0 ? CLI_OK : rc;
	char dpath[1100];
	if (!o.alignd)
		o.alignd = getenv("ALIGND");
	if (!o.alignd && localring_find_alignd(dpath, sizeof dpath) == 0)
		o.alignd = dpath;
	scale_calib c;
	if (o.calibration) {
		if (scale_calib_read(o.calibration, &c))
			return CLI_FAIL;
	} else if (scale_calibrate(&c, o.alignd, stderr)) {
		return CLI_FAIL;
	}
	if (o.calibrate) {
		if (strcmp(o.calibrate, "-") && scale_calib_write(o.calibrate, &c))
			return CLI_FAIL;
		printf("calibration%s%s:\n", strcmp(o.calibrate, "-") ? " written to " : "",
		       strcmp(o.calibrate, "-") ? o.calibrate : "");
		scale_calib_print(stdout, &c);
		return CLI_OK;
	}
	if (!o.csv) {
		printf("model scale: N^3 u8 turned 0..45 by %g degrees; costs %s%s (%g processors, "
		       "load average %.2f%s):\n", o.pp.step, o.calibration ? "from " : "measured now",
		       o.calibration ? o.calibration : "", c.cores, c.load,
		       c.load > c.cores / 2 ? ": the machine was loaded" : "");
		scale_calib_print(stdout, &c);
	}
	if (table(&o, &c))
		return CLI_FAIL;
	if (!o.check)
		return CLI_OK;
	if (!o.alignd)
		return cli_error("model scale --check: alignd not found; give --alignd PATH");
	size_t sizes[8];
	for (int i = 0; i < o.ncheck; i++)
		sizes[i] = (size_t)o.check_n[i];
	return scale_check(&c, &o.pp, o.alignd, sizes, (size_t)o.ncheck, (unsigned)o.check_p,
	                   (unsigned)o.runs, o.csv);
}
