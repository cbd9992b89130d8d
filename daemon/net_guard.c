/*
 * What keeps alignd standing among bad peers (net_priv.h): the key
 * exchange before anything else is read, small buffers for strangers,
 * per-client output limits, and timeouts for every way a peer can stall --
 * a handshake never finished, half a message, answers never read, and a
 * neighbour gone silent (links carry a PING when idle, so silence means a
 * dead or stopped peer, found within peer-timeout).
 */
#include <netdb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include "net_priv.h"

static void read_toggle(conn *c, int on);

static int may_read(const conn *c)
{
	return c->started && !c->closing && !c->close_after && !c->node_hold && !c->out_full;
}

/* Stashed bytes first, outside any callback of the node's.  A peer paused
 * again keeps the rest; net__reading() calls us back when it may go on. */
static void on_resume(uv_idle_t *h)
{
	net *n = h->data;
	conn *next;
	for (conn *c = n->conns; c; c = next) {
		next = c->next;
		if (!c->stash || !may_read(c))
			continue;
		c->stash_off += net__feed(c, c->stash + c->stash_off, c->stash_len - c->stash_off);
		if (c->stash_off == c->stash_len) {
			free(c->stash);
			c->stash = NULL;
		}
		net__reading(c);
	}
	int more = 0;
	for (conn *c = n->conns; c; c = c->next)
		more |= c->stash && may_read(c);
	if (!more)
		uv_idle_stop(h);
}

void net__reading(conn *c)
{
	int want = may_read(c);
	if (want && c->stash) {
		uv_idle_start(&c->net->resume, on_resume);
		want = 0;
	}
	if (want != c->reading)
		read_toggle(c, want);
}

/* libuv's read callbacks live in net.c; this only flips the switch. */
static void read_toggle(conn *c, int on)
{
	if (on) {
		net__read_start(c);
	} else {
		uv_read_stop((uv_stream_t *)&c->tcp);
		c->reading = 0;
	}
}

static void send_auth(conn *c, unsigned op, const unsigned char *data)
{
	align_msg m = {.type = ALIGN_MSG_AUTH};
	m.u.auth.op = op;
	memcpy(m.u.auth.data, data, ALIGN_AUTH_BYTES);
	net__send(c, &m);
}

void net__guard_open(conn *c)
{
	c->authed = !c->net->keyed;
	if (c->net->keyed) {
		if (align_auth_nonce(c->nonce) != 0) {
			net__close(c, "no randomness for a nonce");
			return;
		}
		send_auth(c, ALIGN_AUTH_CHALLENGE, c->nonce);
	}
}

/* Clients prove the client key, ring peers the node key: a client's key
 * opens no ring link. */
static const align_auth_key *key_of(const conn *c)
{
	return c->kind == K_CLIENT ? &c->net->kclient : &c->net->knode;
}

static int in_handshake(const conn *c, int kind)
{
	return c->kind == kind && !c->greeted && !c->closing && !c->close_after;
}

/* How many of c's port are in their handshake from host (all: NULL), and
 * the oldest of them; c itself not counted. */
static unsigned shaking(const conn *c, const char *host, conn **oldest)
{
	unsigned k = 0;
	*oldest = NULL;
	for (conn *o = c->net->conns; o; o = o->next)
		if (o != c && in_handshake(o, c->kind) && (!host || strcmp(o->host, host) == 0)) {
			k++;
			if (!*oldest || o->born < (*oldest)->born)
				*oldest = o;
		}
	return k;
}

void net__admit(conn *c)
{
	conn *victim = NULL, *o;
	if (shaking(c, c->host, &victim) < NET_HANDSHAKES_HOST) {
		victim = NULL;
		if (shaking(c, NULL, &o) >= NET_HANDSHAKES_PORT) {
			/* The port is full: the address holding the most gives way. */
			unsigned most = 0;
			for (conn *h = c->net->conns; h; h = h->next) {
				conn *first;
				unsigned k = h != c && in_handshake(h, c->kind) ? shaking(c, h->host, &first) : 0;
				if (k > most) {
					most = k;
					victim = first;
				}
			}
		}
	}
	if (!victim)
		return;
	char t[160];
	snprintf(t, sizeof t, "too many connections in their handshake from %s: the oldest "
	         "is dropped", victim->host);
	log_debug("%s %s: %s", c->kind == K_CLIENT ? "client" : "ring peer", victim->peer, t);
	c->net->evicted++;
	net__refuse_quiet(victim, ALIGN_ELIMIT, t);
}

int net__link_healthy(const conn *c)
{
	/* Heartbeats come every peer-timeout/4 (a tick later at worst): a link
	 * silent for twice that is failing. */
	uint64_t pt = 1000ull * c->net->c->peer_timeout, quiet = pt / 2;
	if (quiet < pt / 4 + 2 * NET_TICK_MS)
		quiet = pt / 4 + 2 * NET_TICK_MS;
	return !c->closing && uv_now(&c->net->loop) - c->last_rx <= quiet;
}

static void auth_failed(conn *c, const char *why)
{
	net *n = c->net;
	if (c->kind == K_RIGHT && n->backoff < 2000)
		n->backoff *= 2; /* a neighbour with another key: do not hammer it */
	char t[200];
	snprintf(t, sizeof t, "authentication failed: %s", why);
	net__refuse(c, ALIGN_EAUTH, t);
}

int net__guard_frame(conn *c, const align_msg *m)
{
	net *n = c->net;
	int dialer = c->kind == K_RIGHT;
	if (c->authed) {
		if (m->type == ALIGN_MSG_AUTH) {
			if (n->keyed)
				net__refuse(c, ALIGN_EPROTO, "AUTH twice");
			else
				auth_failed(c, "this node has no key configured");
			return 1;
		}
		return 0;
	}
	if (m->type == ALIGN_MSG_ERROR && dialer) {
		log_warnx("right neighbour %s refused us: %s", c->peer, m->u.error.text);
		if (n->backoff < 2000)
			n->backoff *= 2;
		net__close(c, NULL);
		return 1;
	}
	if (m->type != ALIGN_MSG_AUTH) {
		char t[120];
		snprintf(t, sizeof t, "this ring requires a key (got %s, not AUTH)",
		         align_msg_name(m->type));
		auth_failed(c, t);
		return 1;
	}
	if (m->u.auth.op == ALIGN_AUTH_CHALLENGE) {
		if (c->got_challenge) {
			auth_failed(c, "challenged twice");
			return 1;
		}
		c->got_challenge = 1;
		memcpy(c->peer_nonce, m->u.auth.data, ALIGN_AUTH_BYTES);
		if (dialer) { /* the dialer answers first */
			unsigned char mac[ALIGN_AUTH_BYTES];
			align_auth_response(key_of(c), 0, c->peer_nonce, c->nonce, mac);
			send_auth(c, ALIGN_AUTH_RESPONSE, mac);
		}
		return 1;
	}
	if (!c->got_challenge) {
		auth_failed(c, "a response before the challenge");
		return 1;
	}
	/* The peer answered our nonce: it accepted if we dialled. */
	if (align_auth_check(key_of(c), dialer, c->nonce, c->peer_nonce, m->u.auth.data)) {
		auth_failed(c, dialer ? "the neighbour's key differs from ours" :
		            c->kind == K_CLIENT ? "wrong key" :
		            "wrong key (the ring port takes the nodes' key, not a client's)");
		return 1;
	}
	c->authed = 1;
	if (dialer) {
		net__send_hello(c);
	} else {
		unsigned char mac[ALIGN_AUTH_BYTES];
		align_auth_response(key_of(c), 1, c->peer_nonce, c->nonce, mac);
		send_auth(c, ALIGN_AUTH_RESPONSE, mac);
	}
	return 1;
}

int net__greeted(conn *c)
{
	if (c->greeted)
		return 0;
	align_wire_decoder *d;
	/* Called between messages, so nothing of the old decoder is lost. */
	if (align_wire_decoder_create(&d, c->net->c->max_message))
		return -1;
	align_wire_decoder_destroy(c->dec);
	c->dec = d;
	c->greeted = 1;
	return 0;
}

void net__queued(conn *c, size_t len, int add)
{
	const conf *cf = c->net->c;
	uint64_t now = uv_now(&c->net->loop);
	if (add) {
		if (c->queued == 0)
			c->last_drain = now;
		c->queued += len;
		c->nqueued++;
		c->last_tx = now;
	} else {
		c->queued -= len;
		c->nqueued--;
		c->last_drain = now;
	}
	if (c->kind != K_CLIENT)
		return;
	/* Pause a client that does not take its answers: it cannot ask for
	 * more until they drain, so what it costs us stays bounded. */
	int full = c->queued >= cf->client_queue || c->nqueued >= cf->max_inflight;
	int low = c->queued <= cf->client_queue / 2 && c->nqueued < cf->max_inflight;
	if (full && !c->out_full) {
		c->out_full = 1;
		log_debug("client %s: %zu bytes in %zu answers queued: paused", c->peer, c->queued,
		          c->nqueued);
	} else if (c->out_full && low) {
		c->out_full = 0;
	}
	net__reading(c);
}

static void timed_out(conn *c, const char *what, unsigned s, const char *setting)
{
	char t[200];
	snprintf(t, sizeof t, "%s for %u s (%s)", what, s, setting);
	if (c->kind == K_CLIENT || c->kind == K_PENDING) {
		if (c->greeted) {
			net__refuse(c, ALIGN_ETIMEDOUT, t);
		} else { /* strangers may be many: counted, not logged one by one */
			c->net->expired++;
			net__refuse_quiet(c, ALIGN_ETIMEDOUT, t);
		}
	} else {
		log_warnx("%s %s: %s", c->kind == K_LEFT ? "left link" : "right link", c->peer, t);
		net__close(c, NULL);
	}
}

void net__guard_tick(net *n)
{
	const conf *cf = n->c;
	uint64_t now = uv_now(&n->loop), ct = 1000ull * cf->client_timeout,
	         pt = 1000ull * cf->peer_timeout, ht = 1000ull * cf->handshake_timeout;
	if (n->evicted || n->expired) {
		log_info("dropped %u connections still in their handshake (at most %d per port, "
		         "%d per address) and %u that took over %u s (handshake-timeout)",
		         n->evicted, NET_HANDSHAKES_PORT, NET_HANDSHAKES_HOST, n->expired,
		         cf->handshake_timeout);
		n->evicted = n->expired = 0;
	}
	conn *next;
	for (conn *c = n->conns; c; c = next) {
		next = c->next;
		if (c->closing)
			continue;
		if (c->close_after) {
			/* An ERROR that cannot be delivered does not keep a peer. */
			if (!c->close_at)
				c->close_at = now + 2000;
			else if (now > c->close_at)
				net__close(c, "its last message was not taken in time");
			continue;
		}
		if (c->kind == K_CLIENT || c->kind == K_PENDING) {
			if (!c->greeted && now - c->born > ht)
				timed_out(c, "no handshake", cf->handshake_timeout, "handshake-timeout");
			else if (c->partial && now - c->last_rx > ct)
				timed_out(c, "half a message, then nothing", cf->client_timeout,
				          "client-timeout");
			else if (c->queued && now - c->last_drain > ct)
				timed_out(c, "answers not read", cf->client_timeout, "client-timeout");
			continue;
		}
		if (!c->linked) {
			if (now - c->born > pt)
				timed_out(c, "no handshake", cf->peer_timeout, "peer-timeout");
			continue;
		}
		if (now - c->last_rx > pt) {
			timed_out(c, "neighbour silent", cf->peer_timeout, "peer-timeout");
		} else if (now - c->last_tx >= pt / 4) {
			align_msg ping = {.type = ALIGN_MSG_PING};
			net__send(c, &ping);
		}
	}
}

static int loopback(const struct sockaddr_storage *ss)
{
	if (ss->ss_family == AF_INET)
		return (ntohl(((const struct sockaddr_in *)ss)->sin_addr.s_addr) >> 24) == 127;
	if (ss->ss_family == AF_INET6)
		return IN6_IS_ADDR_LOOPBACK(&((const struct sockaddr_in6 *)ss)->sin6_addr);
	return 0;
}

void net_check_exposure(const conf *c, const align_auth_key *key, int say)
{
	if (key) {
		if (say)
			log_info("ring peers must prove the node key and clients the client key, "
			         "both from %s", c->key_file);
		return;
	}
	struct sockaddr_storage ss;
	const conf_addr *bad = NULL;
	if (conf_resolve(&c->listen, &ss) || !loopback(&ss))
		bad = &c->listen;
	for (unsigned i = 0; !bad && i < c->nodes; i++)
		if (conf_resolve(&c->node[i], &ss) || !loopback(&ss))
			bad = &c->node[i];
	if (bad) {
		char at[1100] = "";
		if (c->path)
			snprintf(at, sizeof at, bad->line ? "%s:%u: " : "%s: ", c->path, bad->line);
		fatalx("%s%s is not a loopback address, and no 'key' is configured: without a "
		       "cluster key alignd serves this machine only (see alignd.conf(5))", at,
		       bad->text);
	}
	if (say)
		log_info("no key configured: unauthenticated, on the loopback interface only");
}
