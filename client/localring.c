/*
 * A ring of alignd processes on 127.0.0.1 (localring.h).  Ring ports come
 * from the kernel -- bound, read back and released together so that they
 * differ -- and client ports are chosen by each alignd itself (port 0,
 * written to its alignd.ports): nothing is guessed, and a port taken in
 * the short window before alignd binds it only costs a retry.
 */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "localring.h"
#include "proc.h"
#include "ringclient.h"
#include "stop.h"

static int executable(const char *p)
{
	struct stat st;
	return stat(p, &st) == 0 && S_ISREG(st.st_mode) && access(p, X_OK) == 0;
}

int localring_find_alignd(char *out, size_t len)
{
	char self[PATH_MAX / 2];
	ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
	if (n > 0) {
		self[n] = '\0';
		char *slash = strrchr(self, '/');
		if (slash)
			*slash = '\0';
		static const char *const rel[] = {"alignd", "../daemon/alignd", "../sbin/alignd"};
		for (size_t i = 0; i < sizeof rel / sizeof rel[0]; i++) {
			int k = snprintf(out, len, "%s/%s", self, rel[i]);
			if (k > 0 && (size_t)k < len && executable(out))
				return 0;
		}
	}
	const char *path = getenv("PATH");
	for (const char *p = path; p && *p;) {
		size_t k = strcspn(p, ":");
		int w = snprintf(out, len, "%.*s/alignd", (int)k, p);
		if (k && w > 0 && (size_t)w < len && executable(out))
			return 0;
		p += k + (p[k] == ':');
	}
	return -1;
}

static int free_ports(unsigned p, unsigned *ports)
{
	int fds[LOCALRING_MAX], rc = 0;
	unsigned i;
	for (i = 0; i < p && rc == 0; i++) {
		struct sockaddr_in a = {.sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK)};
		socklen_t al = sizeof a;
		fds[i] = socket(AF_INET, SOCK_STREAM, 0);
		if (fds[i] < 0 || bind(fds[i], (struct sockaddr *)&a, sizeof a) ||
		    getsockname(fds[i], (struct sockaddr *)&a, &al))
			rc = -1;
		ports[i] = ntohs(a.sin_port);
	}
	while (i--)
		if (fds[i] >= 0)
			close(fds[i]);
	return rc;
}

/* Node i's client port from its alignd.ports; 0 until it has written it. */
static unsigned client_port(const localring *r, unsigned i)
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

/* The ring answers STATUS once every link is up. */
static int ring_closed(const char *file)
{
	ring_list *l = malloc(sizeof *l);
	ringclient *c = malloc(sizeof *c);
	char err[600];
	int ok = 0;
	if (l && c && ring_load(file, l, err, sizeof err) == 0 && rc_open(c, l, 0, 1000) == 0) {
		align_msg m = {.type = ALIGN_MSG_STATUS}, rep;
		ok = rc_send(c, &m) == 0 && rc_expect_report(c, m.id, ALIGN_OP_STATUS, &rep, 1000) == 0;
		rc_close(c);
	}
	free(c);
	free(l);
	return ok;
}

static void nap(long ms)
{
	nanosleep(&(struct timespec){ms / 1000, (ms % 1000) * 1000000L}, NULL);
}

static int try_start(localring *r, const char *alignd, unsigned nodes, const char *extra)
{
	unsigned ports[LOCALRING_MAX];
	char path[400];
	if (free_ports(nodes, ports))
		return -1;
	for (unsigned i = 0; i < nodes; i++) {
		snprintf(path, sizeof path, "%s/n%u", r->dir, i);
		mkdir(path, 0700);
		snprintf(path, sizeof path, "%s/n%u/alignd.ports", r->dir, i);
		unlink(path);
		snprintf(path, sizeof path, "%s/n%u.conf", r->dir, i);
		FILE *f = fopen(path, "w");
		if (!f)
			return -1;
		fprintf(f, "listen 127.0.0.1:0\ndata-dir %s/n%u\n%s", r->dir, i, extra ? extra : "");
		for (unsigned j = 0; j < nodes; j++)
			fprintf(f, "node 127.0.0.1:%u\n", ports[j]);
		if (fclose(f))
			return -1;
	}
	for (unsigned i = 0; i < nodes; i++) {
		char conf[400], log[400], idx[16];
		snprintf(conf, sizeof conf, "%s/n%u.conf", r->dir, i);
		snprintf(log, sizeof log, "%s/n%u.log", r->dir, i);
		snprintf(idx, sizeof idx, "%u", i);
		char *argv[] = {(char *)alignd, "-d", "-f", conf, "-i", idx, NULL};
		pid_t p = proc_spawn(argv, NULL, log);
		if (p < 0)
			return -1;
		r->pid[r->n++] = p;
	}
	/* Up to 5 s for every node to listen, then 5 s for the ring to close. */
	double t0 = proc_now();
	for (;;) {
		unsigned up = 0;
		for (unsigned i = 0; i < nodes; i++)
			up += client_port(r, i) != 0;
		if (up == nodes)
			break;
		for (unsigned i = 0; i < nodes; i++)
			if (waitpid(r->pid[i], NULL, WNOHANG) == r->pid[i])
				return -1; /* it could not bind: try other ports */
		if (proc_now() - t0 > 5 || stop_signal())
			return -1;
		nap(20);
	}
	FILE *rf = fopen(r->file, "w");
	if (!rf)
		return -1;
	for (unsigned i = 0; i < nodes; i++)
		fprintf(rf, "127.0.0.1:%u\n", client_port(r, i));
	if (fclose(rf))
		return -1;
	for (t0 = proc_now(); proc_now() - t0 < 5 && !stop_signal(); nap(50))
		if (ring_closed(r->file))
			return 0;
	return -1;
}

int localring_start(localring *r, const char *alignd, const char *dir, unsigned nodes,
                    const char *extra)
{
	memset(r, 0, sizeof *r);
	if (nodes < 1 || nodes > LOCALRING_MAX)
		return cli_error("a local ring has 1 to %d nodes, not %u", LOCALRING_MAX, nodes);
	snprintf(r->dir, sizeof r->dir, "%s", dir);
	snprintf(r->file, sizeof r->file, "%s/ring.conf", dir);
	for (int attempt = 0; attempt < 4 && !stop_signal(); attempt++) {
		if (try_start(r, alignd, nodes, extra) == 0)
			return 0;
		localring_stop(r);
	}
	if (stop_signal())
		return CLI_FAIL; /* interrupted: the caller ends as the signal says */
	return cli_error("a ring of %u alignd on 127.0.0.1 did not come up (logs in %s)", nodes, dir);
}

void localring_stop(localring *r)
{
	for (unsigned i = 0; i < r->n; i++)
		kill(r->pid[i], SIGTERM);
	for (unsigned i = 0; i < r->n; i++)
		proc_kill(r->pid[i]);
	r->n = 0;
}

size_t localring_rss(const localring *r)
{
	size_t s = 0;
	for (unsigned i = 0; i < r->n; i++)
		s += proc_rss(r->pid[i]);
	return s;
}

void localring_remove(const localring *r)
{
	char path[400];
	unlink(r->file);
	for (unsigned i = 0; i < LOCALRING_MAX; i++) {
		snprintf(path, sizeof path, "%s/n%u.conf", r->dir, i);
		if (unlink(path) != 0)
			break;
		snprintf(path, sizeof path, "%s/n%u.log", r->dir, i);
		unlink(path);
		/* The node's data directory: only files of the daemon's own. */
		snprintf(path, sizeof path, "%s/n%u", r->dir, i);
		DIR *d = opendir(path);
		struct dirent *e;
		while (d && (e = readdir(d)) != NULL) {
			char f[700];
			if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") &&
			    snprintf(f, sizeof f, "%s/%s", path, e->d_name) < (int)sizeof f)
				unlink(f);
		}
		if (d)
			closedir(d);
		rmdir(path);
	}
	rmdir(r->dir);
}
