/*
 * alignctl client-key: the key clients prove, derived from the cluster key
 * that only nodes hold.  It opens the client port and nothing else: a ring
 * link wants the node key, which cannot be had from it.
 */
#include <string.h>
#include "cli.h"
#include "wire.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl client-key --key CLUSTER-KEY --out FILE\n"
	           "Writes the client key of a ring's cluster key to a new file of mode\n"
	           "600: give it to clients ('key FILE' in their ring file, or --key);\n"
	           "nodes keep the cluster key.\n");
}

int cmd_client_key(int argc, char **argv)
{
	const char *key = NULL, *out = NULL;
	static const struct option lo[] = {
		{"help", no_argument, NULL, 'h'}, {"key", required_argument, NULL, 'k'},
		{"out", required_argument, NULL, 'o'}, {NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "client-key", "client-key", usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		if (c < 0)
			return cli_opt_exit(c);
		*(c == 'k' ? &key : &out) = g.arg;
	}
	if (!key || !out)
		return cli_usage("client-key", "client-key: --key and --out are required");
	align_auth_key k;
	align_error e = {0, ""};
	int rc = align_auth_key_load(&k, key, &e);
	if (rc == 0 && k.role != ALIGN_KEY_CLUSTER)
		return cli_error("%s is a client key already, not a cluster key", key);
	if (rc == 0)
		rc = align_auth_key_save_client(&k, out, &e);
	memset(&k, 0, sizeof k);
	return rc ? cli_error("%s", e.msg) : CLI_OK;
}
