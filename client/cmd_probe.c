/*
 * alignctl probe: send a node a deliberately broken conversation and say
 * how it answered.  For tests and for checking a deployment's hardening;
 * a healthy node refuses each case and keeps serving.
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
                                    "noread", "flood", "many", NULL};

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl probe --to HOST:PORT --case CASE [--wait S]\n"
	           "cases: magic version length checksum truncated garbage type nohello\n"
	           "       midstream (HELLO, a submit, two slices, then hang up)\n"
	           "       half (HELLO, then 10 bytes of a message, then nothing)\n"
	           "       noread (render settings and a view, then roll-only views for S\n"
	           "               seconds without reading a frame; the ring needs a volume)\n"
	           "       flood (random bytes as fast as the node takes them, reconnecting,\n"
	           "              for S seconds)\n"
	           "       many (--count N clients at once, each HELLO then STATUS; counts\n"
	           "             those served and those refused)\n"
	           "Prints the node's ERROR as 'refused CODE: text', or 'closed' or\n"
	           "'silent' (after S seconds, default 3); exit 0 unless the connection\n"
	           "could not be made.\n");
}

static int dial(const char *addr)
{
	char host[272], *port;
	snprintf(host, sizeof host, "%s", addr);
	if (!(port = strrchr(host, ':')))
		return -1;
	*port++ = '\0';
	struct addrinfo hints, *res;
	memset(&hints, 0, sizeof hints);
	hints.ai_socktype = SOCK_STREAM;
	if (getaddrinfo(host, port, &hints, &res))
		return -1;
	int fd = socket(res->ai_family, SOCK_STREAM, 0);
	if (fd >= 0 && connect(fd, res->ai_addr, res->ai_addrlen)) {
		close(fd);
		fd = -1;
	}
	freeaddrinfo(res);
	return fd;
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

int cmd_probe(int argc, char **argv)
{
	const char *to = NULL, *what = NULL;
	double wait = 3;
	size_t count = 50;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--help") == 0) {
			usage(stdout);
			return CLI_OK;
		} else if (strcmp(argv[i], "--to") == 0 && i + 1 < argc)
			to = argv[++i];
		else if (strcmp(argv[i], "--case") == 0 && i + 1 < argc)
			what = argv[++i];
		else if (strcmp(argv[i], "--count") == 0 && i + 1 < argc &&
		         cli_parse_size(argv[i + 1], &count) == 0 && count && count <= 256)
			i++;
		else if (strcmp(argv[i], "--wait") == 0 && i + 1 < argc &&
		         cli_parse_double(argv[i + 1], &wait) == 0 && wait > 0 && wait <= 600)
			i++;
		else
			return cli_usage("probe", "probe: unknown option '%s'", argv[i]);
	}
	int known = 0;
	for (int i = 0; what && cases[i]; i++)
		known |= strcmp(what, cases[i]) == 0;
	if (!to || !known)
		return cli_usage("probe", "probe: give --to HOST:PORT and a known --case");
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
