/*
 * A ring node's logic: its slab, the operations that cross the ring
 * (submit, align, render, status), the ring's lock, and its clients' requests.  It
 * knows nothing of sockets: a transport (net.c, on libuv) hands it decoded
 * messages and link events and carries what it sends, so another transport
 * (MPI, say) can drive the same node.
 *
 * Directions: dir +1 is the right neighbour (q+1), -1 the left (q-1).  A
 * ring message "from -1" arrived on the link to the left neighbour.
 */
#ifndef ALIGND_NODE_H
#define ALIGND_NODE_H

#include <stddef.h>
#include <stdint.h>
#include "align.h"
#include "align/wire.h"
#include "conf.h"

typedef struct node node;
typedef uint64_t node_client; /* a client connection, never 0 */

typedef struct node_io {
	void *ctx;
	/* Queue one encoded message; the transport owns buf from now on,
	 * even on failure.  0, or -1 when the link or client is gone. */
	int (*ring_send)(void *ctx, int dir, unsigned char *buf, size_t len);
	int (*client_send)(void *ctx, node_client c, unsigned char *buf, size_t len);
	/* Close a client once what is queued for it has been written. */
	void (*client_close)(void *ctx, node_client c);
	/* Bytes queued on a link and not yet written. */
	size_t (*ring_backlog)(void *ctx, int dir);
	/* Stop (on = 1) or resume reading a client, or the left link (c = 0). */
	void (*hold)(void *ctx, node_client c, int on);
	uint64_t (*now_ms)(void *ctx);
	/* During node_ring_msg: the buffer the message's payload is in (its
	 * pointers point into it), now the node's to free(); NULL when the
	 * transport cannot give it up, and then the node copies.  May be NULL. */
	void *(*take)(void *ctx);
	/* An operation ended here or a volume went: what was freed may go
	 * back to the system.  May be NULL. */
	void (*trim)(void *ctx);
} node_io;

/* Backpressure: a source of slices is held while the right link has more
 * than NODE_HIGH_WATER bytes queued, and resumed below NODE_LOW_WATER. */
#define NODE_HIGH_WATER ((size_t)8 << 20)
#define NODE_LOW_WATER ((size_t)2 << 20)

/* conf is referenced, not copied; c->index must be set. */
int node_create(node **out, const conf *c, const node_io *io);
void node_destroy(node *n);

/* A ring link came up (after the HELLO exchange) or went down. */
void node_link(node *n, int dir, int up);
/* A message from a ring neighbour (HELLO is the transport's business). */
void node_ring_msg(node *n, int from, const align_msg *m);
void node_client_open(node *n, node_client c);
/* A message from a client: 0, or -1 when the client must be dropped (an
 * ERROR has been queued for it). */
int node_client_msg(node *n, node_client c, const align_msg *m);
void node_client_gone(node *n, node_client c);
/* The backlog of link dir fell below NODE_LOW_WATER.  Only the right link
 * (dir +1) holds sources back: reading from the left link and from
 * streaming clients resumes.  dir -1 changes nothing. */
void node_drain(node *n, int dir);
/* About once a second: timeouts. */
void node_tick(node *n);

#endif
