/* alignd's configuration file (alignd.conf(5)). */
#ifndef ALIGND_CONF_H
#define ALIGND_CONF_H

#include <stddef.h>
#include <stdint.h>

#define CONF_MAX_NODES 1024
#define CONF_HOST_MAX 255
#define CONF_FILE_MAX (1u << 22) /* bytes: far above any real ring's file */

typedef struct conf_addr {
	char host[CONF_HOST_MAX + 1];
	unsigned port;           /* 0: let the kernel choose (listen only) */
	char text[CONF_HOST_MAX + 16]; /* as written, for messages */
	unsigned line;           /* where it was written; 0: the default */
} conf_addr;

typedef struct conf {
	conf_addr listen;        /* client listener */
	conf_addr *node;         /* ring link addresses, in ring order */
	unsigned nodes;
	int index;               /* this node's position, -1 if unset */
	size_t max_message;      /* largest payload accepted */
	size_t max_volume;       /* largest volume accepted, bytes */
	unsigned max_clients;
	unsigned timeout;        /* seconds a ring operation may stall */
	unsigned client_timeout; /* seconds a client may stall a handshake, a
	                            message it started, or its output */
	unsigned peer_timeout;   /* seconds of silence before a link is dead */
	unsigned handshake_timeout; /* seconds to prove the key and say HELLO */
	size_t max_frame_pixels; /* largest frame a client may ask for */
	size_t client_queue;     /* output bytes queued per client before it is paused */
	unsigned max_inflight;   /* answers queued per client before it is paused */
	char key_file[1024];     /* cluster key as written: a path, "credential:NAME"
	                            or "" for none (loopback only) */
	char key_path[1100];     /* the file it names (conf_check) */
	size_t compress_min;     /* deflate payloads from this size; 0: never */
	int log_level;
	char log_file[1024];
	char data_dir[1024];     /* "" for 'data-dir none': nothing is saved */
	unsigned key_line, log_file_line, data_dir_line; /* 0: not in the file */
	uint32_t ring_id;        /* CRC-32 of the node list: peers must agree */
	const char *path;        /* the file, as messages name it (conf_parse's name) */
} conf;

/* Defaults, then the file.  On error returns -1 with a message in err,
 * a line for each of the file's problems ("alignd.conf:12: unknown
 * directive 'lisen'"). */
int conf_load(conf *c, const char *path, char *err, size_t errlen);
/* The same from len bytes of text (need not be NUL-terminated); name is
 * what messages call it.  On error c holds no memory to free. */
int conf_parse(conf *c, const char *name, const char *text, size_t len,
               char *err, size_t errlen);
void conf_free(conf *c);
/*
 * What the file says, against this machine, so that a configuration -n
 * accepts is one the daemon runs with: the default data-dir from systemd's
 * $STATE_DIRECTORY; the key file (credential:NAME in $CREDENTIALS_DIRECTORY);
 * every address resolves, no two nodes are the same endpoint and the client
 * listener is none of them; data-dir is a writable directory and log-file
 * can be written.  0, or -1 with "file:line: ..." in err.
 */
int conf_check(conf *c, const char *file, char *err, size_t errlen);
struct sockaddr_storage;
/* a's first address; 0 or -1. */
int conf_resolve(const conf_addr *a, struct sockaddr_storage *out);
/* "host:port" (IPv6 as "[addr]:port") into a; 0 or -1. */
int conf_parse_addr(const char *s, conf_addr *a, int allow_zero);

#endif
