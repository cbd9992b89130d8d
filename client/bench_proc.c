/*
 * alignctl bench speed: child processes and local rings of alignd.  Every
 * child is registered until reaped, dies with us (PR_SET_PDEATHSIG) and
 * is killed by bench_kill_all() on exit or a signal, so a failed or
 * interrupted benchmark leaves no daemon behind.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include "cli.h"
#include "bench_speed.h"
#include "ringclient.h"

#define MAXKIDS 32
static volatile pid_t kids[MAXKIDS];

static void reg(pid_t p, pid_t old)
{
	for (int i = 0; i < MAXKIDS; i++)
		if (kids[i] == old) {
			kids[i] = p;
			return;
		}
}

void bench_kill_all(void)
{
	for (int i = 0; i < MAXKIDS; i++)
		if (kids[i] > 0)
			kill(kids[i], SIGKILL);
	for (int i = 0; i < MAXKIDS; i++)
		if (kids[i] > 0) {
			waitpid(kids[i], NULL, 0);
			kids[i] = 0;
		}
}

static void redirect(const char *path, int fd)
{
	int f = open(path ? path : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0644);
	if (f >= 0 && f != fd) {
		dup2(f, fd);
		close(f);
	}
}

pid_t bench_spawn(char *const argv[], const char *out, const char *err)
{
	pid_t p = bench_fork();
	if (p < 0)
		return -1;
	if (p == 0) {
		int in = open("/dev/null", O_RDONLY);
		if (in >= 0)
			dup2(in, STDIN_FILENO);
		redirect(out, STDOUT_FILENO);
		redirect(err, STDERR_FILENO);
		execv(argv[0], argv);
		_exit(127);
	}
	return p;
}

pid_t bench_fork(void)
{
	fflush(NULL);
	pid_t parent = getpid(), p = fork();
	if (p == 0) {
#ifdef __linux__
		prctl(PR_SET_PDEATHSIG, SIGKILL);
		if (getppid() != parent)
			_exit(127);
#endif
		(void)parent;
		for (int i = 0; i < MAXKIDS; i++)
			kids[i] = 0; /* the parent's children are not ours to kill */
		return 0;
	}
	if (p > 0)
		reg(p, 0);
	return p;
}

int bench_wait(pid_t pid, double timeout_s)
{
	double t0 = bench_now();
	int st;
	for (;;) {
		pid_t w = waitpid(pid, &st, WNOHANG);
		if (w == pid)
			break;
		if (w < 0 && errno != EINTR)
			return reg(0, pid), -1;
		if (timeout_s >= 0 && bench_now() - t0 > timeout_s) {
			kill(pid, SIGKILL);
			waitpid(pid, NULL, 0);
			reg(0, pid);
			return -1;
		}
		nanosleep(&(struct timespec){0, 2000000}, NULL);
	}
	reg(0, pid);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int bench_run(char *const argv[], const char *out, const char *err, double timeout_s)
{
	pid_t p = bench_spawn(argv, out, err);
	return p < 0 ? -1 : bench_wait(p, timeout_s);
}

void bench_kill(pid_t pid)
{
	if (pid <= 0)
		return;
	kill(pid, SIGTERM);
	bench_wait(pid, 1.0); /* SIGKILL after 1 s */
}

size_t bench_rss(pid_t pid)
{
	char path[64], line[256];
	snprintf(path, sizeof path, "/proc/%ld/status", (long)pid);
	FILE *f = fopen(path, "r");
	size_t kb = 0;
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (sscanf(line, "VmRSS: %zu kB", &kb) == 1)
			break;
	fclose(f);
	return kb * 1024;
}

size_t bench_ring_rss(const bench_ring *r)
{
	size_t s = 0;
	for (unsigned i = 0; i < r->n; i++)
		s += bench_rss(r->pid[i]);
	return s;
}

void bench_ring_stop(bench_ring *r)
{
	for (unsigned i = 0; i < r->n; i++)
		kill(r->pid[i], SIGTERM);
	for (unsigned i = 0; i < r->n; i++)
		bench_kill(r->pid[i]);
	r->n = 0;
}

/* The ring answers STATUS once every link is up. */
static int ring_up(const char *file)
{
	ring_list *l = malloc(sizeof *l);
	char err[600];
	int ok = 0;
	if (l && ring_load(file, l, err, sizeof err) == 0) {
		ringclient *c = malloc(sizeof *c);
		if (c && rc_open(c, l, 0, 1000) == 0) {
			align_msg m = {.type = ALIGN_MSG_STATUS}, rep;
			ok = rc_send(c, &m) == 0 && rc_expect_report(c, m.id, ALIGN_OP_STATUS, &rep, 1000) == 0;
		}
		if (c)
			rc_close(c);
		free(c);
	}
	free(l);
	return ok;
}

/* Ports of node i from its alignd.ports; 0 until it has written them. */
static unsigned client_port(const bench_ring *r, unsigned i)
{
	char path[400], line[128];
	unsigned port = 0;
	snprintf(path, sizeof path, "%s/n%u/alignd.ports", r->dir, i);
	FILE *f = fopen(path, "r");
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (sscanf(line, "client %u", &port) == 1)
			break;
	fclose(f);
	return port;
}

static int try_ring(bench *b, bench_ring *r, unsigned nodes, unsigned base)
{
	char path[400];
	for (unsigned i = 0; i < nodes; i++) {
		snprintf(path, sizeof path, "%s/n%u", r->dir, i);
		mkdir(path, 0755);
		unlink(strcat(path, "/alignd.ports"));
		snprintf(path, sizeof path, "%s/n%u.conf", r->dir, i);
		FILE *f = fopen(path, "w");
		if (!f)
			return -1;
		/* No compression: the link's speed is measured, not zlib's. */
		fprintf(f, "listen 127.0.0.1:0\ndata-dir %s/n%u\ntimeout 30\n"
		           "compress-threshold 0\nmax-volume 1G\nlog-level warn\n", r->dir, i);
		for (unsigned j = 0; j < nodes; j++)
			fprintf(f, "node 127.0.0.1:%u\n", base + j);
		fclose(f);
	}
	r->n = 0;
	for (unsigned i = 0; i < nodes; i++) {
		char conf[400], log[400], idx[16];
		snprintf(conf, sizeof conf, "%s/n%u.conf", r->dir, i);
		snprintf(log, sizeof log, "%s/n%u.log", r->dir, i);
		snprintf(idx, sizeof idx, "%u", i);
		char *argv[] = {(char *)b->alignd, "-d", "-f", conf, "-i", idx, NULL};
		pid_t p = bench_spawn(argv, NULL, log);
		if (p < 0)
			return -1;
		r->pid[r->n++] = p;
	}
	/* Up to 5 s to bind, then up to 5 s for the ring to close. */
	double t0 = bench_now();
	FILE *rf = NULL;
	for (;;) {
		unsigned up = 0;
		for (unsigned i = 0; i < nodes; i++)
			up += client_port(r, i) != 0;
		if (up == nodes)
			break;
		for (unsigned i = 0; i < nodes; i++)
			if (waitpid(r->pid[i], NULL, WNOHANG) == r->pid[i]) {
				reg(0, r->pid[i]);
				r->pid[i] = 0; /* it could not bind: another base */
				return -1;
			}
		if (bench_now() - t0 > 5)
			return -1;
		nanosleep(&(struct timespec){0, 20000000}, NULL);
	}
	if (!(rf = fopen(r->file, "w")))
		return -1;
	for (unsigned i = 0; i < nodes; i++)
		fprintf(rf, "127.0.0.1:%u\n", client_port(r, i));
	fclose(rf);
	for (t0 = bench_now(); bench_now() - t0 < 5;) {
		if (ring_up(r->file))
			return 0;
		nanosleep(&(struct timespec){0, 50000000}, NULL);
	}
	return -1;
}

int bench_ring_start(bench *b, bench_ring *r, unsigned nodes)
{
	memset(r, 0, sizeof *r);
	if (nodes < 1 || nodes > 8)
		return -1;
	snprintf(r->dir, sizeof r->dir, "%s/ring%u", b->tmp, nodes);
	snprintf(r->file, sizeof r->file, "%s/ring.conf", r->dir);
	mkdir(r->dir, 0755);
	unsigned seed = (unsigned)getpid() ^ (unsigned)time(NULL);
	for (int attempt = 0; attempt < 6; attempt++) {
		unsigned base = 20000 + (unsigned)(rand_r(&seed) % 30000);
		if (try_ring(b, r, nodes, base) == 0)
			return 0;
		for (unsigned i = 0; i < r->n; i++)
			bench_kill(r->pid[i]);
		r->n = 0;
	}
	cli_error("bench: a ring of %u alignd did not come up (logs in %s)", nodes, r->dir);
	return -1;
}
