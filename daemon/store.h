/* alignd's node_store: the volume kept in the data directory (store.c). */
#ifndef ALIGND_STORE_H
#define ALIGND_STORE_H

#include "node.h"

typedef struct store {
	char dir[1024];
	unsigned q, p;
	uint32_t ring_id;
	/* The slab file of a submit, written as its planes fill (fill), or
	 * why that failed (fill_code): prepare finishes it or says so. */
	const align_slab *filling;
	align_slab_file *file;
	int fill_code;
	char fill_why[256];
} store;

/* The store of node q of p in dir: 1 with ns filled, or 0 for dir ""
 * (data-dir none), when nothing is kept.  ns refers to s. */
int store_init(store *s, node_store *ns, const char *dir, unsigned q, unsigned p,
               uint32_t ring_id);

#endif
