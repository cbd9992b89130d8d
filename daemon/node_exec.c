/*
 * Executing a plan as ring rounds (node.h), the way align_dvol does in
 * memory: in round r of a shift step every node packs one message per
 * neighbour, sends both, waits for the ones it is owed and applies them.
 * Every node computes the same plan, so each knows which messages to
 * expect; empty messages are not sent.  A neighbour can be up to p-1 rounds
 * ahead, so early messages wait in a queue per link, bounded in bytes.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "node_priv.h"

static void inmsg_free(inmsg *m)
{
	free(m->block);
	free(m);
}

static void purge(node *n, int all, uint32_t keep)
{
	for (int i = 0; i < 2; i++) {
		inmsg **pp = &n->in[i];
		while (*pp) {
			inmsg *m = *pp;
			if (all || m->seq != keep) {
				*pp = m->next;
				n->in_bytes -= m->len;
				inmsg_free(m);
			} else {
				pp = &m->next;
			}
		}
		n->in_tail[i] = pp;
	}
}

void node__exec_abort(node *n)
{
	node__render_abort(n);
	align_plan_destroy(n->ex.plan);
	memset(&n->ex, 0, sizeof n->ex);
	purge(n, 1, 0);
}

int node__exec_start(node *n, uint32_t seq, uint32_t origin, double yaw, unsigned flags)
{
	if (!n->have)
		return ALIGN_ESTATE;
	if (n->ex.active && !n->ex.done)
		return ALIGN_ESTATE;
	align_plan *p;
	int rc = align_plan_create_for(&p, n->l, n->yaw, yaw,
	                               (n->alt ? ALIGN_FROM_ALT : 0) | (flags & ALIGN_TO_ALT));
	if (rc)
		return rc;
	if ((rc = align_slab_check_start(n->s, p)) != 0) {
		align_plan_destroy(p);
		return rc;
	}
	/* Round 1 carries the most; no message may exceed what peers take. */
	size_t cap = 0;
	for (size_t st = 0; st < align_plan_steps(p); st++)
		for (int dir = -1; dir <= 1; dir += 2) {
			size_t b = align_slab_round_bytes(n->s, p, st, 1, dir);
			if (b > cap)
				cap = b;
		}
	if (cap + 12 > n->pr.max_message) {
		align_plan_destroy(p);
		return ALIGN_ELIMIT;
	}
	align_plan_destroy(n->ex.plan);
	memset(&n->ex, 0, sizeof n->ex);
	exec *e = &n->ex;
	e->active = 1;
	e->seq = seq;
	e->origin = origin;
	e->yaw = yaw;
	e->flags = flags;
	e->plan = p;
	e->steps = align_plan_steps(p);
	e->deadline = node__now_ms(n) + 1000ull * n->pr.timeout;
	n->op_sent[0] = n->op_sent[1] = n->op_rounds = n->op_messages = 0;
	purge(n, 0, seq);
	return 0;
}

/* Queue a round's cells: in block (taken, data points into it, freed with
 * the message even on failure), or copied when block is NULL. */
static int enqueue(node *n, int idx, uint32_t seq, uint32_t step, uint32_t round,
                   const void *data, size_t len, void *block)
{
	/* Early rounds of one plan can never add up to more than the volume. */
	inmsg *m = n->in_bytes + len <= n->pr.max_volume + n->pr.max_message ?
	           malloc(sizeof *m + (block ? 0 : len)) : NULL;
	if (!m) {
		free(block);
		return n->in_bytes + len > n->pr.max_volume + n->pr.max_message ? ALIGN_ELIMIT :
		                                                                   ALIGN_ENOMEM;
	}
	m->next = NULL;
	m->seq = seq;
	m->step = step;
	m->round = round;
	m->len = len;
	m->block = block;
	m->data = block ? data : m->cells;
	if (len && !block)
		memcpy(m->cells, data, len);
	*n->in_tail[idx] = m;
	n->in_tail[idx] = &m->next;
	n->in_bytes += len;
	return 0;
}

void node__exec_round(node *n, int from, const align_msg *m)
{
	/* The transport's receive buffer, when it can give it: no copy. */
	void *block = n->io.take ? n->io.take(n->io.ctx) : NULL;
	int rc = enqueue(n, DIR_IDX(from), m->id, m->u.round.step, m->u.round.round,
	                 m->u.round.data, m->u.round.len, block);
	if (rc) {
		unsigned peer = node__next(n, from);
		node__fail(n, rc, 1, "node %u: node %u (%s) sent more rounds than fit", n->q, peer,
		           node__addr(n, peer));
		return;
	}
	if (n->ex.active && !n->ex.done)
		node__exec_advance(n);
}

/* The head of a link's queue once messages of dead operations are gone. */
static inmsg *head(node *n, int idx)
{
	while (n->in[idx] && n->in[idx]->seq != n->ex.seq) {
		inmsg *m = n->in[idx];
		n->in[idx] = m->next;
		n->in_bytes -= m->len;
		inmsg_free(m);
	}
	if (!n->in[idx])
		n->in_tail[idx] = &n->in[idx];
	return n->in[idx];
}

static void pop(node *n, int idx)
{
	inmsg *m = n->in[idx];
	n->in[idx] = m->next;
	if (!n->in[idx])
		n->in_tail[idx] = &n->in[idx];
	n->in_bytes -= m->len;
	inmsg_free(m);
}

static int owed(const int32_t *d, size_t side, unsigned r, int dir)
{
	for (size_t k = 0; k < side; k++)
		if (dir > 0 ? d[k] >= (int32_t)r : d[k] <= -(int32_t)r)
			return 1;
	return 0;
}

/* Round e->round's message toward dir, packed where it is sent from: in
 * the wire buffer itself, unless deflate may be tried on it. */
static int send_dir(node *n, int dir, size_t len)
{
	exec *e = &n->ex;
	align_msg m = {.type = ALIGN_MSG_ROUND, .id = e->seq};
	m.u.round.step = (uint32_t)e->step;
	m.u.round.round = e->round;
	m.u.round.dir = dir;
	m.u.round.len = len;
	unsigned char *buf, *cells;
	size_t wlen;
	int rc = align_msg_encode_open(&m, &buf, &wlen, &cells);
	if (rc)
		return rc;
	if ((rc = align_slab_round_pack(n->s, e->plan, e->step, e->round, dir, cells, len))) {
		free(buf);
		return rc;
	}
	if (n->pr.compress_min && len >= n->pr.compress_min) {
		m.u.round.data = cells;
		rc = node__send_ring(n, dir, &m) ? ALIGN_ECONN : 0;
		free(buf);
		return rc;
	}
	align_wire_seal(buf, wlen);
	return node__send_ring_wire(n, dir, buf, wlen) ? ALIGN_ECONN : 0;
}

static int send_round(node *n)
{
	exec *e = &n->ex;
	for (int dir = 1; dir >= -1; dir -= 2) {
		size_t len = align_slab_round_bytes(n->s, e->plan, e->step, e->round, dir);
		if (!len)
			continue;
		int rc;
		if (n->p == 1) {
			/* A ring of one is its own neighbour on both sides. */
			unsigned char *b = malloc(len);
			if (!b)
				return ALIGN_ENOMEM;
			if ((rc = align_slab_round_pack(n->s, e->plan, e->step, e->round, dir, b, len))) {
				free(b);
				return rc;
			}
			if ((rc = enqueue(n, DIR_IDX(-dir), e->seq, (uint32_t)e->step, e->round, b,
			                  len, b)) != 0)
				return rc;
			continue;
		}
		if ((rc = send_dir(n, dir, len)) != 0)
			return rc;
		n->sent[DIR_IDX(dir)] += len;
		n->op_sent[DIR_IDX(dir)] += len;
		n->op_messages++;
	}
	n->op_rounds++;
	return 0;
}

static void finish(node *n)
{
	exec *e = &n->ex;
	e->done = 1;
	n->yaw = remainder(e->yaw, 360.0);
	n->alt = (e->flags & ALIGN_TO_ALT) != 0;
	align_plan_destroy(e->plan);
	e->plan = NULL;
	node__log(n, NODE_LOG_DEBUG, "aligned to %g: %llu rounds, %llu+%llu bytes sent", n->yaw,
	          (unsigned long long)n->op_rounds, (unsigned long long)n->op_sent[0],
	          (unsigned long long)n->op_sent[1]);
	if (e->render) {
		node__render_done(n);
	} else if (e->origin == n->q) {
		node__report_pass(n, NULL, OP_ALIGN, 0);
	} else if (n->deferred.active && n->deferred.m.id == e->seq) {
		align_msg m = n->deferred.m;
		unsigned char *rec = n->deferred.records;
		n->deferred.active = 0;
		n->deferred.records = NULL;
		node__report_pass(n, &m, OP_ALIGN, 0);
		free(rec);
	}
}

void node__exec_launch(node *n, const align_msg *m)
{
	if (n->p > 1 && node__send_ring(n, +1, m)) {
		node__fail(n, ALIGN_ECONN, 1, "node %u: link to node %u is down", n->q,
		           node__next(n, +1));
		return;
	}
	node__exec_advance(n);
}

void node__exec_advance(node *n)
{
	exec *e = &n->ex;
	while (e->active && !e->done) {
		const align_plan *p = e->plan;
		if (e->step == align_plan_steps(p)) {
			finish(n);
			return;
		}
		unsigned R = align_plan_step_rounds(p, e->step);
		int rc;
		if (align_plan_step_kind(p, e->step) != ALIGN_STEP_SHIFT || R == 0) {
			if ((rc = align_slab_step_end(n->s, p, e->step)) != 0)
				goto fail;
			e->step++;
			continue;
		}
		if (e->round == 0) {
			e->round = 1;
			e->sent = 0;
		}
		if (!e->sent) {
			if ((rc = send_round(n)) != 0)
				goto fail;
			e->sent = 1;
		}
		const int32_t *d = align_plan_shifts(p, e->step);
		size_t side = align_plan_side(p);
		int wl = owed(d, side, e->round, +1), wr = owed(d, side, e->round, -1);
		inmsg *L = wl ? head(n, DIR_IDX(-1)) : NULL, *Rm = wr ? head(n, DIR_IDX(+1)) : NULL;
		if ((wl && !L) || (wr && !Rm))
			return; /* wait for the neighbours */
		if ((L && (L->step != e->step || L->round != e->round)) ||
		    (Rm && (Rm->step != e->step || Rm->round != e->round))) {
			rc = ALIGN_EPROTO;
			goto fail;
		}
		rc = align_slab_round_apply(n->s, p, e->step, e->round, L ? L->data : NULL,
		                            L ? L->len : 0, Rm ? Rm->data : NULL, Rm ? Rm->len : 0);
		if (L)
			pop(n, DIR_IDX(-1));
		if (Rm)
			pop(n, DIR_IDX(+1));
		if (rc)
			goto fail;
		e->deadline = node__now_ms(n) + 1000ull * n->pr.timeout;
		if (e->round == R) {
			if ((rc = align_slab_step_end(n->s, p, e->step)) != 0)
				goto fail;
			e->step++;
			e->round = 0;
		} else {
			e->round++;
			e->sent = 0;
		}
		continue;
	fail:
		if (rc == ALIGN_ECONN) {
			unsigned peer = node__next(n, n->up[DIR_IDX(+1)] ? -1 : +1);
			node__fail(n, rc, 1, "node %u: round %u of step %zu: link to node %u (%s) "
			           "is down", n->q, e->round, e->step, peer, node__addr(n, peer));
			return;
		}
		node__fail(n, rc, 1, "node %u: round %u of step %zu: %s", n->q, e->round, e->step,
		           align_strerror(rc));
		return;
	}
}
