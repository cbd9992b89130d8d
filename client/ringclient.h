/*
 * Talking to an alignd ring: the ring file, one blocking connection to an
 * entry node with timeouts, and the messages of align/wire.h.
 */
#ifndef ALIGNCTL_RINGCLIENT_H
#define ALIGNCTL_RINGCLIENT_H

#include <stddef.h>
#include <stdint.h>
#include "align.h"
#include "wire.h"

#define RING_MAX_NODES 1024

/* A ring file: one "host:port" client address per line, in ring order,
 * and optionally "key FILE": the cluster key (relative to the ring file). */
typedef struct ring_list {
	unsigned n;
	char addr[RING_MAX_NODES][272];
	char key[1100];         /* key file, "" for none */
} ring_list;

typedef struct ringclient {
	int fd;
	align_wire_decoder *dec;
	uint32_t next_id;
	unsigned node, nodes;   /* the entry's index and the ring's size */
	uint32_t ring;          /* the ring's id, from the entry's HELLO */
	int timeout_ms;
	size_t zmin;            /* payloads deflated from this size on; 0: none */
	size_t last_len;        /* bytes on the wire of the last message sent */
	char addr[272];
	char err[640];          /* what went wrong, naming the node */
	unsigned char buf[65536];
	size_t have, off;
} ringclient;

/* 0, or -1 with a message in err. */
int ring_load(const char *path, ring_list *r, char *err, size_t len);
/* Connect to node `which` (-1: the first that answers), prove the key if
 * the ring file names one, and say HELLO. */
int rc_open(ringclient *c, const ring_list *r, int which, int timeout_ms);
void rc_close(ringclient *c);
/* Connect to addr (node's, for messages) and prove key (NULL: none), with
 * no HELLO: 0, or -1 with err set (rc_close() frees what is left). */
int rc_connect(ringclient *c, const char *addr, const align_auth_key *key, unsigned node,
               int timeout_ms);
/* Send m with a fresh request id (returned in m->id). */
int rc_send(ringclient *c, align_msg *m);
/* Next message (valid until the next call); timeout_ms < 0 uses the
 * connection's.  An ERROR from the ring is returned like any message. */
int rc_recv(ringclient *c, align_msg *m, int timeout_ms);
/* Is a message waiting?  (For errors that arrive while streaming.) */
int rc_pending(ringclient *c);
/* Expect a REPORT of op for request id: 0; -2 with err set when the node
 * answered ERROR, -1 when the link failed or the answer was not the one. */
int rc_expect_report(ringclient *c, uint32_t id, unsigned op, align_msg *m, int timeout_ms);

/* Load the ring file and open node `node` (-1: the first that answers);
 * key, if not NULL, overrides the ring file's.  CLI_OK, or CLI_FAIL after
 * printing why. */
int ring_connect(const char *ring, const char *key, int node, size_t timeout_s,
                 ringclient *c);

#endif
