/* A ring of alignd processes on 127.0.0.1, for demo and benchmarks. */
#ifndef ALIGNCTL_LOCALRING_H
#define ALIGNCTL_LOCALRING_H

#include <stddef.h>
#include <sys/types.h>

#define LOCALRING_MAX 16

typedef struct localring {
	unsigned n;
	pid_t pid[LOCALRING_MAX];
	char dir[300];  /* node i: n<i>.conf, n<i>.log, data directory n<i>/ */
	char file[340]; /* the ring file: dir/ring.conf */
} localring;

/* alignd beside this alignctl (the same build tree, or an install's sbin),
 * else on PATH; 0 or -1. */
int localring_find_alignd(char *out, size_t len);
/*
 * Start `nodes` alignd (1..LOCALRING_MAX) in dir (which must exist), each
 * configured with the ring, a client port chosen by the kernel and the
 * lines of `extra` (may be NULL); wait until every node listens and the
 * ring has closed (STATUS answers), at most ~10 s, retrying with other
 * ports if one was taken meanwhile.  0, or -1 after printing why; logs stay
 * in dir.
 */
int localring_start(localring *r, const char *alignd, const char *dir, unsigned nodes,
                    const char *extra);
/* Stop every node (SIGTERM, then SIGKILL after 1 s). */
void localring_stop(localring *r);
/* Sum of the nodes' resident memory, in bytes. */
size_t localring_rss(const localring *r);
/* Remove what localring_start() wrote in dir, and dir if then empty. */
void localring_remove(const localring *r);

#endif
