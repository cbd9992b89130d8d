/*
 * alignctl bench speed: the pieces shared by its files.  Each part adds
 * rows to one table (metric, ours, reference, ratio, goal, met?), printed
 * at the end and written as CSV.
 */
#ifndef ALIGNCTL_BENCH_SPEED_H
#define ALIGNCTL_BENCH_SPEED_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>
#include "localring.h"
#include "proc.h"

enum { GOAL_NONE = 0, GOAL_GE = 1, GOAL_LE = 2 };

typedef struct bench_row {
	char metric[72];
	char unit[12];
	double ours, ref;    /* ref NaN: no reference */
	double ratio;        /* NaN: none */
	int goal_kind;       /* GOAL_* on ratio */
	double goal;
	char note[200];
} bench_row;

typedef struct bench {
	bench_row *rows;
	size_t n, cap;
	int quick;           /* --quick: smaller runs, for tests */
	const char *alignd, *alignctl;
	char tmp[256];       /* scratch directory, removed at the end */
} bench;

/* Add a row; ratio is ours/ref unless given (pass NAN to compute it). */
void bench_add(bench *b, const char *metric, const char *unit, double ours,
               double ref, double ratio, int goal_kind, double goal,
               const char *note);

/* bench_speed.c parts */
int bench_shear(bench *b);      /* 1: local shear vs memcpy */
int bench_net(bench *b);        /* 2: ring shifts vs raw TCP */
int bench_volpack(bench *b);    /* 3: render vs VolPack */
int bench_e2e(bench *b);        /* 4, 5: frames per second, memory, speed-up */

/* A local ring of alignd for a benchmark, in the scratch directory, with
 * compression off (the link's speed is measured, not zlib's). */
int bench_ring_start(bench *b, localring *r, unsigned nodes);

/* Pieces of the parts that other commands reuse (alignctl model scale).
 * MB/s of raw TCP on 127.0.0.1, total bytes in chunk writes; NaN on error. */
double bench_raw_tcp(size_t total, size_t chunk);
/* Submit an n^3 sphere to ring r through alignctl; 0 or CLI_FAIL. */
int bench_submit(bench *b, const localring *r, size_t n, const char *partition, int pad);
typedef struct shift_tally {
	double secs;
	uint64_t bytes, link_max, rounds;
	unsigned steps;
} shift_tally;
/* Align ring r to each of yaw[0..k-1] in turn, timing request to report;
 * 0 or -1 after a message. */
int bench_shifts(const localring *r, const double *yaw, unsigned k, shift_tally *t);
/* Frames per second of an alignctl command over `frames` views, from its
 * --stats totals when they are all there, else wall clock; NaN if it
 * failed.  *wall: its wall time; tag names its stderr file in b->tmp. */
double bench_run_fps(bench *b, char **argv, unsigned frames, double *wall, const char *tag);

#endif
