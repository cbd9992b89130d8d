/* Internals of the libuv transport shared by net.c and net_guard.c. */
#ifndef ALIGND_NET_PRIV_H
#define ALIGND_NET_PRIV_H

#include <uv.h>
#include "log.h"
#include "net.h"
#include "node.h"

enum { K_CLIENT, K_PENDING, K_LEFT, K_RIGHT };
/* Connections still in their handshake (the key, then HELLO): at most this
 * many per listening port, and per source address on it.  A newcomer past
 * either limit evicts the oldest of its own address, or of the address
 * holding the most, so strangers cannot lock out a peer or client that
 * proves the key within handshake-timeout. */
#define NET_HANDSHAKES_PORT 32
#define NET_HANDSHAKES_HOST 8
/* The largest payload taken from a peer before its HELLO was accepted: an
 * AUTH or a HELLO fits, a stranger's garbage cannot make us buffer more. */
#define NET_HANDSHAKE_MAX 256
#define NET_TICK_MS 500
#define NET_READ_MAX ((size_t)256 << 10)

typedef struct conn {
	uv_tcp_t tcp;
	struct net *net;
	struct conn *next;
	int kind, closing, linked, close_after, reading;
	int started;        /* uv_read_start may be called */
	int node_hold;      /* the node paused reading (its backpressure) */
	int out_full;       /* paused: too much output queued for it */
	int greeted;        /* its HELLO was accepted: full-size messages */
	int counted;        /* a client counted against max-clients */
	int authed;         /* passed the key check (or no key is configured) */
	int got_challenge;  /* the peer's nonce is in */
	int partial;        /* the decoder is inside a message */
	node_client id;
	align_wire_decoder *dec;
	unsigned char *stash;   /* bytes read but not fed while it was paused */
	size_t stash_len, stash_off;
	size_t queued, nqueued; /* bytes and messages not yet written */
	uint64_t born, last_rx, last_tx, last_drain, close_at;
	unsigned char nonce[ALIGN_AUTH_BYTES], peer_nonce[ALIGN_AUTH_BYTES];
	char peer[64];
	char host[48];      /* the peer's address, without the port */
} conn;

typedef struct net {
	uv_loop_t loop;
	const conf *c;
	int keyed;                 /* 0: no authentication (loopback only) */
	align_auth_key knode, kclient; /* what ring links and clients prove */
	node *node;
	uv_tcp_t client_srv, ring_srv;
	uv_signal_t sig[3];
	uv_timer_t tick, retry;
	uv_idle_t resume;          /* feeds stashed bytes once a peer may go on */
	struct sockaddr_storage right_addr;
	conn *conns, *left, *right;
	conn *delivering;          /* whose message the node is handling */
	unsigned backoff, clients;  /* clients: greeted, against max-clients */
	unsigned evicted, expired;  /* handshakes dropped since the last tick */
	node_client next_id;
	int stopping;
	char rbuf[64 * 1024];
} net;

/* net.c */
int net__write(conn *c, unsigned char *buf, size_t len);
void net__send(conn *c, const align_msg *m);
void net__close(conn *c, const char *why);
/* Tell the peer what was wrong, then hang up once that is written; quiet:
 * without a line in the log (for strangers, who may be many). */
void net__refuse(conn *c, int code, const char *text);
void net__refuse_quiet(conn *c, int code, const char *text);
void net__send_hello(conn *c);

/* net_read.c */
void net__read_start(conn *c);
/* Feed bytes read from c to its decoder and on, until c is paused; returns
 * how many were consumed (the rest waits in its stash). */
size_t net__feed(conn *c, const unsigned char *p, size_t len);

/* net_guard.c: authentication, limits, timeouts, heartbeats. */
/* Read from c exactly when nobody holds it. */
void net__reading(conn *c);
/* A new connection: handshake-sized decoder, and our challenge if keyed. */
void net__guard_open(conn *c);
/* An accepted connection joins those in their handshake on its port:
 * make room by the limits above. */
void net__admit(conn *c);
/* Is link c alive by its heartbeats, so that no newcomer may replace it? */
int net__link_healthy(const conn *c);
/* An AUTH, or anything before authentication: 1 when the message was the
 * handshake's business (handled), 0 to go on with it. */
int net__guard_frame(conn *c, const align_msg *m);
/* The peer's HELLO was accepted: from now on messages up to max-message. */
int net__greeted(conn *c);
/* Output accounting for per-client limits. */
void net__queued(conn *c, size_t len, int add);
/* Every NET_TICK_MS: heartbeats and every timeout. */
void net__guard_tick(net *n);

#endif
