/* alignd's libuv transport: listeners, ring links, the node_io. */
#ifndef ALIGND_NET_H
#define ALIGND_NET_H

#include "align.h"
#include "wire.h"
#include "conf.h"

/* key: the cluster key, or NULL.  Without one, every address must be on
 * the loopback interface: alignd exits if not (net_guard.c).  With say,
 * logs which of the two modes it is: role keys or loopback only. */
void net_check_exposure(const conf *c, const align_auth_key *key, int say);
/* Serve until SIGTERM or SIGINT (SIGHUP reopens the log).  key: the cluster
 * key, from which ring peers' node key and clients' client key are derived;
 * NULL: no authentication (loopback only).  ready(status) is called once
 * both listeners are bound.  Returns the exit status of the daemon. */
int net_run(const conf *c, const align_auth_key *key, void (*ready)(const char *status));

#endif
