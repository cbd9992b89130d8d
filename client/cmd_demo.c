/*
 * alignctl demo: a ring of alignd processes on 127.0.0.1, a Marschner-Lobb
 * phantom submitted to it, a full turn rendered over the ring (through all
 * four major-axis switches, with pitch and a light), a summary, and the
 * ring stopped again -- whatever happens, signals included.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "ringcmd.h"

#define DEMO_MAX_NODES 16

/* Children, for the signal handler: it may only read this and kill. */
static volatile pid_t kids[DEMO_MAX_NODES];
static volatile sig_atomic_t nkids;

static void on_signal(int sig)
{
	for (sig_atomic_t i = 0; i < nkids; i++)
		if (kids[i] > 0)
			kill(kids[i], SIGTERM);
	signal(sig, SIG_DFL);
	raise(sig);
}

static void stop_ring(void)
{
	for (sig_atomic_t i = 0; i < nkids; i++)
		if (kids[i] > 0)
			kill(kids[i], SIGTERM);
	/* Up to 2 s for a clean shutdown, then no more waiting. */
	for (int t = 0; t < 40; t++) {
		int left = 0;
		for (sig_atomic_t i = 0; i < nkids; i++)
			if (kids[i] > 0 && waitpid(kids[i], NULL, WNOHANG) == 0)
				left++;
			else
				kids[i] = 0;
		if (!left)
			break;
		nanosleep(&(struct timespec){0, 50 * 1000 * 1000}, NULL);
	}
	for (sig_atomic_t i = 0; i < nkids; i++)
		if (kids[i] > 0) {
			kill(kids[i], SIGKILL);
			waitpid(kids[i], NULL, 0);
			kids[i] = 0;
		}
	nkids = 0;
}

static int executable(const char *p)
{
	struct stat st;
	return stat(p, &st) == 0 && S_ISREG(st.st_mode) && access(p, X_OK) == 0;
}

/* alignd beside this alignctl (the same build, or an install's sbin), else
 * on PATH. */
static int find_alignd(char *out, size_t len)
{
	char self[PATH_MAX / 2];
	ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
	if (n > 0) {
		self[n] = '\0';
		char *slash = strrchr(self, '/');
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

/* Free TCP ports from the kernel for the ring links (held until all are
 * chosen, so they differ; another process may still take one: the caller
 * retries). */
static int free_ports(unsigned p, unsigned *ports)
{
	int fds[DEMO_MAX_NODES], rc = 0;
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

static int write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f || fputs(text, f) < 0 || fclose(f))
		return cli_error("%s: %s", path, strerror(errno));
	return 0;
}

/* Start p nodes in dir; 0 once every node has written its ports, with the
 * ring file written, or -1. */
static int start_ring(const char *alignd, const char *dir, unsigned p)
{
	unsigned ports[DEMO_MAX_NODES];
	char path[PATH_MAX], text[4096];
	if (free_ports(p, ports))
		return cli_error("cannot find free ports on 127.0.0.1");
	for (unsigned i = 0; i < p; i++) {
		snprintf(path, sizeof path, "%s/n%u", dir, i);
		mkdir(path, 0700);
		int k = snprintf(text, sizeof text, "listen 127.0.0.1:0\ndata-dir %s\ntimeout 10\n"
		                 "log-level info\n", path);
		for (unsigned j = 0; j < p; j++)
			k += snprintf(text + k, sizeof text - (size_t)k, "node 127.0.0.1:%u\n", ports[j]);
		snprintf(path, sizeof path, "%s/n%u.conf", dir, i);
		if (write_file(path, text))
			return -1;
	}
	for (unsigned i = 0; i < p; i++) {
		char conf[PATH_MAX], log[PATH_MAX], idx[16];
		snprintf(conf, sizeof conf, "%s/n%u.conf", dir, i);
		snprintf(log, sizeof log, "%s/n%u.log", dir, i);
		snprintf(idx, sizeof idx, "%u", i);
		pid_t pid = fork();
		if (pid < 0)
			return cli_error("fork: %s", strerror(errno));
		if (pid == 0) {
			int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
			if (fd >= 0) {
				dup2(fd, STDERR_FILENO);
				dup2(fd, STDOUT_FILENO);
			}
			execl(alignd, "alignd", "-d", "-f", conf, "-i", idx, (char *)NULL);
			_exit(127);
		}
		kids[nkids++] = pid;
	}
	/* Up to 5 s for every node to listen. */
	unsigned cport[DEMO_MAX_NODES] = {0}, up = 0;
	for (int t = 0; t < 100 && up < p; t++) {
		up = 0;
		for (unsigned i = 0; i < p; i++) {
			if (kids[i] > 0 && waitpid(kids[i], NULL, WNOHANG) != 0) {
				kids[i] = 0;
				return -1; /* likely a ring port taken meanwhile */
			}
			snprintf(path, sizeof path, "%s/n%u/alignd.ports", dir, i);
			FILE *f = cport[i] ? NULL : fopen(path, "r");
			if (f) {
				if (fscanf(f, "client %u", &cport[i]) != 1)
					cport[i] = 0;
				fclose(f);
			}
			up += cport[i] != 0;
		}
		if (up < p)
			nanosleep(&(struct timespec){0, 50 * 1000 * 1000}, NULL);
	}
	if (up < p)
		return -1;
	int k = 0;
	for (unsigned i = 0; i < p; i++)
		k += snprintf(text + k, sizeof text - (size_t)k, "127.0.0.1:%u\n", cport[i]);
	snprintf(path, sizeof path, "%s/ring.conf", dir);
	return write_file(path, text);
}

/* Up to 5 s for the ring to close: STATUS answers once every link is up. */
static int ring_ready(const char *ringfile)
{
	ring_list *r = malloc(sizeof *r);
	char err[600];
	int ok = 0;
	if (!r || ring_load(ringfile, r, err, sizeof err)) {
		free(r);
		return 0;
	}
	for (int t = 0; t < 50 && !ok; t++) {
		ringclient c;
		align_msg m = {.type = ALIGN_MSG_STATUS}, rep;
		if (rc_open(&c, r, 0, 2000) == 0 && rc_send(&c, &m) == 0 &&
		    rc_expect_report(&c, m.id, ALIGN_OP_STATUS, &rep, 2000) == 0)
			ok = 1;
		rc_close(&c);
		if (!ok)
			nanosleep(&(struct timespec){0, 100 * 1000 * 1000}, NULL);
	}
	free(r);
	return ok;
}

static void remove_tree(const char *dir, unsigned p)
{
	char path[PATH_MAX];
	static const char *const files[] = {"ring.conf", "angles", "ml.tf"};
	for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
		snprintf(path, sizeof path, "%s/%s", dir, files[i]);
		unlink(path);
	}
	static const char *const node_files[] = {"alignd.ports", "alignd.slab", "alignd.volume"};
	for (unsigned i = 0; i < p; i++) {
		for (size_t k = 0; k < sizeof node_files / sizeof node_files[0]; k++) {
			snprintf(path, sizeof path, "%s/n%u/%s", dir, i, node_files[k]);
			unlink(path);
		}
		snprintf(path, sizeof path, "%s/n%u", dir, i);
		rmdir(path);
		snprintf(path, sizeof path, "%s/n%u.conf", dir, i);
		unlink(path);
		snprintf(path, sizeof path, "%s/n%u.log", dir, i);
		unlink(path);
	}
	rmdir(dir);
}

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl demo [--nodes P] [--size N] [--frames F] [--out DIR]\n"
	           "Starts P alignd processes on 127.0.0.1 (default 4), submits an N^3\n"
	           "Marschner-Lobb phantom (default 128), renders F frames of a full turn at\n"
	           "pitch 20 with a light over the ring (default 120) into DIR/NNNN.exr\n"
	           "(default ./demo-frames), prints a summary and stops the ring.\n");
}

static const char demo_tf[] =
	"# Marschner-Lobb: a glowing shell around 0.5, transparent below\n"
	"0    0    0    0    0\n"
	"0.38 0.1  0.2  0.9  0\n"
	"0.48 0.2  0.6  1    0.4\n"
	"0.55 1    0.8  0.3  3\n"
	"1    1    1    1    6\n";

static int run_demo(unsigned p, size_t n, unsigned frames, const char *out, const char *dir)
{
	char path[PATH_MAX], alignd[PATH_MAX], msg[256];
	if (find_alignd(alignd, sizeof alignd))
		return cli_error("demo: no alignd beside alignctl or on PATH (run make first)");
	int up = 0;
	for (int attempt = 0; attempt < 3 && !up; attempt++) {
		up = start_ring(alignd, dir, p) == 0;
		snprintf(path, sizeof path, "%s/ring.conf", dir);
		up = up && ring_ready(path);
		if (!up)
			stop_ring();
	}
	if (!up)
		return cli_error("demo: the ring of %u did not come up (logs in %s)", p, dir);
	fprintf(stderr, "demo: ring of %u alignd on 127.0.0.1 (%s) in %s\n", p, alignd, dir);
	snprintf(path, sizeof path, "%s/ml.tf", dir);
	if (write_file(path, demo_tf))
		return CLI_FAIL;
	scene s;
	scene_defaults(&s);
	char vol[64], outpat[PATH_MAX];
	snprintf(vol, sizeof vol, "phantom:marschner-lobb:%zu", n);
	snprintf(outpat, sizeof outpat, "%s/%%04d.exr", out);
	const char *set[][2] = {{"volume", vol}, {"tf", path}, {"sampling", "trilinear"},
	                        {"light", "1,1,-1"}, {"nodes", "1"}, {"out", outpat}};
	for (size_t i = 0; i < sizeof set / sizeof set[0]; i++)
		if (scene_set(&s, set[i][0], set[i][1], NULL, msg, sizeof msg))
			return cli_error("demo: %s", msg);
	/* A full turn in equal steps, through 45, 135, 225 and 315 whenever
	 * the step divides them. */
	char *angles = malloc((size_t)frames * 32 + 1);
	if (!angles)
		return cli_error("out of memory");
	size_t k = 0;
	for (unsigned i = 0; i < frames; i++)
		k += (size_t)sprintf(angles + k, "%.17g 20\n", 360.0 * i / frames);
	snprintf(s.angles, sizeof s.angles, "%s/angles", dir);
	int rc = write_file(s.angles, angles);
	free(angles);
	if (rc)
		return CLI_FAIL;
	snprintf(path, sizeof path, "%s/ring.conf", dir);
	ring_totals *tot = calloc(1, sizeof *tot);
	if (!tot)
		return cli_error("out of memory");
	ring_render rr = {path, NULL, 0, 30, 0, 0, tot};
	fprintf(stderr, "demo: %zu^3 Marschner-Lobb, %u frames of a full turn at pitch 20 -> %s\n",
	        n, frames, outpat);
	rc = render_ring(&s, &rr);
	if (rc == CLI_OK) {
		printf("demo: %lu frames in %.2f s (%.1f frames/s) on a ring of %u nodes\n",
		       tot->frames, tot->seconds, tot->frames / (tot->seconds > 0 ? tot->seconds : 1),
		       p);
		printf("bytes per link over the turn (alignment: cells shifted; tiles: to the entry)\n");
		for (unsigned q = 0; q < p; q++)
			printf("  node %u -> %u: %12llu alignment %12llu tiles   node %u -> %u: %12llu "
			       "alignment\n", q, (q + 1) % p, (unsigned long long)tot->sent[q][0],
			       (unsigned long long)tot->tile[q], q, (q + p - 1) % p,
			       (unsigned long long)tot->sent[q][1]);
	}
	free(tot);
	return rc;
}

int cmd_demo(int argc, char **argv)
{
	size_t p = 4, n = 128, frames = 120;
	const char *out = "demo-frames";
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
			usage(stdout);
			return CLI_OK;
		}
		if (!v)
			return cli_usage("demo", "demo: unknown option or missing value '%s'", a);
		i++;
		if (strcmp(a, "--out") == 0)
			out = v;
		else if (!((strcmp(a, "--nodes") == 0 && !cli_parse_size(v, &p) && p >= 1 &&
		            p <= DEMO_MAX_NODES) ||
		           (strcmp(a, "--size") == 0 && !cli_parse_size(v, &n) && n >= 2 && n <= 1024) ||
		           (strcmp(a, "--frames") == 0 && !cli_parse_size(v, &frames) && frames >= 1 &&
		            frames <= 100000)))
			return cli_usage("demo", "demo: %s '%s': out of range or unknown option", a, v);
	}
	if (p > n)
		return cli_usage("demo", "demo: %zu nodes need a volume of at least %zu slices", p, p);
	if (mkdir(out, 0777) && errno != EEXIST)
		return cli_error("%s: %s", out, strerror(errno));
	char dir[512];
	const char *tmp = getenv("TMPDIR");
	snprintf(dir, sizeof dir, "%s/alignctl-demo.XXXXXX", tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(dir))
		return cli_error("mkdtemp: %s", strerror(errno));
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	for (int s = 0; s < 3; s++)
		sigaction((int[]){SIGINT, SIGTERM, SIGHUP}[s], &sa, NULL);
	int rc = run_demo((unsigned)p, n, (unsigned)frames, out, dir);
	stop_ring();
	if (rc == CLI_OK)
		remove_tree(dir, (unsigned)p);
	else
		fprintf(stderr, "demo: node logs kept in %s\n", dir);
	return rc;
}
