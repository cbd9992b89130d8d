/*
 * alignctl bench speed, part 2: ring shifts over a 2-node loopback ring of
 * real alignd processes against raw TCP between two processes on
 * 127.0.0.1 (a forked sender, a real connection on an ephemeral port).
 */
#include <errno.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>
#include <arpa/inet.h>
#include "cli.h"
#include "bench_speed.h"
#include "ringclient.h"

#define MIB ((size_t)1 << 20)

/* The child: connect to port and write total bytes in chunk-sized writes. */
static _Noreturn void sender(unsigned short port, size_t total, size_t chunk)
{
	int fd = socket(AF_INET, SOCK_STREAM, 0);
	struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons(port)};
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	char *buf = malloc(chunk);
	if (fd < 0 || !buf || connect(fd, (struct sockaddr *)&a, sizeof a) != 0)
		_exit(1);
	memset(buf, 0x5a, chunk);
	for (size_t sent = 0; sent < total;) {
		ssize_t w = write(fd, buf, chunk < total - sent ? chunk : total - sent);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			_exit(1);
		sent += (size_t)w;
	}
	close(fd);
	_exit(0);
}

/* MB/s of total bytes from a forked sender, timed from accept to EOF;
 * every wait bounded by 10 s. */
double bench_raw_tcp(size_t total, size_t chunk)
{
	int ls = socket(AF_INET, SOCK_STREAM, 0);
	struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = 0};
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	socklen_t al = sizeof a;
	if (ls < 0 || bind(ls, (struct sockaddr *)&a, sizeof a) || listen(ls, 1) ||
	    getsockname(ls, (struct sockaddr *)&a, &al)) {
		if (ls >= 0)
			close(ls);
		return cli_error("bench tcp: cannot listen on 127.0.0.1"), NAN;
	}
	pid_t p = proc_fork();
	if (p == 0) {
		close(ls);
		sender(ntohs(a.sin_port), total, chunk);
	}
	double mbs = NAN;
	char *buf = malloc(chunk);
	struct pollfd pf = {ls, POLLIN, 0};
	int fd = p > 0 && buf && poll(&pf, 1, 10000) == 1 ? accept(ls, NULL, NULL) : -1;
	if (fd >= 0) {
		size_t got = 0;
		double t0 = proc_now();
		for (;;) {
			pf.fd = fd;
			if (poll(&pf, 1, 10000) != 1)
				break;
			ssize_t r = read(fd, buf, chunk);
			if (r < 0 && errno == EINTR)
				continue;
			if (r <= 0)
				break;
			got += (size_t)r;
		}
		double t = proc_now() - t0;
		if (got == total)
			mbs = (double)got / t / 1e6;
		close(fd);
	}
	close(ls);
	free(buf);
	if (p > 0 && proc_wait(p, 10) != 0)
		mbs = NAN;
	if (isnan(mbs))
		cli_error("bench tcp: the transfer failed");
	return mbs;
}

/* Submit an n^3 sphere through alignctl itself, as a user would. */
int bench_submit(bench *b, const localring *r, size_t n, const char *partition, int pad)
{
	char size[24], pads[8], err[400];
	snprintf(size, sizeof size, "%zu", n);
	snprintf(pads, sizeof pads, "%d", pad);
	snprintf(err, sizeof err, "%s/submit.err", r->dir);
	char *argv[] = {(char *)b->alignctl, "submit", "--ring", (char *)r->file, "--phantom",
	                "sphere", "--size", size, "--partition", (char *)partition, "--pad", pads,
	                NULL};
	if (proc_run(argv, NULL, err, 120) != 0)
		return cli_error("bench: submit %zu^3 to %u nodes failed (see %s)", n, r->n, err);
	return 0;
}

/* Align the ring to each yaw in turn, timing request to report. */
int bench_shifts(const localring *r, const double *yaw, unsigned k, shift_tally *t)
{
	ring_list *l = malloc(sizeof *l);
	ringclient *c = malloc(sizeof *c);
	char err[600];
	int rc = -1;
	memset(t, 0, sizeof *t);
	if (!l || !c || ring_load(r->file, l, err, sizeof err) != 0 || rc_open(c, l, 0, 60000) != 0) {
		cli_error("bench: cannot reach the ring: %s", c ? c->err : "out of memory");
		goto out;
	}
	for (unsigned i = 0; i < k; i++) {
		align_msg m = {.type = ALIGN_MSG_ALIGN}, rep;
		m.u.align.yaw = yaw[i];
		double t0 = proc_now();
		if (rc_send(c, &m) || rc_expect_report(c, m.id, ALIGN_OP_ALIGN, &rep, -1)) {
			cli_error("bench: align %g: %s", yaw[i], c->err);
			goto out;
		}
		t->secs += proc_now() - t0;
		for (uint32_t j = 0; j < rep.u.report.count && j < RING_MAX_NODES; j++) {
			align_node_report n;
			align_wire_record_get(rep.u.report.records + (size_t)j * ALIGN_WIRE_RECORD, &n);
			for (int d = 0; d < 2; d++) {
				t->bytes += n.op_sent[d];
				t->link_max = n.op_sent[d] > t->link_max ? n.op_sent[d] : t->link_max;
			}
			t->rounds += j == 0 ? n.op_rounds : 0;
		}
		t->steps++;
	}
	rc = 0;
out:
	if (c)
		rc_close(c);
	free(c);
	free(l);
	return rc;
}

int bench_net(bench *b)
{
	printf("2. ring shifts on 2 alignd over loopback against raw TCP\n");
	size_t total = b->quick ? 128 * MIB : 1024 * MIB;
	double tcp = bench_raw_tcp(total, MIB);
	if (isnan(tcp))
		return CLI_FAIL;
	char note[96];
	snprintf(note, sizeof note, "%zu MiB in 1 MiB writes, one connection, forked sender", total / MIB);
	bench_add(b, "raw TCP 127.0.0.1 (reference)", "MB/s", tcp, NAN, NAN, GOAL_NONE, 0, note);
	localring r;
	if (bench_ring_start(b, &r, 2))
		return CLI_FAIL;
	size_t n = b->quick ? 64 : 256;
	int rc = CLI_FAIL;
	shift_tally t;
	/* Throughput: cyclic partition, so every unit shift moves all of a
	 * plane's cells across a link; long shifts 0 -> 45 -> 0. */
	static const double big[] = {45, 0, 45, 0};
	if (bench_submit(b, &r, n, "cyclic", 0) || bench_shifts(&r, big, b->quick ? 2 : 4, &t))
		goto out;
	char m[72];
	snprintf(m, sizeof m, "ring shifts %zu^3 cyclic, 0<->45, all links", n);
	snprintf(note, sizeof note, "%.0f MB in %u steps, %llu rounds, %.3f s; busiest link %.0f MB",
	         (double)t.bytes / 1e6, t.steps, (unsigned long long)t.rounds, t.secs,
	         (double)t.link_max / 1e6);
	bench_add(b, m, "MB/s", (double)t.bytes / t.secs / 1e6, tcp, NAN, GOAL_GE, 0.7, note);
	/* As rendering uses it: slab partition, 1-degree steps 0..90. */
	double deg[90];
	for (int i = 0; i < 90; i++)
		deg[i] = i + 1;
	if (bench_submit(b, &r, n, "slab", 1) || bench_shifts(&r, deg, 90, &t))
		goto out;
	snprintf(m, sizeof m, "ring shifts %zu^3 slab, 1-deg 0..90, all links", n);
	snprintf(note, sizeof note, "%.1f MB in 90 steps, %llu rounds (%.0f us/round), %.3f s",
	         (double)t.bytes / 1e6, (unsigned long long)t.rounds,
	         t.rounds ? t.secs / (double)t.rounds * 1e6 : 0, t.secs);
	bench_add(b, m, "MB/s", (double)t.bytes / t.secs / 1e6, tcp, NAN, GOAL_GE, 0.7, note);
	rc = CLI_OK;
out:
	localring_stop(&r);
	return rc;
}
