/*
 * Clients and the origin side of operations (node.h).  A node runs one
 * operation at a time as an origin; other clients' requests wait in ticket
 * order with their connections held, so a client never needs to retry.
 *
 * Client protocol: HELLO first; then requests, one at a time, each answered
 * by REPORT or ERROR with the request's id, except that a render stream
 * may have two views outstanding: the one whose frame is due (waiting its
 * turn, on the ring or its frame being made) and one ahead of it; more is
 * a protocol error that drops that client alone:
 *   STATUS                       -> REPORT (status, one record per node)
 *   ALIGN                        -> REPORT (align, one record per node)
 *   SUBMIT_BEGIN                 -> REPORT with no records: slices may flow
 *   SLICE ... SLICE, SUBMIT_END  -> REPORT (submit, one record per node)
 *   RENDER settings              -> REPORT (render, no records)
 *   RENDER view                  -> FRAME (node_render.c)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "node_priv.h"

client *node__client(node *n, node_client c)
{
	for (client *cl = n->clients; cl; cl = cl->next)
		if (cl->id == c)
			return cl;
	return NULL;
}

void node_client_open(node *n, node_client c)
{
	client *cl = calloc(1, sizeof *cl);
	if (!cl) {
		n->io.client_close(n->io.ctx, c);
		return;
	}
	cl->id = c;
	cl->next = n->clients;
	n->clients = cl;
}

static void hold(node *n, client *cl, int on)
{
	if (cl && cl->held != on) {
		cl->held = on;
		n->io.hold(n->io.ctx, cl->id, on);
	}
}

void node__origin_free(node *n)
{
	client *cl = n->org.client ? node__client(n, n->org.client) : NULL;
	if (cl) {
		cl->streaming = 0;
		if (!cl->waiting) /* its view ahead waits: nothing more yet */
			hold(n, cl, 0);
	}
	node__render_op_free(n);
	free(n->org.records);
	memset(&n->org, 0, sizeof n->org);
}

void node__origin_fail(node *n, int code, const char *text)
{
	if (n->org.client)
		node__client_error(n, n->org.client, n->org.req, code, "%s", text);
	node__origin_free(n);
}

/* Undo a submit everywhere: an abort pass goes round the ring, and the
 * client hears why once it is back. */
static void start_abort(node *n, int code, const char *text)
{
	n->org.aborting = 1;
	n->org.code = code;
	snprintf(n->org.text, sizeof n->org.text, "%s", text);
	node__submit_abort(n); /* the volume held stays */
	if (n->p == 1) {
		node__origin_abort_done(n);
		return;
	}
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END, .id = n->org.seq};
	e.u.end.flags = ALIGN_WIRE_ABORT;
	e.u.end.origin = n->q;
	if (node__send_ring(n, +1, &e))
		node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u is down", n->q,
		           node__next(n, +1));
}

/* Every node has the volume complete and saved: switch here, then send
 * the COMMIT round the ring; the client hears once it is back. */
static void start_commit(node *n)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1];
	int rc = node__submit_commit(n, why, sizeof why);
	if (rc) {
		node__fail(n, rc, 1, "%s", why);
		return;
	}
	if (n->p == 1) {
		node__origin_commit_done(n);
		return;
	}
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END, .id = n->org.seq};
	e.u.end.flags = ALIGN_WIRE_COMMIT;
	e.u.end.origin = n->q;
	if (node__send_ring(n, +1, &e))
		node__fail(n, ALIGN_ECONN, 1, "node %u: cannot commit the new volume: link to "
		           "node %u is down", n->q, node__next(n, +1));
}

void node__origin_commit_done(node *n)
{
	if (n->org.kind != OP_SUBMIT || n->org.aborting || !n->org.records)
		return;
	align_msg out = {.type = ALIGN_MSG_REPORT, .id = n->org.req};
	out.u.report.op = OP_SUBMIT;
	out.u.report.origin = n->q;
	out.u.report.count = n->p;
	out.u.report.records = n->org.records;
	if (n->org.client)
		node__send_client(n, n->org.client, &out);
	node__lock_release(n);
	node__origin_free(n);
	node__start_next(n);
}

void node__origin_abort_done(node *n)
{
	if (n->org.kind != OP_SUBMIT || !n->org.aborting)
		return;
	if (n->org.client)
		node__client_error(n, n->org.client, n->org.req, n->org.code, "%s", n->org.text);
	node__lock_release(n);
	node__origin_free(n);
	node__start_next(n);
}

void node_client_gone(node *n, node_client c)
{
	for (client **p = &n->clients; *p; p = &(*p)->next)
		if ((*p)->id == c) {
			client *cl = *p;
			*p = cl->next;
			node__session_free(n, cl->rs); /* its pending frame dropped unmade */
			node__client_out_free(cl);
			free(cl);
			break;
		}
	if (!n->org.kind || n->org.client != c)
		return;
	n->org.client = 0;
	if (n->org.kind == OP_SUBMIT && n->org.locked && n->sub.active && !n->org.aborting)
		start_abort(n, ALIGN_ECONN, "the client left during the submit");
}

static int kind_of(unsigned type)
{
	return type == ALIGN_MSG_SUBMIT_BEGIN ? OP_SUBMIT : type == ALIGN_MSG_ALIGN ? OP_ALIGN
	     : type == ALIGN_MSG_RENDER ? OP_RENDER : OP_STATUS;
}

void node__start_next(node *n)
{
	while (!n->org.kind) {
		client *best = NULL;
		for (client *cl = n->clients; cl; cl = cl->next)
			if (cl->waiting && (!best || cl->ticket < best->ticket))
				best = cl;
		if (!best)
			return;
		align_msg req = best->req;
		int ahead = best->ahead;
		best->waiting = best->ahead = 0;
		if (best->behind) {
			/* The stream's next view waits in turn, now behind this one. */
			best->behind = 0;
			best->waiting = best->ahead = 1;
			best->ticket = best->ticket2;
			best->req = best->req2;
		}
		if (ahead) {
			/* A view sent ahead is judged now that the frames before
			 * it are out: it may only need a warp of their base image. */
			int rc = node__render_client(n, best, &req);
			if (rc <= 0) {
				if (rc < 0) {
					best->waiting = 0;
					n->io.client_close(n->io.ctx, best->id);
				}
				if (!best->waiting)
					hold(n, best, 0);
				continue;
			}
		}
		n->org.kind = kind_of(req.type);
		n->org.client = best->id;
		n->org.req = req.id;
		n->org.req_msg = req;
		n->org.seq = n->next_seq++;
		n->org.deadline = node__now_ms(n) + 1000ull * n->pr.timeout;
		if (n->org.kind != OP_SUBMIT && !best->waiting)
			hold(n, best, 0);
		if (n->p > 1 && (!n->up[DIR_IDX(+1)] || !n->up[DIR_IDX(-1)])) {
			unsigned peer = node__next(n, n->up[DIR_IDX(+1)] ? -1 : +1);
			char t[ALIGN_WIRE_TEXT_MAX + 1];
			snprintf(t, sizeof t, "ring incomplete: node %u: link to node %u (%s) is down%s%.150s",
			         n->q, peer, node__addr(n, peer), n->fault[0] ? "; " : "", n->fault);
			node__origin_fail(n, ALIGN_ECONN, t);
			continue;
		}
		switch (n->org.kind) {
		case OP_STATUS:
			node__report_pass(n, NULL, OP_STATUS, 0);
			break;
		case OP_ALIGN:
		case OP_RENDER:
			if (!n->have) {
				char t[ALIGN_WIRE_TEXT_MAX + 1];
				node__no_volume(n, t, sizeof t);
				node__origin_fail(n, ALIGN_ESTATE, t);
				continue;
			}
			node__lock_request(n);
			break;
		default:
			node__lock_request(n);
			break;
		}
	}
}

void node__origin_granted(node *n)
{
	n->org.locked = 1;
	n->org.deadline = node__now_ms(n) + 1000ull * n->pr.timeout;
	int rc;
	if (!n->org.client) {
		node__lock_release(n);
		node__origin_free(n);
		node__start_next(n);
		return;
	}
	if (n->org.kind == OP_RENDER) {
		node__render_granted(n);
		return;
	}
	align_msg m = n->org.req_msg;
	m.id = n->org.seq;
	if (n->org.kind == OP_SUBMIT) {
		m.u.submit.origin = n->q;
		do { /* every node names the volume by this id, on disk too */
			rc = n->io.random(n->io.ctx, &m.u.submit.volume, sizeof m.u.submit.volume) ?
			     ALIGN_EIO : 0;
		} while (!rc && !m.u.submit.volume);
		if (rc || (rc = node__submit_begin(n, &m, n->org.seq)) != 0) {
			node__client_error(n, n->org.client, n->org.req, rc, "node %u: %s", n->q,
			                   align_strerror(rc));
			node__lock_release(n);
			node__origin_free(n);
			node__start_next(n);
			return;
		}
		if (n->p > 1 && node__send_ring(n, +1, &m)) {
			node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u is down", n->q,
			           node__next(n, +1));
			return;
		}
		client *cl = node__client(n, n->org.client);
		if (cl)
			cl->streaming = 1;
		hold(n, cl, 0);
		align_msg ack = {.type = ALIGN_MSG_REPORT, .id = n->org.req};
		ack.u.report.op = OP_SUBMIT;
		ack.u.report.origin = n->q;
		node__send_client(n, n->org.client, &ack);
		return;
	}
	/* ALIGN: the plan first, so nothing leaves for a plan that cannot run. */
	m.u.align.origin = n->q;
	m.u.align.volume = n->vol_id;
	rc = node__exec_start(n, n->org.seq, n->q, m.u.align.yaw, m.u.align.flags);
	if (rc) {
		node__fail(n, rc, 1, "node %u: cannot align: %s", n->q, align_strerror(rc));
		return;
	}
	node__exec_launch(n, &m);
}

void node__origin_report(node *n, const align_msg *r)
{
	if (!n->org.kind || r->id != n->org.seq || r->u.report.op != (uint32_t)n->org.kind ||
	    n->org.aborting)
		return; /* a report of an operation that failed or is undone meanwhile */
	if (r->u.report.count != n->p) {
		node__fail(n, ALIGN_EPROTO, 1, "node %u: report came back with %u of %u records",
		           n->q, r->u.report.count, n->p);
		return;
	}
	if (r->u.report.code < 0) {
		align_node_report rec = {.index = n->q, .flags = ALIGN_NODE_VOLUME}, one;
		for (uint32_t j = 0; j < r->u.report.count; j++) {
			align_wire_record_get(r->u.report.records + j * ALIGN_WIRE_RECORD, &one);
			if (one.code < 0) {
				rec = one;
				break;
			}
		}
		char t[ALIGN_WIRE_TEXT_MAX + 1];
		if (!(rec.flags & ALIGN_NODE_VOLUME))
			snprintf(t, sizeof t, "node %u (%s) holds no volume%s: submit %s", rec.index,
			         node__addr(n, rec.index), rec.store ? ", its saved one is unusable" : "",
			         rec.store ? "the volume again" : "one");
		else
			snprintf(t, sizeof t, "node %u (%s): %s", rec.index, node__addr(n, rec.index),
			         align_strerror(r->u.report.code));
		if (n->org.kind == OP_SUBMIT) {
			start_abort(n, r->u.report.code, t);
			return;
		}
		node__fail(n, r->u.report.code, 1, "%s", t);
		return;
	}
	/* Records come in ring order from the origin; the client gets them in
	 * node order. */
	unsigned char *rec = malloc((size_t)n->p * ALIGN_WIRE_RECORD);
	if (!rec) {
		node__fail(n, ALIGN_ENOMEM, 1, "node %u: out of memory", n->q);
		return;
	}
	for (unsigned j = 0; j < n->p; j++)
		memcpy(rec + (size_t)((n->q + j) % n->p) * ALIGN_WIRE_RECORD,
		       r->u.report.records + (size_t)j * ALIGN_WIRE_RECORD, ALIGN_WIRE_RECORD);
	if (n->org.kind == OP_SUBMIT) { /* prepared everywhere: now the switch */
		n->org.records = rec;
		start_commit(n);
		return;
	}
	align_msg out = *r;
	out.id = n->org.req;
	out.u.report.records = rec;
	if (n->org.client)
		node__send_client(n, n->org.client, &out);
	free(rec);
	if (n->org.kind != OP_STATUS)
		node__lock_release(n);
	node__origin_free(n);
	node__start_next(n);
}

static int is_view(const align_msg *m)
{
	return m->type == ALIGN_MSG_RENDER && m->u.render.op == ALIGN_RENDER_VIEW;
}

/* What client cl has outstanding, for the error that refuses more. */
static const char *outstanding(const node *n, const client *cl)
{
	if (n->org.kind && n->org.client == cl->id)
		return n->org.kind == OP_RENDER ? (cl->waiting ? "a view on the ring and one ahead"
		                                               : "a view on the ring")
		                                : "its request under way";
	if (cl->waiting && !is_view(&cl->req))
		return "its request waiting its turn";
	return cl->behind ? "a view waiting its turn and one ahead" : "a view waiting its turn";
}

int node_client_msg(node *n, node_client c, const align_msg *m)
{
	client *cl = node__client(n, c);
	if (!cl)
		return -1;
	if (!cl->hello && m->type != ALIGN_MSG_HELLO) {
		node__client_error(n, c, m->id, ALIGN_EPROTO, "say HELLO first, not %s",
		                   align_msg_name(m->type));
		return -1;
	}
	if (cl->corked) /* what it says is answered after its frame */
		node__frame_flush(n);
	int mine = n->org.kind && n->org.client == c;
	int rc;
	switch (m->type) {
	case ALIGN_MSG_HELLO: {
		if (m->u.hello.role != ALIGN_ROLE_CLIENT) {
			node__client_error(n, c, m->id, ALIGN_EPROTO, "this is the client port");
			return -1;
		}
		align_msg h;
		node_hello(n, &h);
		h.id = m->id;
		cl->hello = 1;
		node__send_client(n, c, &h);
		return 0;
	}
	case ALIGN_MSG_BYE:
		return -1;
	case ALIGN_MSG_STATUS:
	case ALIGN_MSG_ALIGN:
	case ALIGN_MSG_RENDER:
	case ALIGN_MSG_SUBMIT_BEGIN: {
		/* A stream may have two views outstanding, whatever else the
		 * node does: one in progress (on the ring, or waiting its turn)
		 * and one ahead, which waits behind it, since its frame must
		 * follow that one's, perhaps warped from the same base image. */
		int view = is_view(m);
		int on_ring = mine && n->org.kind == OP_RENDER;
		unsigned views = (unsigned)on_ring + (unsigned)cl->waiting + (unsigned)cl->behind;
		if ((mine && !on_ring) || (views && !view) || views >= 2 ||
		    (cl->waiting && !is_view(&cl->req))) {
			node__client_error(n, c, m->id, ALIGN_EPROTO, "one request at a time (a render "
			                   "stream: one view ahead of the view whose frame is due); "
			                   "%s while this client has %s", align_msg_name(m->type),
			                   outstanding(n, cl));
			return -1;
		}
		if (views) {
			uint64_t t = ++n->next_ticket;
			if (cl->waiting) {
				cl->behind = 1;
				cl->ticket2 = t;
				cl->req2 = *m;
			} else {
				cl->waiting = cl->ahead = 1;
				cl->ticket = t;
				cl->req = *m;
			}
			hold(n, cl, 1);
			return 0;
		}
		char why[ALIGN_WIRE_TEXT_MAX + 1];
		if (m->type == ALIGN_MSG_SUBMIT_BEGIN && (rc = node__submit_check(n, m, why, sizeof why))) {
			node__client_error(n, c, m->id, rc, "%s", why);
			return 0;
		}
		/* Settings, and views that only warp, are answered here. */
		if (m->type == ALIGN_MSG_RENDER && (rc = node__render_client(n, cl, m)) <= 0)
			return rc;
		cl->waiting = 1;
		cl->ticket = ++n->next_ticket;
		cl->req = *m;
		hold(n, cl, 1);
		node__start_next(n);
		return 0;
	}
	case ALIGN_MSG_SLICE:
	case ALIGN_MSG_SUBMIT_END:
		if (!mine || n->org.kind != OP_SUBMIT || !cl->streaming) {
			node__client_error(n, c, m->id, ALIGN_EPROTO, "%s outside a submit",
			                   align_msg_name(m->type));
			return -1;
		}
		n->org.deadline = node__now_ms(n) + 1000ull * n->pr.timeout;
		if (m->type == ALIGN_MSG_SLICE) {
			rc = node__submit_slice(n, m);
			if (rc) {
				char t[ALIGN_WIRE_TEXT_MAX + 1];
				snprintf(t, sizeof t, "slice %u: %s", m->u.slice.x,
				         rc == ALIGN_EFORMAT ? "x or rows out of range or out of order, or not whole rows" : align_strerror(rc));
				node__client_error(n, c, m->id, rc, "%s", t);
				n->org.client = 0;
				start_abort(n, rc, t);
				return -1;
			}
			if (n->p > 1 && n->io.ring_backlog(n->io.ctx, +1) > NODE_HIGH_WATER)
				hold(n, cl, 1);
			return 0;
		}
		cl->streaming = 0;
		n->org.req = m->id; /* the final answer goes to SUBMIT_END */
		if (m->u.end.flags & ALIGN_WIRE_ABORT) {
			start_abort(n, ALIGN_ETRUNCATED, "submit abandoned by the client");
			return 0;
		}
		if (m->u.end.flags & (ALIGN_WIRE_COMMIT | ALIGN_WIRE_PREPARE)) {
			start_abort(n, ALIGN_EPROTO, m->u.end.flags & ALIGN_WIRE_COMMIT
			                             ? "a COMMIT is for nodes: end a submit without flags"
			                             : "a PREPARE is for nodes: end a submit without flags");
			return 0;
		}
		char why[ALIGN_WIRE_TEXT_MAX + 1];
		if (n->p > 1) { /* the others save while this node does */
			align_msg pr = {.type = ALIGN_MSG_SUBMIT_END, .id = n->org.seq};
			pr.u.end.flags = ALIGN_WIRE_PREPARE;
			pr.u.end.origin = n->q;
			if (node__send_ring(n, +1, &pr)) {
				node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u is down", n->q,
				           node__next(n, +1));
				return 0;
			}
		}
		if ((rc = node__submit_prepare(n, why, sizeof why)) != 0) {
			start_abort(n, rc, why);
			return 0;
		}
		node__report_pass(n, NULL, OP_SUBMIT, 0);
		return 0;
	default:
		node__client_error(n, c, m->id, ALIGN_EPROTO, "%s is not a client request",
		                   align_msg_name(m->type));
		return -1;
	}
}
