/* alignd's libuv transport: listeners, ring links, the node_io. */
#ifndef ALIGND_NET_H
#define ALIGND_NET_H

#include "conf.h"

/* Serve until SIGTERM or SIGINT; the exit status of the daemon. */
int net_run(const conf *c);

#endif
