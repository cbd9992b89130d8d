/*
 * alignctl model scale: what a frame would cost on rings of P machines,
 * for incremental alignment and for the approaches it competes with,
 * from a few costs measured on this machine.  The model (scale_model.c)
 * is pure arithmetic on a calibration and the library's own counts, so it
 * is deterministic; measuring (scale_calib.c) and checking against real
 * rings (scale_check.c) are apart from it.
 */
#ifndef ALIGNCTL_SCALE_H
#define ALIGNCTL_SCALE_H

#include <stddef.h>
#include <stdio.h>

/* Costs of this machine, each measured once; a calibration file holds them
 * as 'key value' lines under the same names. */
typedef struct scale_calib {
	double ns_sample;         /* ray casting, per sample taken, one core */
	double samples_per_voxel; /* samples a frame takes / N^3 (the scene's) */
	double ns_local;          /* alignment inside a PU, per cell of a moving plane */
	double ns_warp;           /* the entry's warp, per frame pixel */
	double ns_composite;      /* one 'over' of two RGBA float pixels */
	double ns_resample;       /* one voxel of one 1-D linear shear pass */
	double ns_client;         /* the client, per frame pixel: decode, write */
	double round_us;          /* one ring round, or one message hop */
	double tcp_mbps;          /* what TCP on loopback moves, MB/s */
	double cores;             /* processors online when measured */
	double load;              /* load average then (information only) */
} scale_calib;

/* The names and meanings, in file order: for the file and the help. */
typedef struct scale_key {
	const char *name, *unit, *what;
	size_t off;
} scale_key;
extern const scale_key scale_keys[];
extern const size_t scale_nkeys;

/* The frames and formats costed. */
typedef struct scale_params {
	double step;        /* degrees between frames of the turn 0..45 */
	double voxel_bytes; /* bytes per voxel (cells move whole) */
	double pixel_bytes; /* bytes per ray/pixel in tiles and sort-last images */
	double frame_bytes; /* bytes per pixel of the frame sent to the client */
} scale_params;

/* A link: rate in Gbit/s, or 0 for this machine's loopback (tcp_mbps);
 * cores 0: one core per node (a ring of machines), else the processors
 * the nodes have together (a ring on this machine: what other work leaves
 * them, perhaps less than one). */
typedef struct scale_link {
	double gbps;
	double cores;
} scale_link;

enum { SCALE_ALIGN, SCALE_SHEAR3, SCALE_BSWAP, SCALE_RADIXK, SCALE_NALGO };

/* Seconds per frame, averaged over the frames of the turn, by part. */
typedef struct scale_cost {
	double render;     /* ray casting on the busiest node */
	double local;      /* moving or resampling voxels inside a node */
	double comm;       /* between nodes: latency and bytes on the busiest link */
	double composite;  /* sort-last: blending received pixels */
	double warp;       /* base image onto the frame, at the entry */
	double display;    /* the view in, the frame out to the client, its work */
	double total;
	double rounds;     /* the algorithm's exchange rounds (alignment, shear
	                      pass, compositing) per frame */
	double hops;       /* message latencies paid one after another, all parts */
	double link_bytes; /* bytes on the busiest link per frame */
	double plan_bytes, plan_link_bytes; /* align: from the library's plans */
	char radix[48];    /* radix-k: the k of each round, "8x8"; else "" */
} scale_cost;

/* What the frames of an N^3 volume look like, shared by every algorithm. */
typedef struct scale_frames {
	size_t n, frames;   /* frames: step, 2 step, ... <= 45 degrees */
	double pixels;      /* W x H of the default frame */
	double base_rays;   /* mean nu x nv of the base image */
} scale_frames;

/* The library's counts for those frames on `nodes`, means per frame:
 * alignment from align_model_step(ALIGN_ALGO_ALIGN) (each frame from the
 * one before), the shear from ALIGN_ALGO_SHEAR3 (each from the initial
 * state).  Rounds count only where messages cross (one node sends none);
 * align_local is cells of the planes that move (long shifts x N^2). */
typedef struct scale_counts {
	unsigned nodes;
	double align_rounds, align_bytes, align_link, align_local;
	double shear_rounds, shear_link;
} scale_counts;

/* Static name of an algorithm for tables and CSV, or NULL. */
const char *scale_algo_name(int algo);

/* Geometry of the frames, and the counts; 0 or an ALIGN_E* code. */
int scale_frames_of(size_t n, const scale_params *pp, scale_frames *fr);
int scale_count(const scale_params *pp, const scale_frames *fr, unsigned nodes,
                scale_counts *ct);

/* Every algorithm's cost for those frames over link, into out[SCALE_NALGO]. */
void scale_predict(const scale_calib *c, const scale_params *pp, const scale_frames *fr,
                   const scale_counts *ct, const scale_link *link,
                   scale_cost out[SCALE_NALGO]);

/* scale_calib.c: measure this machine (alignd for the ring's round time,
 * NULL: TCP ping-pong on loopback instead), printing progress to log. */
int scale_calibrate(scale_calib *c, const char *alignd, FILE *log);
/* Seconds: this thread's processor time (cpu 1) or the monotonic clock. */
double scale_clock(int cpu);
/* Read / write a calibration file; CLI_OK or CLI_FAIL after a message. */
int scale_calib_read(const char *path, scale_calib *c);
int scale_calib_write(const char *path, const scale_calib *c);
void scale_calib_print(FILE *f, const scale_calib *c);

/* A scratch directory for rings (b->tmp) with this alignctl and alignd;
 * and its end: removed if rc is CLI_OK, else kept and named.  Returns rc. */
struct bench;
int scale_scratch(struct bench *b, const char *alignd);
int scale_scratch_done(struct bench *b, int rc);

/* scale_check.c: rings of 1..maxp alignd on this machine against the
 * model, for each size; prints a table (csv: CSV).  CLI_OK or CLI_FAIL. */
int scale_check(const scale_calib *c, const scale_params *pp, const char *alignd,
                const size_t *sizes, size_t nsizes, unsigned maxp, unsigned runs, int csv);

/* The scene every measurement renders: the sphere phantom seen through
 * this transfer function (the one bench speed uses), nearest sampling. */
#define SCALE_TF "0 0 0 0 0\n255 1 1 1 0.1\n"

#endif
