/*
 * The command line's shape, the same for every command (cli.h): options
 * by getopt_long, subcommands by one table.  Values are input.c's.
 */
#include <getopt.h>
#include <string.h>
#include "cli.h"

/* The option that --name (arg, up to any '=') names: its own, or the one
 * option it is the start of; NULL when none, or when it starts several,
 * listed then in some (and *many set), as getopt_long reads them. */
static const struct option *named(const struct option *t, const char *arg, int *many,
                                  char *some, size_t cap)
{
	*many = 0;
	some[0] = '\0';
	if (strncmp(arg, "--", 2) != 0)
		return NULL;
	arg += 2;
	size_t len = strcspn(arg, "="), at = 0;
	const struct option *hit = NULL;
	int n = 0;
	for (; len && t->name; t++) {
		if (strncmp(t->name, arg, len) != 0)
			continue;
		if (strlen(t->name) == len)
			return t;
		int k = snprintf(some + at, cap - at, "%s--%s", n ? ", " : "", t->name);
		if (k > 0 && (size_t)k < cap - at)
			at += (size_t)k;
		hit = t, n++;
	}
	*many = n > 1;
	return n == 1 ? hit : NULL;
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
		int many;
		const struct option *o = named(g->opts, a, &many, some, sizeof some);
		if (many)
			return cli_usage(g->cmd, "%s%sambiguous option '%s' (%s)", w, sep, a, some),
			       CLI_OPT_BAD;
		if (o && o->has_arg == no_argument && strchr(a, '='))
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
