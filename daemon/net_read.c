/*
 * Reading from peers (net.h): bytes go to the connection's decoder, and
 * whole messages on to the handshake, the HELLO checks and the node.
 * Inside a big payload the socket is read straight into the decoder's
 * buffer, and a ROUND's buffer is handed to the node as it is (io take):
 * shift cells are copied once, by the kernel, on their way in.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "net_priv.h"

static void on_frame(conn *c, const align_wire_frame *f)
{
	net *n = c->net;
	unsigned p = n->c->nodes, q = (unsigned)n->c->index;
	align_msg m;
	align_error e = {0, ""};
	int rc = align_msg_decode(f, &m, &e);
	if (rc) {
		net__refuse(c, rc, e.msg);
		return;
	}
	if (net__guard_frame(c, &m))
		return;
	char why[160];
	switch (c->kind) {
	case K_CLIENT:
		/* Only clients that proved the key and said HELLO count. */
		if (m.type == ALIGN_MSG_HELLO && !c->greeted && n->clients >= n->c->max_clients) {
			net__refuse(c, ALIGN_ELIMIT, "too many clients (max-clients)");
			return;
		}
		if (node_client_msg(n->node, c->id, &m) < 0) {
			c->close_after = 1;
			net__reading(c);
			if (c->queued == 0)
				net__close(c, NULL);
		} else if (m.type == ALIGN_MSG_HELLO && !c->greeted) {
			if (net__greeted(c)) {
				net__close(c, "out of memory");
			} else {
				c->counted = 1;
				n->clients++;
			}
		}
		return;
	case K_PENDING:
		if (!node_hello_ok(n->node, -1, &m, why, sizeof why)) {
			net__refuse(c, ALIGN_EAUTH, why);
			return;
		}
		if (n->left && net__link_healthy(n->left)) {
			/* Whoever holds the node key cannot take over a live link:
			 * it goes only once it fails (EOF, or silence). */
			snprintf(why, sizeof why, "node %u already has a live link from node %u "
			         "(%s): a new one is taken once it fails", q, (q + p - 1) % p,
			         n->left->peer);
			net__refuse(c, ALIGN_ESTATE, why);
			return;
		}
		if (n->left) {
			/* The left neighbour came back: whatever it held is gone. */
			n->left->linked = 0;
			net__close(n->left, "silent, replaced by a new connection");
			node_link(n->node, -1, 0);
		}
		c->kind = K_LEFT;
		c->linked = 1;
		n->left = c;
		if (net__greeted(c)) {
			net__close(c, "out of memory");
			return;
		}
		net__send_hello(c);
		node_link(n->node, -1, 1);
		return;
	case K_RIGHT:
		if (!c->linked) {
			if (m.type == ALIGN_MSG_ERROR) {
				log_warnx("right neighbour %s refused us: %s", c->peer, m.u.error.text);
				if (n->backoff < 2000)
					n->backoff *= 2; /* e.g. it still has a live link: wait for it */
				net__close(c, NULL);
			} else if (!node_hello_ok(n->node, +1, &m, why, sizeof why)) {
				net__refuse(c, ALIGN_EAUTH, why);
			} else if (net__greeted(c)) {
				net__close(c, "out of memory");
			} else {
				c->linked = 1;
				n->right = c;
				n->backoff = 100;
				node_link(n->node, +1, 1);
			}
			return;
		}
		break;
	default:
		break;
	}
	if (m.type == ALIGN_MSG_HELLO) {
		net__refuse(c, ALIGN_EPROTO, "HELLO twice");
		return;
	}
	if (m.type == ALIGN_MSG_PING)
		return; /* its bytes already showed the neighbour is alive */
	n->delivering = c;
	node_ring_msg(n->node, c->kind == K_RIGHT ? +1 : -1, &m);
	n->delivering = NULL;
}

/* Inside a big payload, the socket is read straight into the decoder's
 * buffer: no copy out of rbuf.  Not while c is paused, since the bytes
 * would be consumed at once. */
static void alloc_cb(uv_handle_t *h, size_t hint, uv_buf_t *b)
{
	conn *c = h->data;
	net *n = c->net;
	size_t room = 0;
	void *p = c->node_hold || c->out_full || c->stash || c->closing || c->close_after ?
	          NULL : align_wire_space(c->dec, sizeof n->rbuf, &room);
	(void)hint;
	b->base = p ? p : n->rbuf;
	/* At most NET_READ_MAX at a time: the decoder sums what was read while
	 * it is still in cache. */
	b->len = p ? (room < NET_READ_MAX ? room : NET_READ_MAX) : sizeof n->rbuf;
}

/* nread bytes were read into the decoder's own buffer. */
static void read_in_place(conn *c, size_t nread)
{
	align_wire_frame f;
	int rc = align_wire_wrote(c->dec, nread, &f);
	if (rc < 0) {
		net__refuse(c, rc, align_wire_error(c->dec));
		return;
	}
	c->partial = rc == 0;
	if (rc == 1)
		on_frame(c, &f);
}

static void read_cb(uv_stream_t *s, ssize_t nread, const uv_buf_t *b)
{
	conn *c = s->data;
	if (nread < 0) {
		int rc = align_wire_finish(c->dec);
		net__close(c, rc ? align_wire_error(c->dec) : nread == UV_EOF ? "closed" :
		                                                          uv_strerror((int)nread));
		return;
	}
	c->last_rx = uv_now(&c->net->loop);
	if (b->base != c->net->rbuf) {
		read_in_place(c, (size_t)nread);
		return;
	}
	size_t used = net__feed(c, (const unsigned char *)b->base, (size_t)nread);
	if (used < (size_t)nread) { /* the rest waits until it may go on */
		if (!(c->stash = malloc((size_t)nread - used))) {
			net__close(c, "out of memory");
			return;
		}
		memcpy(c->stash, b->base + used, (size_t)nread - used);
		c->stash_len = (size_t)nread - used;
		c->stash_off = 0;
	}
}

/* Bytes up to a pause (or the end); how many were consumed. */
size_t net__feed(conn *c, const unsigned char *p, size_t len)
{
	size_t off = 0;
	while (off < len && !c->closing && !c->close_after) {
		/* Paused: a buffer of small requests must not turn into as many
		 * answers queued at once. */
		if (c->node_hold || c->out_full)
			break;
		size_t used;
		align_wire_frame f;
		int rc = align_wire_feed(c->dec, p + off, len - off, &used, &f);
		off += used;
		if (rc < 0) {
			net__refuse(c, rc, align_wire_error(c->dec));
			return len;
		}
		c->partial = rc == 0;
		if (rc == 1)
			on_frame(c, &f);
	}
	return c->closing || c->close_after ? len : off;
}

void net__read_start(conn *c)
{
	if (uv_read_start((uv_stream_t *)&c->tcp, alloc_cb, read_cb) == 0)
		c->reading = 1;
}
