/*
 * The command line's shape, the same for every command (cli.h): options
 * by getopt_long, subcommands by one table.  Values are input.c's.
 */
#include <getopt.h>
#include <string.h>
#include "cli.h"

/* Whether --name (of arg, up to any '=') is the start of more than one
 * option's name, and then those names, into some. */
static int ambiguous(const struct option *t, const char *arg, char *some, size_t cap)
{
	if (strncmp(arg, "--", 2) != 0)
		return 0;
	arg += 2;
	size_t len = strcspn(arg, "="), at = 0;
	int n = 0;
	some[0] = 0;
	for (const struct option *o = t; o->name; o++)
		if (strlen(o->name) == len && strncmp(o->name, arg, len) == 0)
			return 0; /* its own name: not ambiguous, whatever it starts */
	for (; t->name; t++) {
		if (len == 0 || strncmp(t->name, arg, len) != 0)
			continue;
		int k = snprintf(some + at, cap - at, "%s--%s", n ? ", " : "", t->name);
		if (k > 0 && (size_t)k < cap - at)
			at += (size_t)k;
		n++;
	}
	return n > 1;
}

/* The option without a value that arg (--name=value) names, exactly or by
 * a prefix only it has; NULL if none. */
static const struct option *takes_none(const struct option *t, const char *arg)
{
	const char *eq = strchr(arg, '=');
	if (strncmp(arg, "--", 2) != 0 || !eq)
		return NULL;
	size_t len = (size_t)(eq - arg) - 2, n = 0;
	const struct option *hit = NULL;
	for (; t->name; t++) {
		if (strncmp(t->name, arg + 2, len) != 0)
			continue;
		if (strlen(t->name) == len)
			return t->has_arg == no_argument ? t : NULL;
		hit = t, n++;
	}
	return n == 1 && hit->has_arg == no_argument ? hit : NULL;
}

int cli_opt_next(cli_getopt *g)
{
	if (!g->started) {
		optind = 0; /* glibc: start a new scan (getopt(3)) */
		opterr = 0; /* the messages below name the command */
		g->started = 1;
	}
	g->index = -1;
	int c = getopt_long(g->argc, g->argv, ":h", g->opts, &g->index);
	g->arg = optarg;
	if (c == 'h' && g->usage) {
		g->usage(stdout);
		return CLI_OPT_HELP;
	}
	const char *w = g->what ? g->what : "", *sep = g->what ? ": " : "";
	if (c == '?') {
		const char *a = g->argv[optind - 1];
		char some[160];
		if (ambiguous(g->opts, a, some, sizeof some))
			return cli_usage(g->cmd, "%s%sambiguous option '%s' (%s)", w, sep, a, some),
			       CLI_OPT_BAD;
		const struct option *o = takes_none(g->opts, a);
		if (o)
			return cli_usage(g->cmd, "%s%s--%s takes no value ('%s')", w, sep, o->name, a),
			       CLI_OPT_BAD;
		return cli_usage(g->cmd, "%s%sunknown option '%s'", w, sep, a), CLI_OPT_BAD;
	}
	if (c == ':')
		return cli_usage(g->cmd, "%s%s%s needs a value", w, sep, g->argv[optind - 1]),
		       CLI_OPT_BAD;
	if (c == -1 && optind < g->argc)
		return cli_usage(g->cmd, "%s%sunexpected argument '%s'", w, sep, g->argv[optind]),
		       CLI_OPT_BAD;
	return c;
}

size_t cli_opt_add(struct option *t, size_t n, size_t cap, const struct option *more)
{
	for (; more->name && n + 1 < cap; more++)
		t[n++] = *more;
	memset(&t[n], 0, sizeof t[n]);
	return n;
}

int cli_dispatch(const char *cmd, const char *kind, const cli_cmd *cmds, void (*usage)(FILE *),
                 int argc, char **argv)
{
	if (argc < 2) {
		usage(stderr);
		return CLI_USAGE;
	}
	if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
		usage(stdout);
		return CLI_OK;
	}
	for (; cmds->name; cmds++)
		if (strcmp(argv[1], cmds->name) == 0)
			return cmds->run(argc - 1, argv + 1);
	return cli_usage(cmd, "%s%sunknown %s '%s'", cmd ? cmd : "", cmd ? ": " : "", kind, argv[1]);
}
