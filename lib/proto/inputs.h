/*
 * What alignd and alignctl both read from people, read one way: host:port
 * addresses (a ring file's lines, alignd.conf's listen and node) and byte
 * counts (--max-volume, max-message).  Internal, in the protocol archive
 * both link; libalign does not export it.
 */
#ifndef ALIGN_PROTO_INPUTS_H
#define ALIGN_PROTO_INPUTS_H

#include <stddef.h>

/* "host:port", or "[addr]:port" for an IPv6 address (whose colons would
 * be ambiguous bare: refused), into host (brackets dropped, at most
 * hostcap - 1 bytes, not empty) and port (digits only, 1..65535; 0 too
 * where allow_zero).  0 or -1. */
int align__parse_hostport(const char *s, char *host, size_t hostcap, unsigned *port,
                          int allow_zero);
/* Bytes: digits, then an optional K, M or G (powers of 1024), nothing
 * else, not above SIZE_MAX.  0 or -1. */
int align__parse_bytes(const char *s, size_t *out);

#endif
