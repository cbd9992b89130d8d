/* Internals of the node logic shared by node*.c; see node.h. */
#ifndef ALIGND_NODE_PRIV_H
#define ALIGND_NODE_PRIV_H

#include "node.h"

#if defined(__GNUC__)
#define NODE_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define NODE_PRINTF(a, b)
#endif

enum { OP_NONE = 0, OP_SUBMIT = ALIGN_OP_SUBMIT, OP_ALIGN = ALIGN_OP_ALIGN,
       OP_STATUS = ALIGN_OP_STATUS, OP_RENDER = ALIGN_OP_RENDER };

/* A client's render settings and what its last frame was made from; only
 * the entry node the client talks to holds them (node_render.c). */
typedef struct rsession {
	align_render_opts o;
	align_tf *tf;
	unsigned char *points;  /* the transfer function as sent, for the ring */
	uint32_t npoints, w, h; /* w = h = 0: the volume's default size */
	double zoom;
	uint32_t pixels;        /* ALIGN_WIRE_PX_*: how frames go to the client */
	float background[3];    /* ALIGN_WIRE_PX_SRGB8's */
	align_stages st;
	uint64_t vol_id;        /* the volume the stream began on: bound to it */
	uint64_t vol_gen;       /* the volume the base image shows */
	align_base *base;
	align_base *spare;      /* the last base image while the next is made */
	align_frame *frame;
} rsession;

/* A render whose tiles are all in, its frame made (warped, encoded, sent)
 * once the next view of the stream is aligned (node_frame.c). */
typedef struct pframe {
	int active;
	node_client client;
	uint32_t id;                /* the request it answers */
	rsession *rs;
	align_base *base;           /* rs's base or spare */
	align_view_angles view;
	size_t w, h;
	unsigned stages;            /* ALIGN_STAGE_* */
	align_render_report *rec;   /* count records, owned */
	unsigned count;
	uint64_t us;                /* fill, microseconds; the warp adds its own */
} pframe;

/* A message for a client held while its frame is pending: the client
 * hears in the order it asked. */
typedef struct outmsg {
	struct outmsg *next;
	unsigned char *buf;
	size_t len;
} outmsg;

/* One received ROUND, waiting until this node reaches its round. */
typedef struct inmsg {
	struct inmsg *next;
	uint32_t seq, step, round;
	size_t len;
	const unsigned char *data; /* into block, or cells */
	void *block;               /* the transport's receive buffer, or NULL */
	unsigned char cells[];
} inmsg;

typedef struct client {
	struct client *next;
	node_client id;
	int hello;          /* said HELLO */
	int waiting;        /* req waits for this node to be free */
	int ahead;          /* req is a view sent before the last frame came */
	uint64_t ticket;    /* order of waiting requests */
	align_msg req;      /* SUBMIT_BEGIN, ALIGN, STATUS or a view (no pointers) */
	int behind;         /* a stream's next view waits behind req, a view */
	uint64_t ticket2;   /* and when it came */
	align_msg req2;
	int streaming;      /* its submit is accepted: slices may come */
	int held;           /* reading stopped for backpressure */
	rsession *rs;       /* after RENDER settings */
	int corked;         /* its frame is pending: what it is sent waits */
	outmsg *out, **out_tail;
} client;

/* A volume being received: slab, and how much of each held slice arrived
 * (slices come in pieces of rows, each slice's in order of z). */
typedef struct submit {
	int active;
	uint32_t origin, seq;
	align_layout *l;
	align_slab *s;
	uint32_t *rows;     /* nx counts: rows 0 .. rows[x]-1 of slice x are in */
	size_t nx;
	uint32_t *held;     /* the slices this node holds, nheld of them */
	size_t nheld;
	uint32_t low;       /* planes below low are complete here (store's fill) */
	size_t at_low;      /* how many held slices have just low rows */
	int code;           /* first failure, 0 so far */
	align_volume info;  /* type and spacing; no data */
	uint64_t volume;    /* its id, chosen by the origin */
	int prepared;       /* complete and durable here: a failure keeps it */
} submit;

/* The plan this node is executing. */
typedef struct exec {
	int active, done;
	uint32_t seq, origin;
	double yaw;
	unsigned flags;
	align_plan *plan;
	size_t step;
	unsigned round;     /* in progress, 1-based; 0 between steps */
	int sent;           /* this round's messages are out */
	uint64_t deadline;
	int render;         /* a RENDER: cast rays once aligned */
	size_t steps;       /* of the plan */
} exec;

/* The RENDER this node takes part in: view and settings until its tile is
 * out. */
typedef struct rjob {
	int active;
	align_view_angles view;
	align_render_opts o;
	align_tf *tf;
	align_base_geom g;
	uint64_t t0;        /* start, microseconds */
} rjob;

/* The RENDER this node is the origin of: which tiles are in. */
typedef struct rop {
	unsigned char *got;         /* p flags */
	unsigned ngot;
	align_render_report *rec;   /* p records, by node */
	uint64_t (*tile)[2];        /* TILE bytes on the links right and left of each node */
	align_base_geom g;
	align_view_angles view;
	unsigned need;              /* ALIGN_STAGE_* */
	size_t w, h;
} rop;

/* The operation this node is the origin of, for one client. */
typedef struct origin_op {
	int kind;           /* OP_*, OP_NONE when free */
	node_client client; /* 0 once the client left */
	uint32_t req;       /* client's request id */
	uint32_t seq;
	int locked;         /* holds the ring lock */
	int aborting;       /* an abort pass is going round */
	int code;           /* failure to report once the abort returns */
	char text[ALIGN_WIRE_TEXT_MAX + 1];
	uint64_t deadline;
	align_msg req_msg;
	unsigned char *records;  /* a submit's REPORT for the client, in node
	                            order, kept until its COMMIT is round */
} origin_op;

/* Every pair of per-direction slots (links, queues, counters) is indexed
 * one way: dir +1 (the right neighbour) is [0], -1 (the left) is [1], as
 * the wire's reports give sent right, then left. */
#define DIR_IDX(dir) ((dir) > 0 ? 0 : 1)

struct node {
	node_params pr;
	char name[ALIGN_WIRE_NAME_MAX + 1];
	node_io io;
	const node_store *store; /* NULL: nothing is kept */
	unsigned q, p;
	uint64_t start_ms;
	int up[2];          /* the links, by DIR_IDX */
	char fault[ALIGN_WIRE_TEXT_MAX + 1]; /* why the volume was dropped */
	uint64_t pend_id;   /* prepared here, its commit not seen (node_store.c) */
	uint32_t pend_seq;  /* the submit it came with, 0 once restarted */
	uint32_t pend_origin; /* and that submit's origin */

	/* The volume, when one is loaded. */
	align_layout *l;
	align_slab *s;
	int have;
	double yaw;
	int alt;
	align_volume info;  /* dims, type and spacing of the volume; no data */
	uint64_t vol_gen;   /* changes whenever the volume does */
	uint64_t vol_id;    /* the ring-wide id of the volume held or saved */
	int store_code;     /* 0, or why the saved volume cannot be used */
	rjob rj;
	rop ro;
	pframe pf;

	submit sub;
	exec ex;
	inmsg *in[2], **in_tail[2]; /* by DIR_IDX of the side they came from */
	size_t in_bytes;
	/* An ALIGN report that reached this node before its plan finished. */
	struct { int active; align_msg m; unsigned char *records; } deferred;
	uint32_t notice_next, *notice_seen; /* failure notices, per raiser */
	int left_held;

	origin_op org;
	uint32_t next_seq;
	uint64_t next_ticket;

	/* The ring lock, kept by node 0. */
	int64_t lock_owner;         /* -1: free */
	uint32_t *lock_queue;
	unsigned lock_waiting;

	client *clients;

	/* Counters. */
	uint64_t sent[2], wire[2], op_sent[2], op_rounds, op_messages; /* by DIR_IDX */
};

/* node.c */
void node__log(const node *n, int level, const char *fmt, ...) NODE_PRINTF(3, 4);
uint64_t node__now_us(const node *n);
uint64_t node__now_ms(const node *n);
int node__send_ring(node *n, int dir, const align_msg *m);
/* A whole sealed message in buf (taken, even on failure); 0 or -1. */
int node__send_ring_wire(node *n, int dir, unsigned char *buf, size_t len);
int node__send_client(node *n, node_client c, const align_msg *m);
void node__client_error(node *n, node_client c, uint32_t req, int code, const char *fmt, ...)
	NODE_PRINTF(5, 6);
/* Fail everything in flight and drop the volume; with broadcast, tell the
 * whole ring (an ERROR notice travelling both ways). */
void node__fail(node *n, int code, int broadcast, const char *fmt, ...) NODE_PRINTF(4, 5);
void node__record(node *n, align_node_report *r, unsigned op, unsigned flags, int code);
/* Send REPORT m (NULL: a new one of op from this origin) on with this
 * node's record appended; at the end of the ring, hand it to the origin. */
void node__report_pass(node *n, const align_msg *m, unsigned op, int code);
void node__drop_volume(node *n);
/* Why this node holds no volume, and what to do about it, into buf. */
void node__no_volume(const node *n, char *buf, size_t len);
/* Give freed memory back (io trim): after operations, not per frame. */
void node__trim(node *n);
const char *node__addr(const node *n, unsigned q);
unsigned node__next(const node *n, int dir);
void node__lock_request(node *n);
void node__lock_release(node *n);

/* node_client.c: the origin side of operations. */
void node__start_next(node *n);
void node__origin_granted(node *n);
void node__origin_report(node *n, const align_msg *report);
void node__origin_abort_done(node *n);
void node__origin_commit_done(node *n);
void node__origin_fail(node *n, int code, const char *text);
void node__origin_free(node *n);
client *node__client(node *n, node_client c);

/* node_exec.c */
int node__exec_start(node *n, uint32_t seq, uint32_t origin, double yaw, unsigned flags);
void node__exec_round(node *n, int from, const align_msg *m);
void node__exec_abort(node *n);
void node__exec_advance(node *n);
/* At the origin, once its own plan is set up: pass the operation m to the
 * right neighbour (failing it everywhere if that link is down), then run. */
void node__exec_launch(node *n, const align_msg *m);

/* node_render.c */
int node__render_client(node *n, client *cl, const align_msg *m);
int node__render_begin(node *n, const align_msg *m, uint32_t seq);
void node__render_granted(node *n);
void node__render_done(node *n);
void node__render_tile(node *n, int from, const align_msg *m);
/* Which way node j's tile goes to origin: the shorter, +1 right (also at
 * a tie) or -1 left, so no link carries more than half the base image. */
int node__tile_dir(const node *n, uint32_t origin, uint32_t j);
void node__render_abort(node *n);
void node__render_op_free(node *n);
/* Frees rs, delivering its pending frame first. */
void node__session_free(node *n, rsession *rs);

/* node_frame.c: the entry's frames. */
/* Warp the session's base image b for view into its frame (made w x h). */
int node__frame_warp(rsession *rs, const align_base *b, const align_view_angles *view,
                     size_t w, size_t h);
/* Encode and send the session's frame to client c as the answer to id;
 * rec: count records of the nodes (none for a warp alone). */
int node__frame_send(node *n, node_client c, uint32_t id, rsession *rs, unsigned stages,
                     const align_render_report *rec, unsigned count, uint64_t warp_us);
/* The frame of the render at the origin whose tiles are all in (base
 * filled, fill_us spent on it): pending, so that the next view goes round
 * the ring first, if the stream's next view is to go; else made now.
 * Takes n->ro.rec. */
void node__frame_defer(node *n, client *cl, uint64_t fill_us);
/* The pending frame, if any, made and sent now (its client's held
 * messages after it); dropped unseen when its client is gone. */
void node__frame_flush(node *n);
/* Make the pending frame now unless this node's render, locked, is still
 * on its way to its own tile. */
void node__frame_settle(node *n);
/* Drop the pending frame unmade (node_destroy). */
void node__frame_drop(node *n);
/* Queue buf for client cl while it is corked: 0, or -1 (buf freed). */
int node__frame_hold(client *cl, unsigned char *buf, size_t len);
void node__client_out_free(client *cl);

/* node_store.c: the volume on disk, in the data directory. */
/* Save a volume being submitted beside the saved one, synced: 0, or a
 * code with the reason in why. */
int node__store_prepare(node *n, const align_layout *l, const align_slab *s,
                        const align_volume *info, uint64_t id, char *why, size_t len);
/* The prepared volume becomes the saved one (renames, synced). */
void node__store_fill(node *n, const align_slab *s, size_t planes);
int node__store_commit(node *n, char *why, size_t len);
/* Drop what a submit prepared. */
void node__store_discard(node *n);
/* Volume id was committed somewhere on the ring (an operation or a failure
 * notice carries it): if it is the one prepared here whose commit a
 * failure cut off, commit it now.  1 when it was, and the store holds it. */
int node__store_roll_forward(node *n, uint64_t id);
/* Drop the volume in memory and take the saved one back, at yaw 0. */
void node__store_load(node *n);
/* Is id the volume this node holds?  If not, fail the ring, saying so. */
int node__same_volume(node *n, uint64_t id);

/* node_submit.c: a submit is atomic.  The volume held stays held and saved
 * while the new one arrives; once every node has it complete and on disk
 * (prepare, as the REPORT goes round), the COMMIT pass switches each node
 * to it.  Any failure before the commit leaves the old volume. */
int node__submit_begin(node *n, const align_msg *m, uint32_t seq);
/* A SLICE (rows z.. of slice x) from the client or the left neighbour:
 * passed on while a node further along holds x, loaded if held here. */
int node__submit_slice(node *n, const align_msg *m);
/* Every slice this node needs is in, and saved beside the volume held: 0,
 * or a code with the reason (naming the node) in why. */
int node__submit_prepare(node *n, char *why, size_t len);
/* Switch to the volume prepared: 0, or a code with the reason in why. */
int node__submit_commit(node *n, char *why, size_t len);
/* Drop the volume being received (not the one held) and its files. */
void node__submit_abort(node *n);
/* The same after a failure, but a volume prepared here keeps its files:
 * the failure may have cut the commit pass off before it came here. */
void node__submit_suspend(node *n);
int node__submit_check(const node *n, const align_msg *m, char *why, size_t len);

#endif
