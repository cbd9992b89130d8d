/*
 * The ring client (ringclient.h): plain blocking sockets with poll() for
 * timeouts -- a command-line client needs nothing more.
 */
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <unistd.h>
#include "cli.h"
#include "ringclient.h"

int ring_load(const char *path, ring_list *r, char *err, size_t len)
{
	const char *kind = cli_not_regular(path);
	if (kind) {
		snprintf(err, len, "%s is %s, not a regular file", path, kind);
		return -1;
	}
	FILE *f = fopen(path, "r");
	if (!f) {
		snprintf(err, len, "%s: %s", path, strerror(errno));
		return -1;
	}
	char line[1100];
	r->n = 0;
	r->key[0] = '\0';
	for (unsigned no = 1; fgets(line, sizeof line, f); no++) {
		char *h = strchr(line, '#');
		if (h)
			*h = '\0';
		char *a = strtok(line, " \t\r\n");
		if (!a)
			continue;
		if (strcmp(a, "key") == 0) {
			char *k = strtok(NULL, " \t\r\n");
			const char *slash = strrchr(path, '/');
			int dirlen = k && k[0] != '/' && slash ? (int)(slash - path + 1) : 0;
			if (!k || strtok(NULL, " \t\r\n") ||
			    snprintf(r->key, sizeof r->key, "%.*s%s", dirlen, path, k) >= (int)sizeof r->key) {
				snprintf(err, len, "%s:%u: want 'key FILE'", path, no);
				fclose(f);
				return -1;
			}
			continue;
		}
		char host[sizeof r->addr[0]];
		unsigned port;
		if (strtok(NULL, " \t\r\n") || strlen(a) >= sizeof r->addr[0] ||
		    align__parse_hostport(a, host, sizeof host, &port, 0) || r->n == RING_MAX_NODES) {
			snprintf(err, len, "%s:%u: want one host:port per line ([addr]:port for IPv6)",
			         path, no);
			fclose(f);
			return -1;
		}
		strcpy(r->addr[r->n++], a);
	}
	fclose(f);
	if (r->n == 0) {
		snprintf(err, len, "%s: no nodes", path);
		return -1;
	}
	return 0;
}

static int wait_fd(int fd, short ev, int timeout_ms)
{
	struct pollfd p = {fd, ev, 0};
	for (;;) {
		int rc = poll(&p, 1, timeout_ms);
		if (rc < 0 && errno == EINTR)
			continue;
		return rc; /* 0: timed out */
	}
}

static int dial(const char *addr, int timeout_ms, char *err, size_t len)
{
	char host[272], port[8];
	unsigned p;
	struct addrinfo hints, *res;
	memset(&hints, 0, sizeof hints);
	hints.ai_socktype = SOCK_STREAM;
	if (align__parse_hostport(addr, host, sizeof host, &p, 0)) {
		snprintf(err, len, "'%s' is no host:port", addr);
		return -1;
	}
	snprintf(port, sizeof port, "%u", p);
	if (getaddrinfo(host, port, &hints, &res) != 0) {
		snprintf(err, len, "cannot resolve %s", addr);
		return -1;
	}
	int fd = socket(res->ai_family, SOCK_STREAM, 0);
	if (fd < 0) {
		freeaddrinfo(res);
		snprintf(err, len, "socket: %s", strerror(errno));
		return -1;
	}
	fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
	int rc = connect(fd, res->ai_addr, res->ai_addrlen);
	freeaddrinfo(res);
	if (rc && errno == EINPROGRESS) {
		int e = 0;
		socklen_t el = sizeof e;
		if (wait_fd(fd, POLLOUT, timeout_ms) <= 0)
			e = ETIMEDOUT;
		else
			getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &el);
		errno = e;
		rc = e ? -1 : 0;
	}
	if (rc) {
		snprintf(err, len, "cannot connect to %s: %s", addr, strerror(errno));
		close(fd);
		return -1;
	}
	int one = 1;
	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
	return fd;
}

static int fail(ringclient *c, const char *what)
{
	snprintf(c->err, sizeof c->err, "node %u (%s): %s", c->node, c->addr, what);
	return -1;
}

int rc_send(ringclient *c, align_msg *m)
{
	unsigned char *buf;
	size_t len;
	m->id = ++c->next_id;
	int rc = align_msg_encode(m, c->zmin, &buf, &len);
	if (rc)
		return fail(c, align_strerror(rc));
	c->last_len = len;
	for (size_t off = 0; off < len;) {
		ssize_t n = send(c->fd, buf + off, len - off, MSG_NOSIGNAL);
		if (n > 0) {
			off += (size_t)n;
			continue;
		}
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
			/* The ring is slower than us: wait, but not forever. */
			if (rc_pending(c) || wait_fd(c->fd, POLLOUT, c->timeout_ms) > 0)
				continue;
			free(buf);
			return fail(c, "timed out sending");
		}
		free(buf);
		return fail(c, "connection lost while sending");
	}
	free(buf);
	return 0;
}

int rc_recv(ringclient *c, align_msg *m, int timeout_ms)
{
	if (timeout_ms < 0)
		timeout_ms = c->timeout_ms;
	for (;;) {
		if (c->off < c->have) {
			size_t used;
			align_wire_frame f;
			int rc = align_wire_feed(c->dec, c->buf + c->off, c->have - c->off, &used, &f);
			c->off += used;
			if (rc < 0)
				return fail(c, align_wire_error(c->dec));
			if (rc == 1) {
				align_error e = {0, ""};
				if ((rc = align_msg_decode(&f, m, &e)) != 0)
					return fail(c, e.msg);
				return 0;
			}
			continue;
		}
		int w = wait_fd(c->fd, POLLIN, timeout_ms);
		if (w == 0)
			return fail(c, "no answer in time");
		ssize_t n = recv(c->fd, c->buf, sizeof c->buf, 0);
		if (n < 0 && (errno == EINTR || errno == EAGAIN))
			continue;
		if (n <= 0)
			return fail(c, "connection closed by the node");
		c->have = (size_t)n;
		c->off = 0;
	}
}

int rc_pending(ringclient *c)
{
	return c->off < c->have || wait_fd(c->fd, POLLIN, 0) > 0;
}

int rc_expect_report(ringclient *c, uint32_t id, unsigned op, align_msg *m, int timeout_ms)
{
	if (rc_recv(c, m, timeout_ms))
		return -1;
	if (m->type == ALIGN_MSG_ERROR) {
		snprintf(c->err, sizeof c->err, "%s (%s)", m->u.error.text,
		         align_err_name(m->u.error.code));
		return -2;
	}
	if (m->type != ALIGN_MSG_REPORT || m->u.report.op != op || m->id != id)
		return fail(c, "unexpected answer");
	/* Records come one per node of this ring, in node order, or none (a
	 * submit's lock); a status or an alignment always has them. */
	uint32_t n = m->u.report.count;
	if ((n == 0 && (op == ALIGN_OP_STATUS || op == ALIGN_OP_ALIGN)) || (n && n != c->nodes)) {
		char what[128];
		snprintf(what, sizeof what, "answered with %u node records, for a ring of %u nodes", n,
		         c->nodes);
		return fail(c, what);
	}
	for (uint32_t j = 0; j < n; j++) {
		align_node_report r;
		align_wire_record_get(m->u.report.records + (size_t)j * ALIGN_WIRE_RECORD, &r);
		if (r.index != j || r.nodes != c->nodes) {
			char what[128];
			snprintf(what, sizeof what, "its record %u is of node %u of %u, for a ring of %u "
			         "nodes", j, r.index, r.nodes, c->nodes);
			return fail(c, what);
		}
	}
	return 0;
}

/* The key exchange of align/wire.h, as the dialling side. */
static int authenticate(ringclient *c, const align_auth_key *key)
{
	align_msg m = {.type = ALIGN_MSG_AUTH}, in;
	unsigned char nonce[ALIGN_AUTH_BYTES];
	if (align_auth_nonce(nonce) != 0)
		return fail(c, "authentication failed: no randomness for a nonce");
	m.u.auth.op = ALIGN_AUTH_CHALLENGE;
	memcpy(m.u.auth.data, nonce, sizeof nonce);
	if (rc_send(c, &m) || rc_recv(c, &in, -1))
		return -1;
	if (in.type == ALIGN_MSG_ERROR)
		return fail(c, in.u.error.text);
	if (in.type != ALIGN_MSG_AUTH || in.u.auth.op != ALIGN_AUTH_CHALLENGE)
		return fail(c, "authentication failed: the node did not challenge us");
	unsigned char theirs[ALIGN_AUTH_BYTES];
	memcpy(theirs, in.u.auth.data, sizeof theirs);
	m.u.auth.op = ALIGN_AUTH_RESPONSE;
	align_auth_response(key, 0, theirs, nonce, m.u.auth.data);
	if (rc_send(c, &m) || rc_recv(c, &in, -1))
		return -1;
	if (in.type == ALIGN_MSG_ERROR)
		return fail(c, in.u.error.text);
	if (in.type != ALIGN_MSG_AUTH || in.u.auth.op != ALIGN_AUTH_RESPONSE ||
	    align_auth_check(key, 1, nonce, theirs, in.u.auth.data))
		return fail(c, "authentication failed: the node does not know our key");
	return 0;
}

int rc_connect(ringclient *c, const char *addr, const align_auth_key *key, unsigned node,
               int timeout_ms)
{
	memset(c, 0, sizeof *c);
	c->fd = -1;
	c->zmin = ALIGN_WIRE_ZMIN;
	c->timeout_ms = timeout_ms;
	c->node = node;
	snprintf(c->addr, sizeof c->addr, "%s", addr);
	if (align_wire_decoder_create(&c->dec, ALIGN_WIRE_MAX) != 0) {
		snprintf(c->err, sizeof c->err, "out of memory");
		return -1;
	}
	if ((c->fd = dial(addr, timeout_ms, c->err, sizeof c->err)) < 0)
		return -1;
	return key ? authenticate(c, key) : 0;
}

/* What a client proves: the client key of the ring file's key (a cluster
 * key or a client key file); 0, 1 without a key, or -1 with err set. */
static int client_key(const ring_list *r, align_auth_key *key, char *err, size_t len)
{
	if (!r->key[0])
		return 1;
	align_auth_key file;
	align_error e = {0, ""};
	int rc = align_auth_key_load(&file, r->key, &e);
	if (rc == 0)
		rc = align_auth_key_for(key, &file, ALIGN_KEY_CLIENT, &e);
	memset(&file, 0, sizeof file);
	if (rc)
		snprintf(err, len, "%s", e.msg);
	return rc ? -1 : 0;
}

static int open_hello(ringclient *c, const ring_list *r, int which, int timeout_ms)
{
	memset(c, 0, sizeof *c);
	c->fd = -1;
	if (which >= (int)r->n) {
		snprintf(c->err, sizeof c->err, "node %d: the ring file lists %u nodes", which, r->n);
		return -1;
	}
	align_auth_key key;
	int keyed = client_key(r, &key, c->err, sizeof c->err);
	if (keyed < 0)
		return -1;
	int rc = -1;
	/* The first node that answers, unless told which. */
	for (unsigned i = which < 0 ? 0 : (unsigned)which; i < r->n; i++) {
		rc = rc_connect(c, r->addr[i], keyed == 0 ? &key : NULL, i, timeout_ms);
		if (rc == 0 || c->fd >= 0 || which >= 0 || i + 1 == r->n)
			break;
		align_wire_decoder_destroy(c->dec);
	}
	memset(&key, 0, sizeof key);
	if (rc)
		return -1;
	align_msg h = {.type = ALIGN_MSG_HELLO};
	h.u.hello.role = ALIGN_ROLE_CLIENT;
	snprintf(h.u.hello.name, sizeof h.u.hello.name, "alignctl %s", align_version());
	align_msg m;
	if (rc_send(c, &h) || rc_recv(c, &m, -1))
		return -1;
	if (m.type == ALIGN_MSG_ERROR) {
		snprintf(c->err, sizeof c->err, "node %u (%s): %s", c->node, c->addr, m.u.error.text);
		return -1;
	}
	if (m.type == ALIGN_MSG_AUTH)
		return fail(c, "authentication failed: the ring requires a key (its client "
		               "key: --key FILE, or a 'key FILE' line in the ring file)");
	if (m.type != ALIGN_MSG_HELLO || m.u.hello.role != ALIGN_ROLE_NODE)
		return fail(c, "did not answer HELLO");
	if (m.u.hello.nodes != r->n || m.u.hello.index != c->node) {
		char t[160];
		snprintf(t, sizeof t, "says it is node %u of %u, the ring file says %u of %u",
		         m.u.hello.index, m.u.hello.nodes, c->node, r->n);
		return fail(c, t);
	}
	c->nodes = m.u.hello.nodes;
	c->ring = m.u.hello.ring;
	return 0;
}

int rc_open(ringclient *c, const ring_list *r, int which, int timeout_ms)
{
	int rc = open_hello(c, r, which, timeout_ms);
	if (rc) { /* c->err says why; nothing stays open */
		if (c->fd >= 0)
			close(c->fd);
		c->fd = -1;
		align_wire_decoder_destroy(c->dec);
		c->dec = NULL;
	}
	return rc;
}

void rc_close(ringclient *c)
{
	if (c->fd >= 0) {
		align_msg b = {.type = ALIGN_MSG_BYE};
		rc_send(c, &b);
		close(c->fd);
	}
	c->fd = -1;
	align_wire_decoder_destroy(c->dec);
	c->dec = NULL;
}

int ring_connect(const char *ring, const char *key, int node, size_t timeout_s,
                 ringclient *c)
{
	ring_list *r = malloc(sizeof *r);
	char err[600];
	if (!r)
		return cli_error("out of memory");
	int rc = ring_load(ring, r, err, sizeof err);
	if (rc == 0 && key)
		snprintf(r->key, sizeof r->key, "%s", key);
	if (rc)
		cli_error("%s", err);
	else if ((rc = rc_open(c, r, node, (int)timeout_s * 1000)) != 0)
		cli_error("%s", c->err);
	free(r);
	return rc ? CLI_FAIL : 0;
}
