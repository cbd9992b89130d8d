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
#include <unistd.h>
#include "cli.h"
#include "ringclient.h"

static const char *const cases[] = {"magic", "version", "length", "checksum", "truncated",
                                    "garbage", "type", "nohello", "midstream", NULL};

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl probe --to HOST:PORT --case CASE\n"
	           "cases: magic version length checksum truncated garbage type nohello\n"
	           "       midstream (HELLO, a submit, two slices, then hang up)\n"
	           "Prints the node's ERROR as 'refused CODE: text', or 'closed' or\n"
	           "'silent'; exit 0 unless the connection could not be made.\n");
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

int cmd_probe(int argc, char **argv)
{
	const char *to = NULL, *what = NULL;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--help") == 0) {
			usage(stdout);
			return CLI_OK;
		} else if (strcmp(argv[i], "--to") == 0 && i + 1 < argc)
			to = argv[++i];
		else if (strcmp(argv[i], "--case") == 0 && i + 1 < argc)
			what = argv[++i];
		else
			return cli_usage("probe", "probe: unknown option '%s'", argv[i]);
	}
	int known = 0;
	for (int i = 0; what && cases[i]; i++)
		known |= strcmp(what, cases[i]) == 0;
	if (!to || !known)
		return cli_usage("probe", "probe: give --to HOST:PORT and a known --case");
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
	answer(fd, 3000);
	close(fd);
	return CLI_OK;
}
