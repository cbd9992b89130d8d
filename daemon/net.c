/*
 * The libuv transport under the node (net.h): a client listener, a ring
 * listener for the left neighbour, a connection to the right neighbour that
 * is retried with backoff until it stays up, and the node_io the node sends
 * through.  Peers prove their role's key (net_guard.c) and ring peers who
 * they are with HELLO (index and ring id) before the node hears anything
 * from them.
 *
 * Link and client losses reach the node from the close callback, never from
 * inside a send: the node may be in the middle of changing its state when a
 * write fails, and must not be re-entered then.
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#ifdef __GLIBC__ /* defined by the headers above */
#include <malloc.h>
#endif
#include "net_priv.h"
#include "notify.h"
#include "store.h"

typedef struct wreq {
	uv_write_t req;
	conn *c;
	unsigned char *buf;
	size_t len;
} wreq;

static void connect_right(net *n);

static void on_retry(uv_timer_t *t)
{
	connect_right(t->data);
}

static const char *kind_name(const conn *c)
{
	static const char *const k[] = {"client", "ring peer", "left link", "right link"};
	return k[c->kind];
}

/* glibc keeps freed memory, and once a big block was freed it serves the
 * next big ones from the heap too (fast for the rounds of one operation),
 * so without this a node would stay resident with its last operation's
 * buffers. */
static void io_trim(void *ctx)
{
	(void)ctx;
#ifdef __GLIBC__
	malloc_trim(0);
#endif
}

static void close_cb(uv_handle_t *h)
{
	conn *c = h->data;
	net *n = c->net;
	for (conn **p = &n->conns; *p; p = &(*p)->next)
		if (*p == c) {
			*p = c->next;
			break;
		}
	if (c->kind == K_CLIENT) {
		n->clients -= c->counted;
		if (!n->stopping)
			node_client_gone(n->node, c->id);
	} else if (c->linked && !n->stopping) {
		node_link(n->node, c->kind == K_RIGHT ? +1 : -1, 0);
	}
	if (c->kind == K_RIGHT && !n->stopping)
		uv_timer_start(&n->retry, on_retry, n->backoff, 0);
	align_wire_decoder_destroy(c->dec);
	free(c->stash);
	free(c);
	if (!n->stopping)
		io_trim(n); /* a client's session and buffers went */
}

void net__close(conn *c, const char *why)
{
	if (c->closing)
		return;
	c->closing = 1;
	net *n = c->net;
	if (why && c->kind != K_RIGHT)
		log_info("%s %s: %s", kind_name(c), c->peer, why);
	else if (why)
		log_debug("%s %s: %s", kind_name(c), c->peer, why);
	if (n->left == c)
		n->left = NULL;
	if (n->right == c)
		n->right = NULL;
	uv_close((uv_handle_t *)&c->tcp, close_cb);
}

static void write_cb(uv_write_t *req, int status)
{
	wreq *w = (wreq *)req;
	conn *c = w->c;
	net *n = c->net;
	size_t before = c->queued;
	net__queued(c, w->len, 0);
	free(w->buf);
	free(w);
	if (status < 0) {
		net__close(c, uv_strerror(status));
		return;
	}
	if (c == n->right && before >= NODE_LOW_WATER && c->queued < NODE_LOW_WATER)
		node_drain(n->node, +1);
	if (c->close_after && c->queued == 0)
		net__close(c, NULL);
}

int net__write(conn *c, unsigned char *buf, size_t len)
{
	wreq *w = c && !c->closing ? malloc(sizeof *w) : NULL;
	if (!w) {
		free(buf);
		return -1;
	}
	w->c = c;
	w->buf = buf;
	w->len = len;
	uv_buf_t b = uv_buf_init((char *)buf, (unsigned)len);
	int rc = uv_write(&w->req, (uv_stream_t *)&c->tcp, &b, 1, write_cb);
	if (rc == 0)
		net__queued(c, len, 1);
	if (rc) {
		free(buf);
		free(w);
		net__close(c, uv_strerror(rc));
		return -1;
	}
	return 0;
}

void net__send(conn *c, const align_msg *m)
{
	unsigned char *buf;
	size_t len;
	if (align_msg_encode(m, 0, &buf, &len) == 0)
		net__write(c, buf, len);
}

void net__refuse(conn *c, int code, const char *text)
{
	log_info("%s %s: %s", kind_name(c), c->peer, text);
	net__refuse_quiet(c, code, text);
}

void net__refuse_quiet(conn *c, int code, const char *text)
{
	align_msg e = {.type = ALIGN_MSG_ERROR};
	e.u.error.code = code < 0 ? code : ALIGN_EPROTO;
	e.u.error.node = (uint32_t)c->net->c->index;
	e.u.error.origin = ALIGN_WIRE_NONE;
	snprintf(e.u.error.text, sizeof e.u.error.text, "%s", text);
	c->close_after = 1;
	net__reading(c);
	net__send(c, &e);
	if (c->queued == 0)
		net__close(c, NULL);
}

void net__send_hello(conn *c)
{
	align_msg h;
	node_hello(c->net->node, &h);
	net__send(c, &h);
}

static conn *conn_new(net *n, int kind)
{
	conn *c = calloc(1, sizeof *c);
	if (!c)
		return NULL;
	if (align_wire_decoder_create(&c->dec, NET_HANDSHAKE_MAX) ||
	    uv_tcp_init(&n->loop, &c->tcp)) {
		align_wire_decoder_destroy(c->dec);
		free(c);
		return NULL;
	}
	c->net = n;
	c->kind = kind;
	c->tcp.data = c;
	c->born = c->last_rx = c->last_tx = uv_now(&n->loop);
	c->next = n->conns;
	n->conns = c;
	return c;
}

static void start_reading(conn *c)
{
	uv_tcp_nodelay(&c->tcp, 1);
	uv_tcp_keepalive(&c->tcp, 1, 10);
	struct sockaddr_storage ss;
	int len = sizeof ss;
	snprintf(c->host, sizeof c->host, "?");
	if (uv_tcp_getpeername(&c->tcp, (struct sockaddr *)&ss, &len) == 0) {
		if (ss.ss_family == AF_INET6)
			uv_ip6_name((struct sockaddr_in6 *)&ss, c->host, sizeof c->host);
		else
			uv_ip4_name((struct sockaddr_in *)&ss, c->host, sizeof c->host);
		snprintf(c->peer, sizeof c->peer, "%s:%u", c->host,
		         ntohs(((struct sockaddr_in *)&ss)->sin_port));
	}
	c->started = 1;
	net__reading(c);
	net__guard_open(c);
}

static void on_connection(uv_stream_t *srv, int status, int kind)
{
	net *n = srv->data;
	if (status < 0)
		return;
	conn *c = conn_new(n, kind);
	if (!c)
		return;
	if (uv_accept(srv, (uv_stream_t *)&c->tcp)) {
		net__close(c, NULL);
		return;
	}
	if (kind == K_CLIENT) {
		c->id = ++n->next_id;
		node_client_open(n->node, c->id);
	}
	/* It counts against max-clients only once it proved the key and said
	 * HELLO; until then it is one of the port's few handshakes. */
	start_reading(c);
	net__admit(c);
}

static void on_client(uv_stream_t *srv, int status)
{
	on_connection(srv, status, K_CLIENT);
}

static void on_ring(uv_stream_t *srv, int status)
{
	on_connection(srv, status, K_PENDING);
}

static void connect_cb(uv_connect_t *req, int status)
{
	conn *c = req->data;
	net *n = c->net;
	free(req);
	if (status < 0 || c->closing) {
		if (n->backoff < 2000)
			n->backoff *= 2;
		net__close(c, uv_strerror(status));
		return;
	}
	start_reading(c);
	if (c->authed) /* keyed links say HELLO once the key checked out */
		net__send_hello(c);
}

static void connect_right(net *n)
{
	if (n->stopping || n->right)
		return;
	conn *c = conn_new(n, K_RIGHT);
	uv_connect_t *req = c ? malloc(sizeof *req) : NULL;
	if (!req) {
		if (c)
			net__close(c, NULL);
		return;
	}
	snprintf(c->peer, sizeof c->peer, "%.63s",
	         n->c->node[((unsigned)n->c->index + 1) % n->c->nodes].text);
	req->data = c;
	if (uv_tcp_connect(req, &c->tcp, (struct sockaddr *)&n->right_addr, connect_cb)) {
		free(req);
		net__close(c, "cannot connect");
	}
}

/* ------------------------------------------------------------------------
 * node_io
 */
static conn *find_client(net *n, node_client id)
{
	for (conn *c = n->conns; c; c = c->next)
		if (c->kind == K_CLIENT && c->id == id)
			return c;
	return NULL;
}

static int io_ring_send(void *ctx, int dir, unsigned char *buf, size_t len)
{
	net *n = ctx;
	return net__write(dir > 0 ? n->right : n->left, buf, len);
}

static int io_client_send(void *ctx, node_client id, unsigned char *buf, size_t len)
{
	return net__write(find_client(ctx, id), buf, len);
}

static void io_client_close(void *ctx, node_client id)
{
	conn *c = find_client(ctx, id);
	if (c && !c->closing) {
		c->close_after = 1;
		if (c->queued == 0)
			net__close(c, NULL);
	}
}

static size_t io_backlog(void *ctx, int dir)
{
	net *n = ctx;
	conn *c = dir > 0 ? n->right : n->left;
	return c ? c->queued : 0;
}

static void io_hold(void *ctx, node_client id, int on)
{
	net *n = ctx;
	conn *c = id ? find_client(n, id) : n->left;
	if (!c || c->closing)
		return;
	c->node_hold = on;
	net__reading(c);
}

static uint64_t io_now_us(void *ctx)
{
	(void)ctx;
	return uv_hrtime() / 1000u;
}

static int io_random(void *ctx, void *buf, size_t len)
{
	unsigned char r[ALIGN_AUTH_BYTES];
	(void)ctx;
	for (size_t off = 0; off < len; off += sizeof r) {
		if (align_auth_nonce(r))
			return -1;
		memcpy((unsigned char *)buf + off, r, len - off < sizeof r ? len - off : sizeof r);
	}
	return 0;
}

static void io_log(void *ctx, int level, const char *text)
{
	(void)ctx;
	if (level == NODE_LOG_WARN)
		log_warnx("%s", text);
	else if (level == NODE_LOG_INFO)
		log_info("%s", text);
	else
		log_debug("%s", text);
}

static const char *io_peer_name(void *ctx, unsigned q)
{
	const conf *c = ((net *)ctx)->c;
	return q < c->nodes ? c->node[q].text : NULL;
}

static void *io_take(void *ctx)
{
	net *n = ctx;
	return n->delivering ? align_wire_take(n->delivering->dec) : NULL;
}

/* ------------------------------------------------------------------------
 * Start, signals, stop
 */
static void stop(net *n)
{
	if (n->stopping)
		return;
	n->stopping = 1;
	for (conn *c = n->conns; c; c = c->next)
		net__close(c, NULL);
	uv_close((uv_handle_t *)&n->client_srv, NULL);
	uv_close((uv_handle_t *)&n->ring_srv, NULL);
	uv_close((uv_handle_t *)&n->tick, NULL);
	uv_close((uv_handle_t *)&n->retry, NULL);
	uv_close((uv_handle_t *)&n->resume, NULL);
	for (int i = 0; i < 3; i++)
		uv_close((uv_handle_t *)&n->sig[i], NULL);
}

static void on_signal(uv_signal_t *s, int signum)
{
	net *n = s->data;
	if (signum == SIGHUP) {
		if (log_reopen())
			log_warn("cannot reopen the log file");
		log_info("SIGHUP: log reopened");
		return;
	}
	log_info("%s: shutting down", signum == SIGTERM ? "SIGTERM" : "SIGINT");
	notify("STOPPING=1");
	stop(n);
}

static void on_tick(uv_timer_t *t)
{
	net *n = t->data;
	net__guard_tick(n);
	node_tick(n->node);
}

static unsigned bind_listen(net *n, uv_tcp_t *srv, const conf_addr *a, uv_connection_cb cb)
{
	struct sockaddr_storage ss;
	if (conf_resolve(a, &ss))
		fatalx("cannot resolve %s", a->text);
	uv_tcp_init(&n->loop, srv);
	srv->data = n;
	int rc = uv_tcp_bind(srv, (struct sockaddr *)&ss, 0);
	if (rc == 0)
		rc = uv_listen((uv_stream_t *)srv, 128, cb);
	if (rc)
		fatalx("cannot listen on %s: %s", a->text, uv_strerror(rc));
	int len = sizeof ss;
	uv_tcp_getsockname(srv, (struct sockaddr *)&ss, &len);
	return ntohs(((struct sockaddr_in *)&ss)->sin_port);
}

/* The bound ports, for whoever started us with port 0 (tests, scripts). */
static void write_ports(const conf *c, unsigned cport, unsigned rport)
{
	char path[1100], tmp[1110];
	if (!c->data_dir[0])
		return;
	snprintf(path, sizeof path, "%s/alignd.ports", c->data_dir);
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	FILE *f = fopen(tmp, "w");
	int ok = f && fprintf(f, "client %u\nring %u\npid %ld\n", cport, rport, (long)getpid()) > 0;
	ok = f && fclose(f) == 0 && ok && rename(tmp, path) == 0;
	if (ok)
		return;
	/* One left from before would name a process that is gone (a full
	 * disk, say): none is better than a wrong one. */
	log_warn("cannot write %s (any earlier one removed)", path);
	unlink(tmp);
	unlink(path);
}

int net_run(const conf *c, const align_auth_key *key, void (*ready)(const char *status))
{
	net *n = calloc(1, sizeof *n);
	if (!n)
		fatalx("out of memory");
	n->c = c;
	align_error e = {0, ""};
	if (key && (align_auth_key_for(&n->knode, key, ALIGN_KEY_NODE, &e) ||
	            align_auth_key_for(&n->kclient, key, ALIGN_KEY_CLIENT, &e)))
		fatalx("%s: %s", c->key_file, e.msg);
	n->keyed = key != NULL;
	n->backoff = 100;
	if (uv_loop_init(&n->loop))
		fatalx("cannot create the event loop");
	unsigned q = (unsigned)c->index;
	char name[ALIGN_WIRE_NAME_MAX + 1];
	snprintf(name, sizeof name, "alignd %s", align_version());
	node_params pr = {.index = q, .nodes = c->nodes, .ring_id = c->ring_id,
	                  .timeout = c->timeout, .max_message = c->max_message,
	                  .max_volume = c->max_volume, .max_frame_pixels = c->max_frame_pixels,
	                  .compress_min = c->compress_min, .name = name};
	node_io io = {.ctx = n, .ring_send = io_ring_send, .client_send = io_client_send,
	              .client_close = io_client_close, .ring_backlog = io_backlog,
	              .hold = io_hold, .now_us = io_now_us, .random = io_random, .log = io_log,
	              .peer_name = io_peer_name, .take = io_take, .trim = io_trim};
	store st;
	node_store ns;
	int kept = store_init(&st, &ns, c->data_dir, q, c->nodes, c->ring_id);
	if (node_create(&n->node, &pr, &io, kept ? &ns : NULL))
		fatalx("cannot create the node");
	node_restore(n->node);
	net_check_exposure(c, key, 1);
	unsigned cport = bind_listen(n, &n->client_srv, &c->listen, on_client);
	unsigned rport = bind_listen(n, &n->ring_srv, &c->node[q], on_ring);
	if (c->nodes > 1 && conf_resolve(&c->node[(q + 1) % c->nodes], &n->right_addr))
		fatalx("cannot resolve %s", c->node[(q + 1) % c->nodes].text);
	int sigs[3] = {SIGTERM, SIGINT, SIGHUP};
	for (int i = 0; i < 3; i++) {
		uv_signal_init(&n->loop, &n->sig[i]);
		n->sig[i].data = n;
		uv_signal_start(&n->sig[i], on_signal, sigs[i]);
	}
	uv_timer_init(&n->loop, &n->tick);
	uv_timer_init(&n->loop, &n->retry);
	uv_idle_init(&n->loop, &n->resume);
	n->tick.data = n->retry.data = n->resume.data = n;
	uv_timer_start(&n->tick, on_tick, NET_TICK_MS, NET_TICK_MS);
	write_ports(c, cport, rport);
	log_info("node %u of %u: clients on port %u, ring on port %u", q, c->nodes, cport, rport);
	char status[120];
	snprintf(status, sizeof status, "node %u of %u: clients on port %u, ring on port %u", q,
	         c->nodes, cport, rport);
	ready(status);
	connect_right(n);
	uv_run(&n->loop, UV_RUN_DEFAULT);
	node_destroy(n->node);
	int rc = uv_loop_close(&n->loop);
	if (rc)
		log_warnx("event loop closed with handles open: %s", uv_strerror(rc));
	free(n);
	log_info("stopped");
	return 0;
}
