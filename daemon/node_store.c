/*
 * The node's side of keeping its volume (node.h's node_store): what the
 * store says becomes the node's state and its status.  After a submit the
 * store keeps the slab in its initial state; at start-up and after every
 * ring failure the node takes it back from there at yaw 0, so every node
 * starts again from the same, known state and no client uploads again.  A
 * kept volume that is missing, damaged or of another volume or ring is
 * named in the node's status and never rendered from.
 */
#include <stdio.h>
#include "node_priv.h"

int node__store_prepare(node *n, const align_layout *l, const align_slab *s,
                        const align_volume *info, uint64_t id, char *why, size_t len)
{
	if (!n->store) {
		node__log(n, NODE_LOG_INFO, "volume %016llx held in memory only (data-dir none)",
		          (unsigned long long)id);
		return 0;
	}
	return n->store->prepare(n->store->ctx, l, s, info, id, why, len);
}

void node__store_fill(node *n, const align_slab *s, size_t planes)
{
	if (n->store && n->store->fill)
		n->store->fill(n->store->ctx, s, planes);
}

int node__store_commit(node *n, char *why, size_t len)
{
	n->store_code = 0;
	return n->store ? n->store->commit(n->store->ctx, why, len) : 0;
}

void node__store_discard(node *n)
{
	if (n->store)
		n->store->discard(n->store->ctx);
}

int node__store_roll_forward(node *n, uint64_t id)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1] = "";
	if (!id || id != n->pend_id || (n->have && id == n->vol_id) || n->sub.active)
		return 0;
	n->pend_id = 0;
	n->pend_seq = 0;
	if (n->store->commit(n->store->ctx, why, sizeof why) != 0) {
		node__log(n, NODE_LOG_WARN, "node %u: cannot finish the commit of volume %016llx: "
		          "%.200s", n->q, (unsigned long long)id, why);
		return 0;
	}
	node__log(n, NODE_LOG_INFO, "volume %016llx: committed on the ring while a failure kept "
	          "its commit from this node; committed here now", (unsigned long long)id);
	return 1;
}

/* What the store holds prepared and not committed besides volume held. */
static void find_pending(node *n, uint64_t held)
{
	uint64_t id = 0;
	n->pend_id = n->store->pending && n->store->pending(n->store->ctx, &id) && id != held ?
	             id : 0;
}

void node__store_load(node *n)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1] = "";
	align_layout *l = NULL;
	align_slab *s = NULL;
	align_volume info = {0};
	uint64_t id = 0;
	node__drop_volume(n);
	n->store_code = 0;
	if (!n->store) /* nothing was kept */
		return;
	int rc = n->store->load(n->store->ctx, &l, &s, &info, &id, why, sizeof why);
	find_pending(n, rc == 0 ? id : 0);
	if (rc == 1) /* never saved, or forgotten for a new submit */
		return;
	n->vol_id = id;
	n->store_code = rc;
	if (rc) {
		snprintf(n->fault, sizeof n->fault, "node %u: saved volume unusable: %.200s", n->q, why);
		node__log(n, NODE_LOG_WARN, "%s", n->fault);
		return;
	}
	n->l = l;
	n->s = s;
	n->info = info;
	n->have = 1;
	n->fault[0] = '\0';
	node__log(n, NODE_LOG_INFO, "volume %016llx restored from %s at yaw 0",
	          (unsigned long long)n->vol_id, n->store->where);
}

void node_restore(node *n)
{
	node__store_load(n);
}

int node_adopt(node *n, align_layout *l, align_slab *s, const align_volume *info, uint64_t id)
{
	if (n->ex.active || n->sub.active || n->org.kind) {
		align_slab_destroy(s);
		align_layout_destroy(l);
		return ALIGN_ESTATE;
	}
	node__drop_volume(n);
	n->l = l;
	n->s = s;
	n->info = *info;
	n->info.data = NULL;
	n->vol_id = id;
	n->have = 1;
	n->store_code = 0;
	n->fault[0] = '\0';
	return 0;
}
