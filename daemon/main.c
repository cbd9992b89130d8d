/*
 * alignd: one node of a ring that aligns volumes for parallel rendering.
 * Start-up order after OpenBSD's daemons: options, configuration, -n checks
 * it and exits, then the background unless -d, then the event loop.
 */
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "align.h"
#include "align/wire.h"
#include "conf.h"
#include "log.h"
#include "net.h"

#ifndef ALIGND_CONF
#define ALIGND_CONF "/etc/alignd.conf"
#endif

static _Noreturn void usage(void)
{
	fprintf(stderr, "usage: alignd [-dnv] [-f file] [-i index]\n");
	exit(2);
}

/* Detach from the terminal: fork, new session, stdio to /dev/null. */
static void daemonize(void)
{
	pid_t pid = fork();
	if (pid < 0)
		fatal("fork");
	if (pid > 0)
		_exit(0);
	if (setsid() < 0)
		fatal("setsid");
	if (chdir("/") != 0)
		fatal("chdir /");
	int fd = open("/dev/null", O_RDWR);
	if (fd < 0)
		fatal("/dev/null");
	dup2(fd, STDIN_FILENO);
	dup2(fd, STDOUT_FILENO);
	dup2(fd, STDERR_FILENO);
	if (fd > STDERR_FILENO)
		close(fd);
}

int main(int argc, char **argv)
{
	const char *file = ALIGND_CONF;
	int foreground = 0, check = 0, verbose = 0, ch;
	long index = -1;
	while ((ch = getopt(argc, argv, "df:i:nv")) != -1) {
		switch (ch) {
		case 'd': foreground = 1; break;
		case 'f': file = optarg; break;
		case 'i': {
			char *end;
			index = strtol(optarg, &end, 10);
			if (*end || index < 0 || index >= CONF_MAX_NODES)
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
	char err[1200];
	if (conf_load(&c, file, err, sizeof err) != 0)
		fatalx("%s", err);
	if (index >= 0)
		c.index = (int)index;
	if (c.index < 0)
		fatalx("%s: no 'index' and no -i: which node is this?", file);
	if ((unsigned)c.index >= c.nodes)
		fatalx("%s: index %d, but the ring has %u nodes", file, c.index, c.nodes);
	if (verbose)
		c.log_level = LOG_LEVEL_DEBUG;
	static align_auth_key key;
	align_error e = {0, ""};
	if (c.key_file[0] && align_auth_key_load(&key, c.key_file, &e) != 0)
		fatalx("%s: %s", file, e.msg);
	if (c.key_file[0] && key.role != ALIGN_KEY_CLUSTER)
		fatalx("%s: %s is a client key: a node needs the cluster key it was made from",
		       file, c.key_file);
	net_check_exposure(&c, c.key_file[0] ? &key : NULL, 0);
	if (check) {
		fprintf(stderr, "configuration OK: node %d of %u, ring %s, clients on %s\n",
		        c.index, c.nodes, c.node[c.index].text, c.listen.text);
		conf_free(&c);
		return 0;
	}
	signal(SIGPIPE, SIG_IGN);
	log_init(foreground, c.log_level, c.log_file);
	if (!foreground)
		daemonize();
	log_info("alignd %s starting", align_version());
	int rc = net_run(&c, c.key_file[0] ? &key : NULL);
	conf_free(&c);
	return rc;
}
