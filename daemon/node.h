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
#include "wire.h"

typedef struct node node;
typedef uint64_t node_client; /* a client connection, never 0 */

/* What a node is told about its ring and its limits (alignd: from
 * alignd.conf).  Copied by node_create. */
typedef struct node_params {
	unsigned index, nodes;   /* this node's place, and the ring's size */
	uint32_t ring_id;        /* peers' HELLOs must name the same */
	unsigned timeout;        /* seconds a ring operation may stall */
	size_t max_message;      /* largest payload taken from a peer */
	size_t max_volume;       /* largest volume accepted, bytes */
	size_t max_frame_pixels; /* largest frame a client may ask for */
	size_t compress_min;     /* deflate payloads from this size; 0: never */
	const char *name;        /* HELLO name ("alignd 0.1.0"); copied */
} node_params;

enum { NODE_LOG_WARN = 0, NODE_LOG_INFO = 1, NODE_LOG_DEBUG = 2 };

/*
 * Where a node keeps its volume between failures and restarts (alignd: the
 * data directory, store.c).  prepare saves a volume being submitted beside
 * the kept one; commit makes it the kept one; discard drops what was
 * prepared; load gives back the kept one, in its initial state: 0 with *l,
 * *s, *info and *id set, 1 when nothing is kept, or a code with the reason
 * in why (and *id, when that much could be read); pending names what a
 * failure left prepared but not committed (kept until the next submit).
 * fill, if not NULL, tells of a slab being submitted that its planes
 * below planes are complete, so that the store may write them before the
 * prepare (which then gives any failure of that writing).  A node without
 * a store keeps nothing: a failure loses the volume.  where names it in
 * messages.
 */
typedef struct node_store {
	void *ctx;
	const char *where;
	int (*prepare)(void *ctx, const align_layout *l, const align_slab *s,
	               const align_volume *info, uint64_t id, char *why, size_t len);
	void (*fill)(void *ctx, const align_slab *s, size_t planes);
	int (*commit)(void *ctx, char *why, size_t len);
	void (*discard)(void *ctx);
	int (*load)(void *ctx, align_layout **l, align_slab **s, align_volume *info,
	            uint64_t *id, char *why, size_t len);
	/* A volume prepared complete and durable whose commit has not been
	 * seen (a failure cut the commit pass): 1 with *id, else 0. */
	int (*pending)(void *ctx, uint64_t *id);
} node_store;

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
	/* The node's only clock: microseconds, monotonic. */
	uint64_t (*now_us)(void *ctx);
	/* n random bytes (volume ids): 0, or -1 when there are none. */
	int (*random)(void *ctx, void *buf, size_t n);
	/* A line for the log; may be NULL (nothing is said). */
	void (*log)(void *ctx, int level, const char *text);
	/* Node q's address as configured, for messages; may be NULL. */
	const char *(*peer_name)(void *ctx, unsigned q);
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

/* params and io are copied, store (may be NULL) is referenced.  Creating a
 * node reads nothing: node_restore takes the kept volume back. */
int node_create(node **out, const node_params *params, const node_io *io,
                const node_store *store);
void node_destroy(node *n);
/* Take the kept volume back from the store, at yaw 0 (at start-up). */
void node_restore(node *n);

/* A volume given to this node in place, not submitted (an MPI program's
 * own slabs): layout l and slab s, in the initial state, become the
 * node's, and id names it as the whole ring agreed.  Nothing is kept in
 * the store.  ALIGN_ESTATE (and l and s freed) while an operation runs. */
int node_adopt(node *n, align_layout *l, align_slab *s, const align_volume *info, uint64_t id);

/* The HELLO this node says on a ring link. */
void node_hello(const node *n, align_msg *h);
/* A ring peer's first message on link dir: 1 when it is the HELLO of the
 * neighbour expected there, on the same ring; else 0 with why. */
int node_hello_ok(const node *n, int dir, const align_msg *m, char *why, size_t len);
/* A ring link came up (after the HELLO exchange) or went down. */
void node_link(node *n, int dir, int up);
/* A message from a ring neighbour after its HELLO. */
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
