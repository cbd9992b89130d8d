/*
 * probe: send a node a deliberately broken conversation and say how it
 * answered.  The test rig's fault injector (built by make test, never
 * installed): a healthy node refuses each case and keeps serving.
 */
#include <errno.h>
#include <netdb.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "ringclient.h"

static const char *const cases[] = {"magic", "version", "length", "checksum", "truncated",
                                    "garbage", "type", "nohello", "midstream", "half",
                                    "noread", "flood", "many", "idle", "slow", "ringhello",
                                    "bigsubmit", "slowsubmit", NULL};

static void usage(FILE *f)
{
	fprintf(f, "usage: probe --to HOST:PORT --case CASE [--wait S] [--count N]\n"
	           "             [--from ADDR] [--ring FILE] [--node I]\n"
	           "cases: magic version length checksum truncated garbage type nohello\n"
	           "       midstream (HELLO, a submit, two slices, then hang up)\n"
	           "       half (HELLO, then 10 bytes of a message, then nothing)\n"
	           "       noread (render settings and a view, then roll-only views for S\n"
	           "               seconds without reading a frame; the ring needs a volume)\n"
	           "       flood (random bytes as fast as the node takes them, reconnecting,\n"
	           "              for S seconds)\n"
	           "       many (--count N clients at once, each HELLO then STATUS; counts\n"
	           "             those served and those refused)\n"
	           "       idle, slow (--count N connections that never finish their\n"
	           "             handshake: silent, or a byte of HELLO every 0.3 s; each one\n"
	           "             dropped is dialled again, for S seconds; --from ADDR binds\n"
	           "             them to a source address)\n"
	           "       ringhello (--ring FILE --node I: learn the ring from node I's\n"
	           "             client port, then on its ring port --to prove the ring\n"
	           "             file's key as a node if it can, else as a client, and say\n"
	           "             HELLO as node I's left neighbour)\n"
	           "       bigsubmit (--ring FILE [--node I]: a SUBMIT_BEGIN for 1024^3 u8\n"
	           "             voxels, its answer, then hang up)\n"
	           "       slowsubmit (--ring FILE [--node I]: a ball of --count N cubed u8\n"
	           "             voxels, its slices spread over S seconds; exit 1 if refused)\n"
	           "Prints the node's ERROR as 'refused CODE: text', or 'closed' or\n"
	           "'silent' (after S seconds, default 3); exit 0 unless the connection\n"
	           "could not be made.\n");
}

/* addr's socket address (host:port; from: host alone) into a; 0 or -1. */
static int resolve(const char *addr, int with_port, struct sockaddr_storage *a, socklen_t *len)
{
	char host[272], port[8] = "0";
	unsigned p;
	if (!with_port)
		snprintf(host, sizeof host, "%s", addr);
	else if (align__parse_hostport(addr, host, sizeof host, &p, 0))
		return -1;
	else
		snprintf(port, sizeof port, "%u", p);
	struct addrinfo hints, *res;
	memset(&hints, 0, sizeof hints);
	hints.ai_socktype = SOCK_STREAM;
	if (getaddrinfo(host, port, &hints, &res))
		return -1;
	memcpy(a, res->ai_addr, res->ai_addrlen);
	*len = res->ai_addrlen;
	freeaddrinfo(res);
	return 0;
}

/* A connection to addr, from source address from (NULL: any); blocking
 * unless nonblock, then the connect may still be in progress. */
static int dial_from(const char *addr, const char *from, int nonblock)
{
	struct sockaddr_storage to, src;
	socklen_t tl, sl;
	if (resolve(addr, 1, &to, &tl) || (from && resolve(from, 0, &src, &sl)))
		return -1;
	int fd = socket(to.ss_family, SOCK_STREAM | (nonblock ? SOCK_NONBLOCK : 0), 0);
	if (fd >= 0 && ((from && bind(fd, (struct sockaddr *)&src, sl)) ||
	                (connect(fd, (struct sockaddr *)&to, tl) && errno != EINPROGRESS))) {
		close(fd);
		fd = -1;
	}
	return fd;
}

static int dial(const char *addr)
{
	return dial_from(addr, NULL, 0);
}

static void put(int fd, const align_msg *m)
{
	unsigned char *buf;
	size_t len;
	if (align_msg_encode(m, 0, &buf, &len) == 0) {
		if (send(fd, buf, len, MSG_NOSIGNAL) < 0)
			perror("send");
		free(buf);
	}
}

/* Read until the node's answer or its silence; print what it was. */
static void answer(int fd, int ms)
{
	align_wire_decoder *d;
	unsigned char buf[4096];
	if (align_wire_decoder_create(&d, ALIGN_WIRE_MAX))
		return;
	for (int guard = 0; guard < 64; guard++) {
		struct pollfd p = {fd, POLLIN, 0};
		if (poll(&p, 1, ms) <= 0) {
			printf("silent\n");
			break;
		}
		ssize_t n = recv(fd, buf, sizeof buf, 0);
		if (n <= 0) {
			printf("closed\n");
			break;
		}
		size_t off = 0, used;
		align_wire_frame f;
		align_msg m;
		int rc = 0;
		while (off < (size_t)n && (rc = align_wire_feed(d, buf + off, (size_t)n - off, &used, &f)) >= 0) {
			off += used;
			if (rc == 1 && align_msg_decode(&f, &m, NULL) == 0 && m.type == ALIGN_MSG_ERROR) {
				printf("refused %s: %s\n", align_err_name(m.u.error.code), m.u.error.text);
				align_wire_decoder_destroy(d);
				return;
			}
		}
		if (rc < 0) {
			printf("garbled answer: %s\n", align_wire_error(d));
			break;
		}
	}
	align_wire_decoder_destroy(d);
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* All of m, waiting while the node does not read, until the deadline. */
static int put_until(int fd, const align_msg *m, double deadline)
{
	unsigned char *buf;
	size_t len, off = 0;
	if (align_msg_encode(m, 0, &buf, &len))
		return -1;
	while (off < len && now_s() < deadline) {
		ssize_t n = send(fd, buf + off, len - off, MSG_NOSIGNAL | MSG_DONTWAIT);
		if (n > 0) {
			off += (size_t)n;
		} else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
			struct pollfd p = {fd, POLLOUT, 0};
			poll(&p, 1, 100);
		} else {
			break;
		}
	}
	free(buf);
	return off == len ? 0 : -1;
}

/* Messages until one of type `want` (1) or an ERROR, printed unless quiet
 * (0); -1 if neither came in ms. */
static int until_q(int fd, unsigned want, int ms, int quiet);
static int until(int fd, unsigned want, int ms)
{
	return until_q(fd, want, ms, 0);
}

static int until_q(int fd, unsigned want, int ms, int quiet)
{
	align_wire_decoder *d;
	unsigned char buf[65536];
	int found = -1;
	if (align_wire_decoder_create(&d, ALIGN_WIRE_MAX))
		return -1;
	for (double end = now_s() + ms / 1e3; found < 0 && now_s() < end;) {
		struct pollfd p = {fd, POLLIN, 0};
		if (poll(&p, 1, 100) <= 0)
			continue;
		ssize_t n = recv(fd, buf, sizeof buf, 0);
		if (n <= 0)
			break;
		size_t off = 0, used;
		align_wire_frame f;
		align_msg m;
		int rc;
		while (found < 0 && off < (size_t)n &&
		       (rc = align_wire_feed(d, buf + off, (size_t)n - off, &used, &f)) >= 0) {
			off += used;
			if (rc == 1 && align_msg_decode(&f, &m, NULL) == 0 && m.type == ALIGN_MSG_ERROR) {
				if (!quiet)
					printf("refused %s: %s\n", align_err_name(m.u.error.code),
					       m.u.error.text);
				found = 0;
			} else if (rc == 1 && f.type == want) {
				found = 1;
			}
		}
	}
	align_wire_decoder_destroy(d);
	return found;
}

/* Settings and a view; once its frame is in, views that only roll --
 * answered at once by the entry -- without ever reading again. */
static void noread(int fd, const align_msg *hello, double secs)
{
	align_tf *tf;
	double end = now_s() + secs;
	if (align_tf_ramp(&tf, 0, 255))
		return;
	size_t np = align_tf_points(tf);
	unsigned char *pts = malloc(np * ALIGN_WIRE_TF_POINT);
	if (!pts) {
		align_tf_destroy(tf);
		return;
	}
	align_wire_tf_put(pts, tf);
	align_tf_destroy(tf);
	align_msg m = {.type = ALIGN_MSG_RENDER, .id = 2};
	m.u.render.op = ALIGN_RENDER_SETUP;
	m.u.render.zoom = 1;
	align_render_opts_default(&m.u.render.opts);
	m.u.render.points = (uint32_t)np;
	m.u.render.tf = pts;
	put(fd, hello);
	put(fd, &m);
	free(pts);
	align_msg v = {.type = ALIGN_MSG_RENDER, .id = 3};
	v.u.render.op = ALIGN_RENDER_VIEW;
	put(fd, &v);
	if (until(fd, ALIGN_MSG_FRAME, 10000) != 1) {
		printf("no first frame\n");
		return;
	}
	unsigned long sent = 0;
	while (now_s() < end) {
		v.id++;
		v.u.render.view.roll = (double)(sent % 359) + 1;
		if (put_until(fd, &v, end))
			break;
		sent++;
	}
	printf("%s after %lu views sent and no frame read\n",
	       now_s() < end ? "dropped by the node" : "still connected", sent);
}

/* n clients at once: all connect and say HELLO, then those let in ask for
 * STATUS while the others still hold their connections. */
static void many(const char *to, const align_msg *hello, int n)
{
	int fd[256], served = 0, refused = 0, other = 0;
	for (int i = 0; i < n; i++)
		if ((fd[i] = dial(to)) >= 0)
			put(fd[i], hello);
	for (int i = 0; i < n; i++) {
		int r = fd[i] < 0 ? -1 : until_q(fd[i], ALIGN_MSG_HELLO, 5000, 1);
		if (r == 1) {
			align_msg st = {.type = ALIGN_MSG_STATUS, .id = 2};
			put(fd[i], &st);
			r = until_q(fd[i], ALIGN_MSG_REPORT, 5000, 1) == 1 ? 2 : -1;
		}
		served += r == 2, refused += r == 0, other += r != 2 && r != 0;
	}
	for (int i = 0; i < n; i++)
		if (fd[i] >= 0)
			close(fd[i]);
	printf("%d clients: %d served, %d refused, %d neither\n", n, served, refused, other);
}

/* Random bytes at full speed, a new connection whenever one is dropped. */
static void flood(const char *to, double secs)
{
	static unsigned char junk[65536];
	uint64_t x = 0x9e3779b97f4a7c15ull ^ (uint64_t)getpid();
	for (size_t i = 0; i < sizeof junk; i++) {
		x ^= x << 13, x ^= x >> 7, x ^= x << 17;
		junk[i] = (unsigned char)x;
	}
	unsigned long conns = 0;
	unsigned long long bytes = 0;
	for (double end = now_s() + secs; now_s() < end; conns++) {
		int fd = dial(to);
		if (fd < 0)
			break;
		ssize_t n;
		while (now_s() < end && (n = send(fd, junk, sizeof junk, MSG_NOSIGNAL)) > 0)
			bytes += (unsigned long long)n;
		close(fd);
	}
	printf("flooded %lu connections with %llu bytes\n", conns, bytes);
}

/* n connections that stay in their handshake: silent, or (slow) a byte of
 * a HELLO every 0.3 s; each one the node drops is dialled again. */
static void hold(const char *to, const char *from, int n, int slow, double secs)
{
	int fd[256];
	size_t sent[256];
	double again[256]; /* when a dropped one is dialled again */
	unsigned char *hello;
	size_t hlen;
	unsigned long redials = 0;
	align_msg h = {.type = ALIGN_MSG_HELLO, .id = 1};
	if (align_msg_encode(&h, 0, &hello, &hlen))
		return;
	for (int i = 0; i < n; i++) {
		fd[i] = dial_from(to, from, 1);
		sent[i] = 0;
		again[i] = 0;
	}
	double end = now_s() + secs, next = now_s();
	while (now_s() < end) {
		struct pollfd p[256];
		for (int i = 0; i < n; i++)
			p[i] = (struct pollfd){fd[i], POLLIN, 0};
		poll(p, (nfds_t)n, 100);
		int drip = slow && now_s() >= next;
		if (drip)
			next = now_s() + 0.3;
		for (int i = 0; i < n; i++) {
			char junk[512];
			if (fd[i] >= 0 && (p[i].revents & (POLLIN | POLLHUP | POLLERR)) &&
			    recv(fd[i], junk, sizeof junk, MSG_DONTWAIT) > 0)
				continue; /* the node's challenge: read and ignored */
			if (fd[i] >= 0 && (p[i].revents & (POLLIN | POLLHUP | POLLERR))) {
				close(fd[i]);
				fd[i] = -1;
				again[i] = now_s() + 0.02; /* not a busy loop on a closed port */
			} else if (fd[i] < 0 && now_s() >= again[i]) {
				fd[i] = dial_from(to, from, 1);
				sent[i] = 0;
				redials++;
			} else if (drip && sent[i] + 1 < hlen &&
			           send(fd[i], hello + sent[i], 1, MSG_NOSIGNAL | MSG_DONTWAIT) == 1) {
				sent[i]++;
			}
		}
	}
	for (int i = 0; i < n; i++)
		if (fd[i] >= 0)
			close(fd[i]);
	free(hello);
	printf("%d %s connections held for %g s, %lu dialled again after the node dropped them\n",
	       n, slow ? "slow" : "idle", secs, redials);
}

/* Learn the ring from node q's client port, then on its ring port (to)
 * prove the ring file's key as strongly as it allows and claim to be
 * node q's left neighbour. */
static int ringhello(const char *to, const char *ring, int q)
{
	ring_list *r = malloc(sizeof *r);
	char err[600];
	ringclient c, l;
	if (!r || ring_load(ring, r, err, sizeof err)) {
		free(r);
		return cli_error("probe: %s", r ? err : "out of memory");
	}
	if (rc_open(&c, r, q, 5000)) {
		free(r);
		return cli_error("probe: %s", c.err);
	}
	unsigned p = c.nodes;
	uint32_t id = c.ring;
	rc_close(&c);
	align_auth_key file, key;
	align_error e = {0, ""};
	int keyed = r->key[0] != 0;
	if (keyed && (align_auth_key_load(&file, r->key, &e) ||
	              (align_auth_key_for(&key, &file, ALIGN_KEY_NODE, &e) &&
	               align_auth_key_for(&key, &file, ALIGN_KEY_CLIENT, &e)))) {
		free(r);
		return cli_error("probe: %s", e.msg);
	}
	free(r);
	int rc = rc_connect(&l, to, keyed ? &key : NULL, (unsigned)q, 5000);
	memset(&key, 0, sizeof key);
	align_msg h = {.type = ALIGN_MSG_HELLO}, m;
	h.u.hello.role = ALIGN_ROLE_NODE;
	h.u.hello.index = ((unsigned)q + p - 1) % p;
	h.u.hello.nodes = p;
	h.u.hello.ring = id;
	if (rc == 0)
		rc = rc_send(&l, &h) || rc_recv(&l, &m, -1) ? -1 : 0;
	if (rc)
		printf("refused: %s\n", l.err);
	else if (m.type == ALIGN_MSG_ERROR)
		printf("refused %s: %s\n", align_err_name(m.u.error.code), m.u.error.text);
	else
		printf("accepted: the node answered %s\n", align_msg_name(m.type));
	rc_close(&l);
	return CLI_OK;
}

/* A submit of an n^3 u8 volume (a ball of 255 in zeros) from node q:
 * with slices, spread over secs and the answer awaited; without, only
 * the SUBMIT_BEGIN and its answer (the ring locked for it), then a
 * hang-up. */
static int submit(const char *ring, int q, uint32_t n, int slices, double secs)
{
	ringclient c;
	if (ring_connect(ring, NULL, q, 10, &c))
		return CLI_FAIL;
	align_msg m = {.type = ALIGN_MSG_SUBMIT_BEGIN}, r;
	m.u.submit.nx = m.u.submit.ny = m.u.submit.nz = n;
	m.u.submit.voxel_bytes = 1;
	m.u.submit.vtype = ALIGN_U8;
	m.u.submit.pad = 1;
	m.u.submit.spacing[0] = m.u.submit.spacing[1] = m.u.submit.spacing[2] = 1;
	unsigned char *cells = slices ? malloc((size_t)n * n) : NULL;
	int rc = rc_send(&c, &m) || rc_expect_report(&c, m.id, ALIGN_OP_SUBMIT, &r, -1);
	for (uint32_t x = 0; rc == 0 && cells && x < n; x++) {
		for (uint32_t k = 0; k < n * n; k++) {
			double dy = k % n - (n - 1) / 2.0, dz = k / n - (n - 1) / 2.0,
			       dx = x - (n - 1) / 2.0;
			cells[k] = dx * dx + dy * dy + dz * dz < n * n / 9.0 ? 255 : 0;
		}
		align_msg sl = {.type = ALIGN_MSG_SLICE};
		sl.u.slice.x = x;
		sl.u.slice.data = cells;
		sl.u.slice.len = (size_t)n * n;
		rc = rc_send(&c, &sl) || (rc_pending(&c) && rc_recv(&c, &r, -1) == 0) ? -1 : 0;
		if (rc && r.type == ALIGN_MSG_ERROR)
			snprintf(c.err, sizeof c.err, "%s", r.u.error.text);
		usleep((useconds_t)(secs / n * 1e6));
	}
	if (rc == 0 && cells) {
		align_msg e = {.type = ALIGN_MSG_SUBMIT_END};
		e.u.end.slices = n;
		rc = rc_send(&c, &e) || rc_expect_report(&c, e.id, ALIGN_OP_SUBMIT, &r, -1);
	}
	free(cells);
	if (rc)
		printf("refused: %s\n", c.err);
	else if (slices)
		printf("submitted %ux%ux%u\n", n, n, n);
	else
		printf("hung up after a SUBMIT_BEGIN for %ux%ux%u was accepted\n", n, n, n);
	if (!slices) {
		close(c.fd);
		c.fd = -1; /* no BYE: gone */
	}
	rc_close(&c);
	return rc ? CLI_FAIL : CLI_OK;
}

int main(int argc, char **argv)
{
	cli_program = "probe";
	const char *to = NULL, *what = NULL, *from = NULL, *ring = NULL;
	double wait = 3;
	size_t count = 50, node = 0;
	static const struct option lo[] = {
		{"help", no_argument, NULL, 'h'}, {"to", required_argument, NULL, 't'},
		{"case", required_argument, NULL, 'c'}, {"from", required_argument, NULL, 'f'},
		{"ring", required_argument, NULL, 'r'}, {"node", required_argument, NULL, 'n'},
		{"count", required_argument, NULL, 'k'}, {"wait", required_argument, NULL, 'w'},
		{NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, NULL, NULL, usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		const char *v = g.arg;
		int bad = 0;
		switch (c) {
		case CLI_OPT_BAD: case CLI_OPT_HELP: return cli_opt_exit(c);
		case 't': to = v; break;
		case 'c': what = v; break;
		case 'f': from = v; break;
		case 'r': ring = v; break;
		case 'n': bad = cli_parse_size(v, &node) || node >= RING_MAX_NODES; break;
		case 'k': bad = cli_parse_size(v, &count) || !count || count > 256; break;
		default: bad = cli_parse_double(v, &wait) || !(wait > 0) || wait > 600; break;
		}
		if (bad)
			return cli_usage(NULL, "bad value '%s' for --%s", v, lo[g.index].name);
	}
	int known = 0;
	for (int i = 0; what && cases[i]; i++)
		known |= strcmp(what, cases[i]) == 0;
	if (strcmp(what, "bigsubmit") == 0 && ring)
		return submit(ring, (int)node, 1024, 0, 0);
	if (strcmp(what, "slowsubmit") == 0 && ring)
		return submit(ring, (int)node, (uint32_t)(count < 8 ? 8 : count), 1, wait);
	if (!to || !known)
		return cli_usage(NULL, "give --to HOST:PORT and a known --case");
	if (strcmp(what, "idle") == 0 || strcmp(what, "slow") == 0) {
		hold(to, from, (int)count, what[0] == 's', wait);
		return CLI_OK;
	}
	if (strcmp(what, "ringhello") == 0)
		return ring ? ringhello(to, ring, (int)node) : cli_usage(NULL, "ringhello needs --ring");
	if (strcmp(what, "flood") == 0) {
		flood(to, wait);
		return CLI_OK;
	}
	if (strcmp(what, "many") == 0) {
		align_msg h = {.type = ALIGN_MSG_HELLO, .id = 1};
		h.u.hello.role = ALIGN_ROLE_CLIENT;
		many(to, &h, (int)count);
		return CLI_OK;
	}
	int fd = dial(to);
	if (fd < 0)
		return cli_error("probe: cannot connect to %s: %s", to, strerror(errno));
	align_msg hello = {.type = ALIGN_MSG_HELLO, .id = 1};
	hello.u.hello.role = ALIGN_ROLE_CLIENT;
	unsigned char *buf;
	size_t len;
	align_msg_encode(&hello, 0, &buf, &len);
	if (strcmp(what, "midstream") == 0 || strcmp(what, "nohello") == 0) {
		align_msg m = {.type = ALIGN_MSG_SUBMIT_BEGIN, .id = 2};
		m.u.submit.nx = m.u.submit.ny = m.u.submit.nz = 16;
		m.u.submit.voxel_bytes = 1;
		m.u.submit.vtype = 1;
		m.u.submit.spacing[0] = m.u.submit.spacing[1] = m.u.submit.spacing[2] = 1;
		if (what[0] == 'n') {
			put(fd, &m);
		} else {
			put(fd, &hello);
			put(fd, &m);
			unsigned char cells[256] = {0};
			align_msg s = {.type = ALIGN_MSG_SLICE, .id = 3};
			s.u.slice.data = cells;
			s.u.slice.len = sizeof cells;
			usleep(200000); /* let the submit be granted */
			put(fd, &s);
			s.u.slice.x = 1;
			put(fd, &s);
			printf("hung up mid-stream\n");
			close(fd);
			free(buf);
			return CLI_OK;
		}
	} else if (strcmp(what, "noread") == 0) {
		noread(fd, &hello, wait);
		close(fd);
		free(buf);
		return CLI_OK;
	} else if (strcmp(what, "half") == 0) {
		put(fd, &hello);
		align_msg st = {.type = ALIGN_MSG_STATUS, .id = 2};
		unsigned char *sb;
		size_t sl;
		if (align_msg_encode(&st, 0, &sb, &sl) == 0) {
			if (send(fd, sb, 10, MSG_NOSIGNAL) < 0)
				perror("send");
			free(sb);
		}
	} else if (strcmp(what, "type") == 0) {
		align_msg r = {.type = ALIGN_MSG_LOCK, .id = 2};
		r.u.lock.op = ALIGN_LOCK_ACQUIRE;
		put(fd, &hello);
		put(fd, &r);
	} else {
		/* Break a valid HELLO in one way. */
		if (strcmp(what, "magic") == 0)
			buf[0] = 'X';
		else if (strcmp(what, "version") == 0)
			buf[4] = 99;
		else if (strcmp(what, "length") == 0)
			memset(buf + 12, 0x7f, 4);
		else if (strcmp(what, "checksum") == 0)
			buf[len - 1] ^= 0x40;
		else if (strcmp(what, "garbage") == 0)
			for (size_t i = 0; i < len; i++)
				buf[i] = (unsigned char)(i * 37 + 11);
		if (strcmp(what, "truncated") == 0)
			len = ALIGN_WIRE_HEADER + 3;
		if (send(fd, buf, len, MSG_NOSIGNAL) < 0)
			perror("send");
		if (strcmp(what, "truncated") == 0) {
			shutdown(fd, SHUT_WR); /* the node sees the stream end mid-message */
			printf("sent a truncated message\n");
		}
	}
	free(buf);
	answer(fd, (int)(wait * 1000));
	close(fd);
	return CLI_OK;
}
