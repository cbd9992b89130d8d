/*
 * alignctl client-key: the key clients prove, derived from the cluster key
 * that only nodes hold.  It opens the client port and nothing else: a ring
 * link wants the node key, which cannot be had from it.
 */
#include <string.h>
#include "cli.h"
#include "wire.h"

int cmd_client_key(int argc, char **argv)
{
	const char *key = NULL, *out = NULL;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
			printf("usage: alignctl client-key --key CLUSTER-KEY --out FILE\n"
			       "Writes the client key of a ring's cluster key to a new file of mode\n"
			       "600: give it to clients ('key FILE' in their ring file, or --key);\n"
			       "nodes keep the cluster key.\n");
			return CLI_OK;
		} else if (strcmp(argv[i], "--key") == 0 && i + 1 < argc) {
			key = argv[++i];
		} else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
			out = argv[++i];
		} else {
			return cli_usage("client-key", "client-key: unknown option '%s'", argv[i]);
		}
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
