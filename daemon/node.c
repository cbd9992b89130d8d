/*
 * The node (node.h): ring messages, failures, reports and the ring lock.
 *
 * Operations are serialised by one lock that node 0 keeps: an origin asks
 * for it with LOCK messages that travel right to node 0, and node 0 grants
 * it in request order.  Every message of an operation then travels right
 * from its origin, so every node sees operations in the same order and
 * computes the same plans.  STATUS needs no lock: it only reads.
 *
 * Any failure a node cannot recover alone (a lost link, a node without the
 * volume, a stalled round) fails everything in flight everywhere: the node
 * drops its volume and sends an ERROR notice both ways round the ring; each
 * node does the same and passes it on, and the origin tells its client.  A
 * half-executed plan cannot be trusted, so volumes are dropped rather than
 * guessed at -- and taken back from disk at yaw 0 (node_store.c), the same
 * state on every node, so the ring serves again without a new upload.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>
#include "node_priv.h"

unsigned node__next(const node *n, int dir)
{
	return (n->q + n->p + (unsigned)(dir > 0 ? 1 : n->p - 1)) % n->p;
}

const char *node__addr(const node *n, unsigned q)
{
	const char *a = q < n->p && n->io.peer_name ? n->io.peer_name(n->io.ctx, q) : NULL;
	return a ? a : "?";
}

void node__log(const node *n, int level, const char *fmt, ...)
{
	if (!n->io.log)
		return;
	char text[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(text, sizeof text, fmt, ap);
	va_end(ap);
	n->io.log(n->io.ctx, level, text);
}

uint64_t node__now_us(const node *n)
{
	return n->io.now_us(n->io.ctx);
}

uint64_t node__now_ms(const node *n)
{
	return node__now_us(n) / 1000u;
}

int node_create(node **out, const node_params *params, const node_io *io,
                const node_store *store)
{
	*out = NULL;
	if (!params || !io || params->nodes == 0 || params->index >= params->nodes ||
	    !io->ring_send || !io->client_send || !io->client_close || !io->ring_backlog ||
	    !io->hold || !io->now_us || !io->random)
		return ALIGN_EINVAL;
	if (store && (!store->prepare || !store->commit || !store->discard || !store->load ||
	              !store->where))
		return ALIGN_EINVAL;
	node *n = calloc(1, sizeof *n);
	if (!n)
		return ALIGN_ENOMEM;
	n->pr = *params;
	snprintf(n->name, sizeof n->name, "%s", params->name ? params->name : "");
	n->pr.name = n->name;
	n->io = *io;
	n->store = store;
	n->q = params->index;
	n->p = params->nodes;
	n->start_ms = node__now_ms(n);
	n->lock_owner = -1;
	n->lock_queue = calloc(n->p, sizeof *n->lock_queue);
	n->notice_seen = calloc(n->p, sizeof *n->notice_seen);
	if (!n->lock_queue || !n->notice_seen) {
		node_destroy(n);
		return ALIGN_ENOMEM;
	}
	/* Notice ids start from the clock so a restarted node's first notice
	 * is not taken for one its previous life already sent. */
	n->notice_next = (uint32_t)n->start_ms;
	n->next_seq = (uint32_t)(n->start_ms * 7);
	for (int i = 0; i < 2; i++)
		n->in_tail[i] = &n->in[i];
	*out = n;
	return 0;
}

void node_hello(const node *n, align_msg *h)
{
	memset(h, 0, sizeof *h);
	h->type = ALIGN_MSG_HELLO;
	h->u.hello.role = ALIGN_ROLE_NODE;
	h->u.hello.index = n->q;
	h->u.hello.nodes = n->p;
	h->u.hello.ring = n->pr.ring_id;
	snprintf(h->u.hello.name, sizeof h->u.hello.name, "%s", n->name);
}

int node_hello_ok(const node *n, int dir, const align_msg *m, char *why, size_t len)
{
	unsigned want = node__next(n, dir);
	if (m->type == ALIGN_MSG_HELLO && m->u.hello.role != ALIGN_ROLE_NODE)
		snprintf(why, len, "a client's HELLO on the ring port");
	else if (m->type != ALIGN_MSG_HELLO)
		snprintf(why, len, "expected a node's HELLO, got %s", align_msg_name(m->type));
	else if (m->u.hello.ring != n->pr.ring_id || m->u.hello.nodes != n->p)
		snprintf(why, len, "ring mismatch: the peer's node list differs from ours");
	else if (m->u.hello.index != want)
		snprintf(why, len, "peer is node %u, expected node %u", m->u.hello.index, want);
	else
		return 1;
	return 0;
}

void node__drop_volume(node *n)
{
	align_slab_destroy(n->s);
	align_layout_destroy(n->l);
	n->s = NULL;
	n->l = NULL;
	n->have = 0;
	n->yaw = 0;
	n->alt = 0;
	n->vol_id = 0;
	n->vol_gen++;
	node__trim(n);
}

void node__no_volume(const node *n, char *buf, size_t len)
{
	if (n->store_code)
		snprintf(buf, len, "%.200s: submit the volume again", n->fault);
	else if (n->fault[0])
		snprintf(buf, len, "node %u holds no volume (%.150s) and none is saved: submit one",
		         n->q, n->fault);
	else
		snprintf(buf, len, "node %u holds no volume and none is saved%s%.100s%s: "
		         "submit one (alignctl submit)", n->q, n->store ? " in " : "",
		         n->store ? n->store->where : "", n->store ? " (no alignd.volume)" : "");
}

void node__trim(node *n)
{
	if (n->io.trim)
		n->io.trim(n->io.ctx);
}

void node_destroy(node *n)
{
	if (!n)
		return;
	node__frame_drop(n);
	node__exec_abort(n);
	node__submit_suspend(n); /* a stop in the commit pass is a failure too */
	node__drop_volume(n);
	while (n->clients) {
		client *c = n->clients;
		n->clients = c->next;
		node__session_free(n, c->rs);
		node__client_out_free(c);
		free(c);
	}
	free(n->deferred.records);
	node__render_op_free(n); /* a node stopped while its render's tiles come */
	free(n->org.records); /* a node stopped in its own commit pass */
	free(n->lock_queue);
	free(n->notice_seen);
	free(n);
}

int node__send_ring(node *n, int dir, const align_msg *m)
{
	if (n->p == 1 || !n->up[DIR_IDX(dir)])
		return -1;
	unsigned char *buf;
	size_t len;
	int rc = align_msg_encode(m, n->pr.compress_min, &buf, &len);
	if (rc) {
		node__log(n, NODE_LOG_WARN, "cannot encode %s: %s", align_msg_name(m->type), align_strerror(rc));
		return -1;
	}
	return node__send_ring_wire(n, dir, buf, len);
}

int node__send_ring_wire(node *n, int dir, unsigned char *buf, size_t len)
{
	if (n->p == 1 || !n->up[DIR_IDX(dir)]) {
		free(buf);
		return -1;
	}
	n->wire[DIR_IDX(dir)] += len;
	return n->io.ring_send(n->io.ctx, dir, buf, len);
}

int node__send_client(node *n, node_client c, const align_msg *m)
{
	unsigned char *buf;
	size_t len;
	if (!c || align_msg_encode(m, n->pr.compress_min, &buf, &len))
		return -1;
	client *cl = node__client(n, c);
	if (cl && cl->corked)
		return node__frame_hold(cl, buf, len);
	return n->io.client_send(n->io.ctx, c, buf, len);
}

void node__client_error(node *n, node_client c, uint32_t req, int code, const char *fmt, ...)
{
	align_msg e = {.type = ALIGN_MSG_ERROR, .id = req};
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(e.u.error.text, sizeof e.u.error.text, fmt, ap);
	va_end(ap);
	e.u.error.code = code < 0 ? code : ALIGN_EPROTO;
	e.u.error.node = n->q;
	e.u.error.origin = n->q;
	node__log(n, NODE_LOG_INFO, "client %llu: %s", (unsigned long long)c, e.u.error.text);
	node__send_client(n, c, &e);
}

/* CRC-32 of the owned cells of slab s, in held order, plane by plane: the
 * same walk `alignctl align --local --checksums` makes over an align_dvol. */
static uint32_t owned_crc(const node *n, const align_layout *l, const align_slab *s)
{
	uLong crc = crc32(0L, Z_NULL, 0);
	size_t owned = align_layout_owned(l, n->q), side = align_layout_side(l);
	uInt cb = (uInt)align_layout_cell_bytes(l);
	for (size_t h = 0; h < owned; h++) {
		size_t slot = align_slab_held_slot(s, h);
		for (size_t k = 0; k < side; k++)
			crc = crc32(crc, align_slab_cell(s, slot, k), cb);
	}
	return (uint32_t)crc;
}

void node__record(node *n, align_node_report *r, unsigned op, unsigned flags, int code)
{
	/* A submit's records tell of the volume it prepared, not the one held. */
	int sub = op == OP_SUBMIT && n->sub.active;
	const align_layout *l = sub ? n->sub.l : n->l;
	const align_slab *s = sub ? n->sub.s : n->s;
	memset(r, 0, sizeof *r);
	r->index = n->q;
	r->nodes = n->p;
	r->flags = (n->have || sub ? ALIGN_NODE_VOLUME : 0) |
	           (n->ex.active && !n->ex.done ? ALIGN_NODE_BUSY : 0);
	r->code = code;
	r->sector = n->have || sub ? align_slab_sector(s) : -1;
	r->yaw = sub ? 0 : n->yaw;
	r->uptime_ms = node__now_ms(n) - n->start_ms;
	if (n->have || sub) {
		const align_layout_desc *d = align_layout_desc_of(l);
		r->nx = (uint32_t)d->nx;
		r->ny = (uint32_t)d->ny;
		r->nz = (uint32_t)d->nz;
		r->owned_first = (uint32_t)align_slab_held_slot(s, 0);
		if (d->partition == ALIGN_PART_CYCLIC)
			r->flags |= ALIGN_NODE_CYCLIC;
		r->owned = (uint32_t)align_layout_owned(l, n->q);
		r->held = (uint32_t)align_slab_held(s);
		if (flags & ALIGN_WIRE_WANT_CRC)
			r->crc = owned_crc(n, l, s);
	}
	for (int i = 0; i < 2; i++) {
		r->sent[i] = n->sent[i];
		r->op_sent[i] = n->op_sent[i];
		r->wire[i] = n->wire[i];
	}
	r->op_rounds = n->op_rounds;
	r->op_messages = n->op_messages;
	r->volume = sub ? n->sub.volume : n->vol_id;
	r->store = n->store_code;
}

void node__report_pass(node *n, const align_msg *m, unsigned op, int code)
{
	uint32_t count = m ? m->u.report.count : 0;
	if (count >= n->p) {
		node__fail(n, ALIGN_EPROTO, 1, "node %u: REPORT with %u records on a ring of %u",
		           n->q, count, n->p);
		return;
	}
	unsigned char *rec = malloc(((size_t)count + 1) * ALIGN_WIRE_RECORD);
	if (!rec) {
		node__fail(n, ALIGN_ENOMEM, 1, "node %u: out of memory for a report", n->q);
		return;
	}
	if (count)
		memcpy(rec, m->u.report.records, (size_t)count * ALIGN_WIRE_RECORD);
	align_node_report r;
	unsigned flags = op == OP_ALIGN ? n->ex.flags : ALIGN_WIRE_WANT_CRC;
	node__record(n, &r, op, flags, code);
	align_wire_record_put(rec + (size_t)count * ALIGN_WIRE_RECORD, &r);
	align_msg out = {.type = ALIGN_MSG_REPORT, .id = m ? m->id : n->org.seq};
	out.u.report.op = op;
	out.u.report.origin = m ? m->u.report.origin : n->q;
	out.u.report.count = count + 1;
	out.u.report.code = m && m->u.report.code ? m->u.report.code : code;
	out.u.report.records = rec;
	if (n->p == 1)
		node__origin_report(n, &out);
	else if (node__send_ring(n, +1, &out))
		node__fail(n, ALIGN_ECONN, 1, "node %u: cannot pass the report on: link to node %u (%s) is down",
		           n->q, node__next(n, +1), node__addr(n, node__next(n, +1)));
	free(rec);
	node__trim(n); /* the operation is over here: round and slice buffers went */
}

/* ------------------------------------------------------------------------
 * Failures
 */
static void fail_local(node *n, int code, const char *text)
{
	/* A submit this node began and has not committed cannot have been
	 * committed anywhere: what the nodes prepared of it goes, after the
	 * failure, by its abort pass (if the ring still carries it). */
	int undo = n->sub.active && n->sub.origin == n->q && n->org.kind == OP_SUBMIT &&
	           !n->org.records && !n->org.aborting;
	align_msg ab = {.type = ALIGN_MSG_SUBMIT_END, .id = n->sub.seq};
	ab.u.end.flags = ALIGN_WIRE_ABORT;
	ab.u.end.origin = n->q;
	node__exec_abort(n);
	if (undo)
		node__submit_abort(n);
	else
		node__submit_suspend(n);
	free(n->deferred.records);
	n->deferred.records = NULL;
	n->deferred.active = 0;
	n->lock_owner = -1;
	n->lock_waiting = 0;
	node__store_load(n);
	if (!n->have && !n->store_code)
		snprintf(n->fault, sizeof n->fault, "%s", text);
	if (undo && n->p > 1)
		node__send_ring(n, +1, &ab);
	if (n->org.kind)
		node__origin_fail(n, code, text);
	node__start_next(n);
}

void node__fail(node *n, int code, int broadcast, const char *fmt, ...)
{
	align_msg e = {.type = ALIGN_MSG_ERROR};
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(e.u.error.text, sizeof e.u.error.text, fmt, ap);
	va_end(ap);
	node__log(n, NODE_LOG_WARN, "%s", e.u.error.text);
	fail_local(n, code, e.u.error.text);
	if (broadcast && n->p > 1) {
		e.id = ++n->notice_next;
		e.u.error.code = code;
		e.u.error.node = n->q;
		e.u.error.origin = n->q;
		e.u.error.volume = n->have ? n->vol_id : 0;
		n->notice_seen[n->q] = e.id;
		node__send_ring(n, +1, &e);
		node__send_ring(n, -1, &e);
	}
}

/* A notice travels on in the direction it came until it would reach the
 * node that raised it; each node acts on one only once. */
static void on_notice(node *n, int from, const align_msg *m)
{
	uint32_t r = m->u.error.origin;
	if (r >= n->p || r == n->q || n->notice_seen[r] == m->id)
		return;
	n->notice_seen[r] = m->id;
	node__log(n, NODE_LOG_WARN, "ring failure: %s", m->u.error.text);
	/* The failed node holds a volume committed, perhaps the one a failure
	 * cut the commit pass off from here: then fail_local loads it. */
	char text[ALIGN_WIRE_TEXT_MAX + 1];
	snprintf(text, sizeof text, "%s", m->u.error.text);
	if (node__store_roll_forward(n, m->u.error.volume))
		snprintf(text, sizeof text, "%.150s (node %u had missed the commit of volume %016llx "
		         "and has taken it now: try again)", m->u.error.text, n->q,
		         (unsigned long long)m->u.error.volume);
	fail_local(n, m->u.error.code, text);
	if (node__next(n, -from) != r)
		node__send_ring(n, -from, m);
}

/* ------------------------------------------------------------------------
 * The ring lock
 */
static void grant(node *n, uint32_t origin)
{
	n->lock_owner = origin;
	if (origin == n->q) {
		node__origin_granted(n);
		return;
	}
	align_msg g = {.type = ALIGN_MSG_LOCK};
	g.u.lock.op = ALIGN_LOCK_GRANT;
	g.u.lock.origin = origin;
	if (node__send_ring(n, +1, &g))
		node__fail(n, ALIGN_ECONN, 1, "node 0: cannot grant the lock: link to node 1 is down");
}

static void lock_at0(node *n, unsigned op, uint32_t origin)
{
	if (op == ALIGN_LOCK_ACQUIRE) {
		if (n->lock_owner < 0) {
			grant(n, origin);
			return;
		}
		for (unsigned i = 0; i < n->lock_waiting; i++)
			if (n->lock_queue[i] == origin)
				return;
		if (n->lock_waiting < n->p)
			n->lock_queue[n->lock_waiting++] = origin;
	} else if (op == ALIGN_LOCK_RELEASE && n->lock_owner == (int64_t)origin) {
		n->lock_owner = -1;
		if (n->lock_waiting) {
			uint32_t next = n->lock_queue[0];
			memmove(n->lock_queue, n->lock_queue + 1, --n->lock_waiting * sizeof *n->lock_queue);
			grant(n, next);
		}
	}
}

static void lock_send(node *n, unsigned op)
{
	if (n->q == 0) {
		lock_at0(n, op, 0);
		return;
	}
	align_msg l = {.type = ALIGN_MSG_LOCK};
	l.u.lock.op = op;
	l.u.lock.origin = n->q;
	if (node__send_ring(n, +1, &l))
		node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u (%s) is down", n->q,
		           node__next(n, +1), node__addr(n, node__next(n, +1)));
}

void node__lock_request(node *n)
{
	lock_send(n, ALIGN_LOCK_ACQUIRE);
}

void node__lock_release(node *n)
{
	if (n->org.locked) {
		n->org.locked = 0;
		lock_send(n, ALIGN_LOCK_RELEASE);
	}
}

static void on_lock(node *n, const align_msg *m)
{
	uint32_t o = m->u.lock.origin;
	if (o >= n->p)
		return;
	if (m->u.lock.op == ALIGN_LOCK_GRANT && o == n->q) {
		if (n->org.kind && !n->org.locked)
			node__origin_granted(n);
		else
			lock_send(n, ALIGN_LOCK_RELEASE); /* nobody wants it any more */
		return;
	}
	if (m->u.lock.op != ALIGN_LOCK_GRANT && n->q == 0) {
		lock_at0(n, m->u.lock.op, o);
		return;
	}
	node__send_ring(n, +1, m);
}

/* ------------------------------------------------------------------------
 * Ring messages
 */
static void defer_report(node *n, const align_msg *m)
{
	size_t bytes = (size_t)m->u.report.count * ALIGN_WIRE_RECORD;
	unsigned char *r = malloc(bytes ? bytes : 1);
	if (!r) {
		node__fail(n, ALIGN_ENOMEM, 1, "node %u: out of memory", n->q);
		return;
	}
	memcpy(r, m->u.report.records, bytes);
	free(n->deferred.records);
	n->deferred.active = 1;
	n->deferred.m = *m;
	n->deferred.records = r;
	n->deferred.m.u.report.records = r;
}

/* Every slice has been sent: pass that on first, then save here, so that
 * the nodes save their slabs at once, not one after another as the
 * REPORT comes round (it then finds them saved).  A failure here is the
 * ring's, as in the REPORT. */
static void prepare_pass(node *n, const align_msg *m)
{
	if (m->u.end.origin == n->q || !n->sub.active || m->id != n->sub.seq)
		return; /* back round, or its submit is over here */
	if (node__next(n, +1) != m->u.end.origin && node__send_ring(n, +1, m)) {
		node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u is down", n->q,
		           node__next(n, +1));
		return;
	}
	char why[ALIGN_WIRE_TEXT_MAX + 1];
	int rc = node__submit_prepare(n, why, sizeof why);
	if (rc)
		node__fail(n, rc, 1, "%s", why);
}

static void on_report(node *n, const align_msg *m)
{
	if (m->u.report.origin == n->q) {
		node__origin_report(n, m);
		return;
	}
	switch (m->u.report.op) {
	case OP_SUBMIT: {
		/* Prepare: complete and on disk here, or the ring hears why. */
		char why[ALIGN_WIRE_TEXT_MAX + 1];
		int rc = m->u.report.code ? 0 : node__submit_prepare(n, why, sizeof why);
		if (rc)
			node__fail(n, rc, 1, "%s", why);
		else
			node__report_pass(n, m, OP_SUBMIT, 0);
		break;
	}
	case OP_ALIGN:
		/* Pass it on only once this node's own rounds are over. */
		if (n->ex.active && !n->ex.done && n->ex.seq == m->id)
			defer_report(n, m);
		else
			node__report_pass(n, m, OP_ALIGN, n->ex.active && n->ex.seq == m->id ? 0 : ALIGN_ESTATE);
		break;
	default:
		node__report_pass(n, m, OP_STATUS, 0);
		break;
	}
}

static int from_left_only(unsigned type)
{
	return type == ALIGN_MSG_SUBMIT_BEGIN || type == ALIGN_MSG_SLICE ||
	       type == ALIGN_MSG_SUBMIT_END || type == ALIGN_MSG_ALIGN ||
	       type == ALIGN_MSG_REPORT || type == ALIGN_MSG_LOCK || type == ALIGN_MSG_RENDER;
}

/* An operation going round the ring from origin: -1 when it came back to
 * its origin (or names none), so that this node does not take it; else 0,
 * after passing it on to the right unless that is the origin. */
static int pass_on(node *n, const align_msg *m, uint32_t origin)
{
	if (origin == n->q || origin >= n->p)
		return -1;
	if (node__next(n, +1) != origin)
		node__send_ring(n, +1, m);
	return 0;
}

static void ring_msg(node *n, int from, const align_msg *m);

void node_ring_msg(node *n, int from, const align_msg *m)
{
	/* A pending frame waits only through its next view's alignment. */
	if (m->type != ALIGN_MSG_ROUND)
		node__frame_flush(n);
	ring_msg(n, from, m);
	node__frame_settle(n);
}

static void ring_msg(node *n, int from, const align_msg *m)
{
	unsigned peer = node__next(n, from);
	if ((from > 0 && from_left_only(m->type)) ||
	    (m->type == ALIGN_MSG_ROUND && m->u.round.dir != -from) ||
	    (m->type == ALIGN_MSG_TILE && m->u.tile.origin < n->p && m->u.tile.node < n->p &&
	     node__tile_dir(n, m->u.tile.origin, m->u.tile.node) != -from) ||
	    !(from_left_only(m->type) || m->type == ALIGN_MSG_ROUND || m->type == ALIGN_MSG_TILE ||
	      m->type == ALIGN_MSG_ERROR)) {
		node__fail(n, ALIGN_EPROTO, 1, "node %u: node %u (%s) sent %s the wrong way", n->q,
		           peer, node__addr(n, peer), align_msg_name(m->type));
		return;
	}
	int rc = 0;
	switch (m->type) {
	case ALIGN_MSG_SUBMIT_BEGIN:
		if (pass_on(n, m, m->u.submit.origin))
			return;
		rc = node__submit_begin(n, m, m->id);
		break;
	case ALIGN_MSG_SLICE:
		if (!n->sub.active)
			return; /* in flight when its submit failed */
		rc = node__submit_slice(n, m);
		if (rc == 0 && !n->left_held && n->io.ring_backlog(n->io.ctx, +1) > NODE_HIGH_WATER) {
			n->left_held = 1;
			n->io.hold(n->io.ctx, 0, 1);
		}
		break;
	case ALIGN_MSG_SUBMIT_END:
		if (m->u.end.flags & ALIGN_WIRE_PREPARE) {
			prepare_pass(n, m);
			return;
		}
		if (m->u.end.origin == n->q) {
			if (m->u.end.flags & ALIGN_WIRE_COMMIT)
				node__origin_commit_done(n);
			else if (m->id == n->org.seq) /* not that of a failed one */
				node__origin_abort_done(n);
			return;
		}
		if ((m->u.end.flags & ALIGN_WIRE_COMMIT) && !n->sub.active && n->pend_seq &&
		    m->id == n->pend_seq) {
			/* A failure elsewhere came first, but this is the commit of
			 * what it left prepared here. */
			if (node__store_roll_forward(n, n->pend_id))
				node__store_load(n);
		} else if (m->u.end.flags & ALIGN_WIRE_COMMIT) {
			char why[ALIGN_WIRE_TEXT_MAX + 1] = "";
			rc = n->sub.active && m->id != n->sub.seq ? ALIGN_ESTATE :
			     node__submit_commit(n, why, sizeof why);
			if (rc && !why[0])
				snprintf(why, sizeof why, "node %u: a commit of another submit than the "
				         "one it holds", n->q);
			if (rc) {
				node__fail(n, rc, 1, "%s", why);
				return;
			}
		} else if (n->sub.active ? n->sub.seq == m->id && n->sub.origin == m->u.end.origin :
		           n->pend_seq == m->id && n->pend_origin == m->u.end.origin) {
			/* This submit's, or what a failure left prepared of it: the
			 * volume held stays. */
			node__submit_abort(n);
		}
		node__send_ring(n, +1, m);
		return;
	case ALIGN_MSG_ALIGN:
		if (pass_on(n, m, m->u.align.origin) || node__same_volume(n, m->u.align.volume))
			return;
		rc = node__exec_start(n, m->id, m->u.align.origin, m->u.align.yaw, m->u.align.flags);
		if (rc == 0)
			node__exec_advance(n);
		break;
	case ALIGN_MSG_RENDER:
		if (m->u.render.op != ALIGN_RENDER_RING) {
			rc = ALIGN_EPROTO;
			break;
		}
		if (pass_on(n, m, m->u.render.origin) || node__same_volume(n, m->u.render.volume))
			return;
		rc = node__render_begin(n, m, m->id);
		if (rc == 0)
			node__exec_advance(n);
		break;
	case ALIGN_MSG_TILE:
		/* On the way it came: round the ring the shorter way. */
		if (m->u.tile.origin == n->q)
			node__render_tile(n, from, m);
		else if (m->u.tile.origin < n->p && node__send_ring(n, -from, m))
			node__fail(n, ALIGN_ECONN, 1, "node %u: cannot pass a tile on: link to node %u "
			           "(%s) is down", n->q, node__next(n, -from),
			           node__addr(n, node__next(n, -from)));
		return;
	case ALIGN_MSG_ROUND:
		node__exec_round(n, from, m);
		return;
	case ALIGN_MSG_REPORT:
		on_report(n, m);
		return;
	case ALIGN_MSG_LOCK:
		on_lock(n, m);
		return;
	case ALIGN_MSG_ERROR:
		on_notice(n, from, m);
		return;
	default:
		return;
	}
	if (rc && !n->have) {
		char why[ALIGN_WIRE_TEXT_MAX + 1];
		node__no_volume(n, why, sizeof why);
		node__fail(n, rc, 1, "node %u: %s: %s", n->q, align_msg_name(m->type), why);
	} else if (rc) {
		node__fail(n, rc, 1, "node %u: %s: %s", n->q, align_msg_name(m->type),
		           align_strerror(rc));
	}
}

int node__same_volume(node *n, uint64_t id)
{
	/* A volume the ring committed while a failure kept its commit away. */
	if (node__store_roll_forward(n, id))
		node__store_load(n);
	if (!n->have || id == n->vol_id)
		return 0; /* no volume: the operation fails on its own, naming why */
	node__fail(n, ALIGN_EMISMATCH, 1, "node %u holds volume %016llx, the ring %016llx: "
	           "submit the volume again", n->q, (unsigned long long)n->vol_id,
	           (unsigned long long)id);
	return -1;
}

/* ------------------------------------------------------------------------
 * Links and time
 */
void node_link(node *n, int dir, int up)
{
	node__frame_flush(n);
	int i = DIR_IDX(dir);
	unsigned peer = node__next(n, dir);
	if (up) {
		n->up[i] = 1;
		node__log(n, NODE_LOG_INFO, "link to %s neighbour node %u (%s) is up", dir > 0 ? "right" : "left",
		         peer, node__addr(n, peer));
		return;
	}
	if (!n->up[i])
		return;
	n->up[i] = 0;
	if (dir < 0)
		n->left_held = 0;
	node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u (%s) lost", n->q, peer,
	           node__addr(n, peer));
}

void node_drain(node *n, int dir)
{
	node__frame_flush(n);
	if (dir < 0)
		return;
	if (n->left_held) {
		n->left_held = 0;
		n->io.hold(n->io.ctx, 0, 0);
	}
	for (client *c = n->clients; c; c = c->next)
		if (c->held && c->streaming) { /* queued clients stay held */
			c->held = 0;
			n->io.hold(n->io.ctx, c->id, 0);
		}
}

void node_tick(node *n)
{
	node__frame_flush(n);
	uint64_t now = node__now_ms(n);
	if (n->ex.active && !n->ex.done && now > n->ex.deadline)
		node__fail(n, ALIGN_ETIMEDOUT, 1,
		           "node %u: no progress for %u s in round %u of step %zu (waiting for node %u or %u)",
		           n->q, n->pr.timeout, n->ex.round, n->ex.step, node__next(n, -1),
		           node__next(n, +1));
	else if (n->org.kind && (n->org.locked || n->org.kind == OP_STATUS) &&
	         now > n->org.deadline) /* waiting for the lock is not a stall */
		node__fail(n, ALIGN_ETIMEDOUT, 1, "node %u: the ring did not answer within %u s",
		           n->q, n->pr.timeout);
}
