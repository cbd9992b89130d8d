/* What the ring commands share (cmd_ring.c): submitting. */
#ifndef ALIGNCTL_RINGCMD_H
#define ALIGNCTL_RINGCMD_H

#include <stdio.h>
#include "ringclient.h"
#include "scene.h"
#include "volsrc.h"

/*
 * Send volume v over c, a window of at most window bytes of z-planes at a
 * time (volsrc_pieces), with partition and pad slices; spacing NULL or zero:
 * the volume's own.  Progress on a terminal; with out, what each node holds
 * is printed there.  CLI_OK, or CLI_FAIL after printing why.
 */
int ring_submit(ringclient *c, volsrc *v, size_t window, int partition, unsigned pad,
                const double spacing[3], FILE *out);

/* What a stream of frames from a ring cost, summed (cmd_ring_render.c). */
typedef struct ring_totals {
	unsigned long frames, dropped;
	double seconds;
	unsigned nodes;
	uint64_t sent[RING_MAX_NODES][2]; /* alignment bytes each node sent right, left */
	uint64_t tile[RING_MAX_NODES][2]; /* TILE bytes on the links right and left of each node */
} ring_totals;

typedef struct ring_render {
	const char *ring;
	const char *key;    /* --key, or NULL */
	int node;           /* entry, -1: the first that answers */
	size_t timeout;     /* seconds */
	int latest;         /* drop queued views for the newest */
	int quiet;          /* no progress line */
	ring_totals *tot;   /* NULL, or summed into */
} ring_render;

/*
 * render --ring: with s->volume, submit it (pads from s->opts), then the
 * settings, then every view of s->angles; frames to s->out.  CLI_OK,
 * CLI_FAIL (after printing why; also when an angle line was bad) or
 * CLI_USAGE.
 */
int render_ring(scene *s, const ring_render *rr);

/*
 * render --mpi (client/mpi/): the same on the ranks of MPI_COMM_WORLD,
 * under mpirun; rank 0 reads the volume and the angles and writes the
 * frames.  Exit codes as render_ring(), the same on every rank.
 */
int render_mpi(scene *s);

#endif
