/*
 * alignd's configuration parser (daemon/conf.c, conf_parse()) on arbitrary
 * bytes.  Checked beyond "no crash": an error names the line and leaves no
 * memory held; success gives at least one node and values within the
 * ranges alignd.conf(5) states.
 */
#include <string.h>
#include "conf.h" /* daemon/, on the include path */
#include "fuzz.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	conf c;
	char err[256] = "";
	if (conf_parse(&c, "fuzz.conf", (const char *)data, size, err, sizeof err)) {
		FUZZ_CHECK(c.node == NULL && c.nodes == 0);
		FUZZ_CHECK(strncmp(err, "fuzz.conf:", 10) == 0);
		return 0;
	}
	FUZZ_CHECK(c.nodes >= 1 && c.nodes <= CONF_MAX_NODES && c.node);
	FUZZ_CHECK(c.index >= -1 && c.index < CONF_MAX_NODES);
	for (unsigned i = 0; i < c.nodes; i++) {
		FUZZ_CHECK(c.node[i].port >= 1 && c.node[i].port <= 65535);
		FUZZ_CHECK(c.node[i].host[0] != '\0');
		FUZZ_CHECK(strlen(c.node[i].host) <= CONF_HOST_MAX);
	}
	FUZZ_CHECK(c.listen.port <= 65535 && c.listen.host[0] != '\0');
	FUZZ_CHECK(c.max_message >= 4096 && c.max_message <= ((size_t)1 << 30));
	FUZZ_CHECK(c.max_volume > 0);
	FUZZ_CHECK(c.max_clients >= 1 && c.max_clients <= 65535);
	FUZZ_CHECK(c.timeout >= 1 && c.timeout <= 86400);
	FUZZ_CHECK(memchr(c.log_file, '\0', sizeof c.log_file) != NULL);
	FUZZ_CHECK(memchr(c.data_dir, '\0', sizeof c.data_dir) != NULL);
	conf_free(&c);
	return 0;
}
