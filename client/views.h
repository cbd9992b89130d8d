/*
 * The views of an angle stream as they arrive (render --ring and, with
 * --interactive, render --local): lines read from a descriptor without
 * blocking, parsed into a queue; and the pace of an interactive stream,
 * which decides for each frame which view it shows and at what level.
 */
#ifndef ALIGNCTL_VIEWS_H
#define ALIGNCTL_VIEWS_H

#include "align.h"

typedef struct view {
	align_view_angles a;
	unsigned long index, line; /* its number among the views; its line */
} view;

typedef struct views {
	int fd, eof, bad, skip;
	const char *name;
	char buf[4096];
	size_t len;
	unsigned long lineno, index;
	double last;        /* when the newest view was queued (views_now) */
	view *q;
	size_t qn, qcap;
} views;

/* Seconds on a monotonic clock. */
double views_now(void);
/* One read of what is there (it may block unless poll said readable);
 * every complete line queued, a bad one named (l->bad set) and skipped.
 * 0, or -1 after printing why (a read error, out of memory). */
int views_read(views *l);
/* Read until nothing more is there now (or the end): what queued up while
 * a frame was being made.  0 or -1 as views_read. */
int views_drain(views *l);

/* Frame levels, in their names' order. */
enum { LEVEL_FULL = 0, LEVEL_PREVIEW = 1 };
extern const char *const level_names[]; /* "full", "preview" */

typedef struct pacer {
	int interactive;    /* previews while views queue up */
	int latest;         /* drop queued views for the newest */
	double pause;       /* seconds without a new view that make a pause */
	int owed;           /* the last view taken had only a preview */
	view last;          /* that view */
	unsigned long dropped;
} pacer;

/*
 * What to render next, now (views_now()): 1 with *v and *level set; 0 when
 * nothing is due yet, *wait the seconds until something may be (-1: until
 * input comes); -1 when the stream is over.  Without interactive every
 * queued view comes at full level (with latest only the newest).  With it
 * (alignctl(1), --interactive): the newest queued view, the rest dropped;
 * a preview when others were dropped for it or when it came less than a
 * pause ago, unless the input has ended (the last view comes at full
 * level at once); then, once a pause passes with no new view or the input
 * ends, the full frame of the last view that had only a preview.
 */
int pacer_next(pacer *p, views *l, double now, view *v, int *level, double *wait);

/* The render options of a level: the full ones as they are, or the
 * preview's: one sample per slice, no lights, every other base column
 * (stride 2); the sampling (nearest is no cheaper: its skip table is
 * united cell by cell), the cut and the rest kept. */
void level_opts(int level, const align_render_opts *full, align_render_opts *o);

#endif
