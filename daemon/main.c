/*
 * alignd: one node of a ring that aligns volumes for parallel rendering.
 * Start-up order after OpenBSD's daemons: options, configuration and every
 * check of it against this machine (so that -n accepts exactly what would
 * start), -n exits there, then the background unless -d, then the event
 * loop.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "align.h"
#include "wire.h"
#include "conf.h"
#include "log.h"
#include "net.h"
#include "notify.h"

#ifndef ALIGND_CONF
#define ALIGND_CONF "/etc/alignd.conf"
#endif

static void usage_to(FILE *f)
{
	fprintf(f, "usage: alignd [-dnv] [-f file] [-i index]\n"
	           "       alignd --help | --version\n");
}

static _Noreturn void usage(void)
{
	usage_to(stderr);
	exit(2);
}

static void help(void)
{
	usage_to(stdout);
	printf("\n  -d        stay in the foreground, log to standard error\n"
	       "  -f file   configuration (default %s; alignd.conf(5))\n"
	       "  -i index  this node's position in the ring (overrides 'index')\n"
	       "  -n        check the configuration against this machine and exit\n"
	       "  -v        log at debug level\n\nSee alignd(8).\n", ALIGND_CONF);
}

/* The parent of a detaching alignd waits on this pipe until the child is
 * listening, so "alignd && alignctl ..." works and a failure to bind is the
 * parent's exit status; -1 in the foreground. */
static int parent_fd = -1;

/* Detach from the terminal: fork, new session, stdin and stdout to
 * /dev/null; stderr stays until ready(), so start-up errors are seen. */
static void daemonize(void)
{
	int p[2];
	if (pipe(p) != 0)
		fatal("pipe");
	pid_t pid = fork();
	if (pid < 0)
		fatal("fork");
	if (pid > 0) {
		char b;
		close(p[1]);
		_exit(read(p[0], &b, 1) == 1 ? 0 : 1);
	}
	close(p[0]);
	parent_fd = p[1];
	if (setsid() < 0)
		fatal("setsid");
	if (chdir("/") != 0)
		fatal("chdir /");
	int fd = open("/dev/null", O_RDWR);
	if (fd < 0)
		fatal("/dev/null");
	dup2(fd, STDIN_FILENO);
	dup2(fd, STDOUT_FILENO);
	if (fd > STDERR_FILENO)
		close(fd);
}

/* Listening: tell systemd (Type=notify) or the waiting parent. */
static void ready(const char *status)
{
	char msg[200];
	snprintf(msg, sizeof msg, "READY=1\nSTATUS=%s", status);
	if (notify(msg) != 0)
		log_warn("cannot tell systemd we are ready ($NOTIFY_SOCKET)");
	if (parent_fd < 0)
		return;
	int fd = open("/dev/null", O_RDWR);
	if (fd >= 0) {
		dup2(fd, STDERR_FILENO);
		close(fd);
	}
	log_detached();
	if (write(parent_fd, "", 1) != 1)
		log_warn("cannot tell the parent we are ready");
	close(parent_fd);
	parent_fd = -1;
}

int main(int argc, char **argv)
{
	const char *file = ALIGND_CONF;
	int foreground = 0, check = 0, verbose = 0, ch;
	long index = -1;
	if (argc == 2 && strcmp(argv[1], "--help") == 0) {
		help();
		return 0;
	}
	if (argc == 2 && strcmp(argv[1], "--version") == 0) {
		printf("alignd %s (libalign %s, wire protocol %d)\n", ALIGN_VERSION_STRING,
		       align_version(), ALIGN_WIRE_VERSION);
		return 0;
	}
	while ((ch = getopt(argc, argv, "df:i:nv")) != -1) {
		switch (ch) {
		case 'd': foreground = 1; break;
		case 'f': file = optarg; break;
		case 'i': {
			char *end;
			errno = 0;
			index = strtol(optarg, &end, 10);
			/* digits only: "", " 1" and "+1" are not node numbers */
			if (*optarg < '0' || *optarg > '9' || errno || *end || index >= CONF_MAX_NODES)
				usage();
			break;
		}
		case 'n': check = 1; break;
		case 'v': verbose = 1; break;
		default: usage();
		}
	}
	if (optind != argc)
		usage();
	conf c;
	char err[8192];
	if (conf_load(&c, file, err, sizeof err) != 0) {
		char *line = err; /* a message a problem, the file's lines all read */
		for (char *nl; (nl = strchr(line, '\n')) != NULL; line = nl + 1) {
			*nl = '\0';
			log_warnx("%s", line);
		}
		fatalx("%s", line);
	}
	if (index >= 0)
		c.index = (int)index;
	if (c.index < 0)
		fatalx("%s: no 'index' and no -i: which node is this?", file);
	if ((unsigned)c.index >= c.nodes)
		fatalx("%s: index %d, but the ring has %u nodes", file, c.index, c.nodes);
	if (verbose)
		c.log_level = LOG_LEVEL_DEBUG;
	if (conf_check(&c, file, err, sizeof err) != 0)
		fatalx("%s", err);
	static align_auth_key key;
	align_error e = {0, ""};
	if (c.key_path[0] && align_auth_key_load(&key, c.key_path, &e) != 0)
		fatalx("%s:%u: %s", file, c.key_line, e.msg);
	if (c.key_path[0] && key.role != ALIGN_KEY_CLUSTER)
		fatalx("%s:%u: %s is a client key: a node needs the cluster key it was made from",
		       file, c.key_line, c.key_file);
	net_check_exposure(&c, c.key_file[0] ? &key : NULL, 0);
	if (check) {
		fprintf(stderr, "configuration OK: node %d of %u, ring %s, clients on %s, %s%s\n",
		        c.index, c.nodes, c.node[c.index].text, c.listen.text,
		        c.data_dir[0] ? "slabs saved in " : "data-dir none: nothing saved",
		        c.data_dir);
		conf_free(&c);
		return 0;
	}
	signal(SIGPIPE, SIG_IGN);
	if (log_init(foreground, c.log_level, c.log_file) != 0)
		fatal("%s:%u: log-file %s", file, c.log_file_line, c.log_file);
	if (!foreground)
		daemonize();
	log_info("alignd %s starting (the ray caster's %s build)", align_version(), align_render_isa());
	int rc = net_run(&c, c.key_file[0] ? &key : NULL, ready);
	conf_free(&c);
	return rc;
}
