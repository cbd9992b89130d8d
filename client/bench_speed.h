/*
 * alignctl bench speed: the pieces shared by its files.  Each part adds
 * rows to one table (metric, ours, reference, ratio, goal, met?), printed
 * at the end and written as CSV.
 */
#ifndef ALIGNCTL_BENCH_SPEED_H
#define ALIGNCTL_BENCH_SPEED_H

#include <stddef.h>
#include <sys/types.h>

enum { GOAL_NONE = 0, GOAL_GE = 1, GOAL_LE = 2 };

typedef struct bench_row {
	char metric[72];
	char unit[12];
	double ours, ref;    /* ref NaN: no reference */
	double ratio;        /* NaN: none */
	int goal_kind;       /* GOAL_* on ratio */
	double goal;
	char note[96];
} bench_row;

typedef struct bench {
	bench_row *rows;
	size_t n, cap;
	int quick;           /* --quick: smaller runs, for tests */
	const char *alignd, *alignctl;
	char tmp[256];       /* scratch directory, removed at the end */
} bench;

double bench_now(void);
/* Add a row; ratio is ours/ref unless given (pass NAN to compute it). */
void bench_add(bench *b, const char *metric, const char *unit, double ours,
               double ref, double ratio, int goal_kind, double goal,
               const char *note);

/* bench_speed.c parts */
int bench_shear(bench *b);      /* 1: local shear vs memcpy */
int bench_net(bench *b);        /* 2: ring shifts vs raw TCP */
int bench_volpack(bench *b);    /* 3: render vs VolPack */
int bench_e2e(bench *b);        /* 4, 5: frames per second, memory, speed-up */

/* bench_proc.c: child processes, always reaped. */
/* Start argv with stdout/stderr to files (NULL: /dev/null); the child
 * dies with us.  Returns the pid or -1. */
pid_t bench_spawn(char *const argv[], const char *out, const char *err);
/* fork() with the same guarantees; 0 in the child. */
pid_t bench_fork(void);
/* Reap pid within timeout_s (< 0: no limit; then killed): its exit code,
 * or -1. */
int bench_wait(pid_t pid, double timeout_s);
/* Run to completion, at most timeout_s seconds (then killed); exit code,
 * or -1 if it could not run, was killed or timed out. */
int bench_run(char *const argv[], const char *out, const char *err, double timeout_s);
/* SIGTERM, up to 1 s, then SIGKILL; reaps it. */
void bench_kill(pid_t pid);
/* Kill every child still registered (atexit and signal handler). */
void bench_kill_all(void);
/* VmRSS of pid in bytes, or 0. */
size_t bench_rss(pid_t pid);

/* A ring of alignd processes on 127.0.0.1. */
typedef struct bench_ring {
	unsigned n;
	pid_t pid[8];
	char dir[300], file[340];    /* its directory and ring file */
} bench_ring;
int bench_ring_start(bench *b, bench_ring *r, unsigned nodes);
void bench_ring_stop(bench_ring *r);
size_t bench_ring_rss(const bench_ring *r);

#endif
