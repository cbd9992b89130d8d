/*
 * Rendering over the ring (node.h).  A client gives its entry node render
 * settings once, then views.  The entry decides, by align_renderer's rules
 * (align_stages), what a view needs: a frame that only turns (roll) or
 * zooms is warped again at the entry from the base image it keeps; one
 * that changes yaw, pitch or settings is a ring operation.  Then, holding
 * the ring lock, the entry sends RENDER (the view and the settings) right;
 * every node aligns to the view's yaw as for ALIGN, casts the rays of its
 * own slots into a tile -- only its columns of the base image -- and sends
 * the tile to the entry the shorter way round the ring, each node passing
 * on tiles that are not for it.  The entry, once it has every node's tile,
 * holds the whole base image, warps it and sends the FRAME, its pixels in
 * the precision the client's output needs -- after sending the stream's
 * next view round the ring (node_frame.c).  Nodes keep nothing of a render
 * once their tile is out: every RENDER carries its settings, so a node
 * that restarted needs only its volume back.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "node_priv.h"

void node__session_free(node *n, rsession *rs)
{
	if (!rs)
		return;
	if (n->pf.active && n->pf.rs == rs)
		node__frame_flush(n);
	align_tf_destroy(rs->tf);
	free(rs->points);
	align_base_destroy(rs->base);
	align_base_destroy(rs->spare);
	align_frame_destroy(rs->frame);
	free(rs);
}

void node__render_abort(node *n)
{
	align_tf_destroy(n->rj.tf);
	memset(&n->rj, 0, sizeof n->rj);
}

void node__render_op_free(node *n)
{
	free(n->ro.got);
	free(n->ro.rec);
	free(n->ro.tile);
	memset(&n->ro, 0, sizeof n->ro);
}

/* Can settings o render the volume this node holds?  0, or a code with
 * the reason in why. */
static int check(const node *n, const align_render_opts *o, char *why, size_t len)
{
	if (!n->have) {
		node__no_volume(n, why, len);
		return ALIGN_ESTATE;
	}
	if (!align_type_size(n->info.type)) {
		const char *t = align_wire_vtype_name((unsigned)n->info.type);
		snprintf(why, len, "voxel type %s cannot be rendered (u8, u16, i16, f32 can)",
		         t ? t : "unknown");
		return ALIGN_EUNSUPPORTED;
	}
	int pad = align_render_pad(o);
	if (pad < 0) {
		snprintf(why, len, "render options: %s", align_strerror(pad));
		return pad;
	}
	unsigned have = align_layout_desc_of(n->l)->pad;
	if ((unsigned)pad > have) {
		snprintf(why, len, "the volume was submitted with %u pad slice%s but these settings "
		         "need %d: submit it again with them (or --pad %d)", have,
		         have == 1 ? "" : "s", pad, pad);
		return ALIGN_ESTATE;
	}
	return 0;
}

/* Frames above max-frame-pixels are refused: each costs the entry 16
 * bytes a pixel, kept, and up to as much again on its way out. */
static int pixels_ok(const node *n, size_t w, size_t h, char *why, size_t len)
{
	if (w <= n->pr.max_frame_pixels / h)
		return 0;
	snprintf(why, len, "a %zux%zu frame is %llu pixels, more than max-frame-pixels (%zu) "
	         "allows", w, h, (unsigned long long)w * h, n->pr.max_frame_pixels);
	return ALIGN_ELIMIT;
}

static int frame_size(const node *n, const rsession *rs, size_t *w, size_t *h, char *why,
                      size_t len)
{
	int rc = 0;
	if (rs->w) {
		*w = rs->w;
		*h = rs->h;
	} else if ((rc = align_frame_default_size(&n->info, w, h)) != 0) {
		snprintf(why, len, "frame size: %s", align_strerror(rc));
		return rc;
	}
	return pixels_ok(n, *w, *h, why, len);
}

/* A stream is bound to the volume it began on: another client's submit
 * ends it rather than turning its frames into another volume's. */
static int same_volume(const node *n, const rsession *rs, char *why, size_t len)
{
	if (!n->have || rs->vol_id == n->vol_id)
		return 0;
	snprintf(why, len, "the ring's volume changed during this stream (another submit): it "
	         "began on volume %016llx, the ring now holds %016llx; start a new stream",
	         (unsigned long long)rs->vol_id, (unsigned long long)n->vol_id);
	return ALIGN_EMISMATCH;
}

/* SETUP and VIEW from a client: 0 answered, 1 a ring operation to queue,
 * -1 drop the client. */
int node__render_client(node *n, client *cl, const align_msg *m)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1];
	int rc;
	if (m->u.render.op == ALIGN_RENDER_SETUP) {
		align_tf *tf = NULL;
		align_error e = {0, ""};
		rc = check(n, &m->u.render.opts, why, sizeof why);
		if (rc == 0 && m->u.render.w)
			rc = pixels_ok(n, m->u.render.w, m->u.render.h, why, sizeof why);
		if (rc == 0 && (rc = align_wire_tf_get(m, &tf, &e)) != 0)
			snprintf(why, sizeof why, "transfer function: %.200s", e.msg);
		rsession *rs = rc ? NULL : calloc(1, sizeof *rs);
		size_t plen = (size_t)m->u.render.points * ALIGN_WIRE_TF_POINT;
		if (rc == 0 && (!rs || !(rs->points = malloc(plen)))) {
			rc = ALIGN_ENOMEM;
			snprintf(why, sizeof why, "node %u: out of memory", n->q);
		}
		if (rc) {
			align_tf_destroy(tf);
			node__session_free(n, rs);
			node__client_error(n, cl->id, m->id, rc, "%s", why);
			return 0;
		}
		memcpy(rs->points, m->u.render.tf, plen);
		rs->npoints = m->u.render.points;
		rs->tf = tf;
		rs->o = m->u.render.opts;
		rs->w = m->u.render.w;
		rs->h = m->u.render.h;
		rs->zoom = m->u.render.zoom;
		rs->pixels = m->u.render.pixels;
		for (int k = 0; k < 3; k++)
			rs->background[k] = (float)m->u.render.background[k];
		rs->vol_id = n->vol_id;
		align_stages_reset(&rs->st);
		node__session_free(n, cl->rs);
		cl->rs = rs;
		align_msg ack = {.type = ALIGN_MSG_REPORT, .id = m->id};
		ack.u.report.op = OP_RENDER;
		ack.u.report.origin = n->q;
		node__send_client(n, cl->id, &ack);
		return 0;
	}
	if (m->u.render.op != ALIGN_RENDER_VIEW) {
		node__client_error(n, cl->id, m->id, ALIGN_EPROTO, "RENDER operation %u is not a "
		                   "client's", m->u.render.op);
		return -1;
	}
	rsession *rs = cl->rs;
	if (!rs) {
		node__client_error(n, cl->id, m->id, ALIGN_ESTATE, "a view before render settings");
		return -1;
	}
	align_base_geom g;
	size_t w, h;
	const align_view_angles *v = &m->u.render.view;
	rc = check(n, &rs->o, why, sizeof why);
	if (rc == 0)
		rc = same_volume(n, rs, why, sizeof why);
	if (rc == 0 && (rc = align_base_geometry(&n->info, v, &g)) != 0)
		snprintf(why, sizeof why, "view %g %g %g: %s", v->yaw, v->pitch, v->roll,
		         align_strerror(rc));
	if (rc == 0)
		rc = frame_size(n, rs, &w, &h, why, sizeof why);
	if (rc == ALIGN_EMISMATCH) { /* the stream is over */
		node__session_free(n, rs);
		cl->rs = NULL;
	}
	if (rc) {
		node__client_error(n, cl->id, m->id, rc, "%s", why);
		return 0;
	}
	if (rs->vol_gen != n->vol_gen) {
		align_stages_reset(&rs->st);
		rs->vol_gen = n->vol_gen;
	}
	unsigned need = align_stages_need(&rs->st, &g, v, rs->zoom, w, h);
	if (need & ALIGN_STAGE_RENDER)
		return 1;
	node__frame_flush(n); /* a pending frame shows the base image warped here */
	uint64_t t = node__now_us(n);
	if ((need & ALIGN_STAGE_WARP) && (rc = node__frame_warp(rs, rs->base, v, w, h)) != 0) {
		node__client_error(n, cl->id, m->id, rc, "warp: %s", align_strerror(rc));
		return 0;
	}
	align_stages_done(&rs->st, need, &g, v, rs->zoom, w, h);
	if ((rc = node__frame_send(n, cl->id, m->id, rs, need, NULL, 0, node__now_us(n) - t)) != 0)
		node__client_error(n, cl->id, m->id, rc, "frame: %s", align_strerror(rc));
	return 0;
}

/* The origin gives up on its render before anything went round. */
static void refuse(node *n, int code, const char *why)
{
	node__client_error(n, n->org.client, n->org.req, code, "%s", why);
	node__lock_release(n);
	node__origin_free(n);
	node__start_next(n);
}

void node__render_granted(node *n)
{
	client *cl = node__client(n, n->org.client);
	rsession *rs = cl ? cl->rs : NULL;
	const align_view_angles *v = &n->org.req_msg.u.render.view;
	rop *ro = &n->ro;
	char why[ALIGN_WIRE_TEXT_MAX + 1] = "the client's render settings are gone";
	int rc = rs ? check(n, &rs->o, why, sizeof why) : ALIGN_ESTATE;
	if (rc == 0)
		rc = same_volume(n, rs, why, sizeof why);
	if (rc == 0 && (rc = align_base_geometry(&n->info, v, &ro->g)) != 0)
		snprintf(why, sizeof why, "%s", align_strerror(rc));
	if (rc == 0)
		rc = frame_size(n, rs, &ro->w, &ro->h, why, sizeof why);
	if (rc == ALIGN_EMISMATCH) {
		node__session_free(n, rs);
		cl->rs = NULL;
	}
	if (rc) {
		refuse(n, rc, why);
		return;
	}
	if (rs->vol_gen != n->vol_gen) {
		align_stages_reset(&rs->st);
		rs->vol_gen = n->vol_gen;
	}
	ro->view = *v;
	ro->need = align_stages_need(&rs->st, &ro->g, v, rs->zoom, ro->w, ro->h) |
	           ALIGN_STAGE_RENDER | ALIGN_STAGE_WARP;
	ro->got = calloc(n->p, 1);
	ro->rec = calloc(n->p, sizeof *ro->rec);
	ro->tile = calloc(n->p, sizeof *ro->tile);
	rs->st.have_base = 0; /* until every tile is in */
	if (n->pf.active && n->pf.base == rs->base) {
		/* The last frame is made from this one meanwhile. */
		align_base *b = rs->spare;
		rs->spare = rs->base;
		rs->base = b;
	}
	if (!rs->base || rs->base->g.nu != ro->g.nu || rs->base->g.nv != ro->g.nv) {
		align_base_destroy(rs->base);
		rs->base = NULL;
		rc = align_base_create(&rs->base, &ro->g);
	}
	if (rc || !ro->got || !ro->rec || !ro->tile) {
		refuse(n, ALIGN_ENOMEM, "out of memory for the base image");
		return;
	}
	rs->base->g = ro->g;
	align_msg m = {.type = ALIGN_MSG_RENDER, .id = n->org.seq};
	m.u.render.op = ALIGN_RENDER_RING;
	m.u.render.origin = n->q;
	m.u.render.volume = n->vol_id;
	m.u.render.view = *v;
	m.u.render.w = rs->w;
	m.u.render.h = rs->h;
	m.u.render.zoom = rs->zoom;
	m.u.render.opts = rs->o;
	m.u.render.points = rs->npoints;
	m.u.render.tf = rs->points;
	/* Like ALIGN: the plan first, so nothing leaves for one that cannot run. */
	if ((rc = node__render_begin(n, &m, n->org.seq)) != 0) {
		node__fail(n, rc, 1, "node %u: cannot render: %s", n->q, align_strerror(rc));
		return;
	}
	node__exec_launch(n, &m);
}

int node__render_begin(node *n, const align_msg *m, uint32_t seq)
{
	char why[ALIGN_WIRE_TEXT_MAX + 1];
	align_base_geom g;
	align_tf *tf = NULL;
	int rc = check(n, &m->u.render.opts, why, sizeof why);
	if (rc) {
		node__log(n, NODE_LOG_WARN, "node %u: cannot render: %s", n->q, why);
		return rc;
	}
	if ((rc = align_base_geometry(&n->info, &m->u.render.view, &g)) != 0 ||
	    (rc = align_wire_tf_get(m, &tf, NULL)) != 0)
		return rc;
	if ((rc = node__exec_start(n, seq, m->u.render.origin, g.yaw_index, 0)) != 0) {
		align_tf_destroy(tf);
		return rc;
	}
	node__render_abort(n);
	n->ex.render = 1;
	n->rj.active = 1;
	n->rj.view = m->u.render.view;
	n->rj.o = m->u.render.opts;
	n->rj.tf = tf;
	n->rj.g = g;
	n->rj.t0 = node__now_us(n);
	return 0;
}

/* Every tile is in: warp, answer, free the ring. */
static void complete(node *n)
{
	rop *ro = &n->ro;
	client *cl = node__client(n, n->org.client);
	rsession *rs = cl ? cl->rs : NULL;
	for (unsigned j = 0; j < n->p; j++)
		memcpy(ro->rec[j].tile, ro->tile[j], sizeof ro->rec[j].tile);
	if (rs) {
		uint64_t t = node__now_us(n);
		int rc = align_base_fill(rs->base, &rs->o);
		rs->vol_gen = n->vol_gen;
		/* The frame is made later (node_frame.c), and never kept. */
		align_stages_done(&rs->st, ro->need & ~ALIGN_STAGE_WARP, &ro->g, &ro->view, rs->zoom,
		                  ro->w, ro->h);
		if (rc)
			node__client_error(n, cl->id, n->org.req, rc, "frame: %s", align_strerror(rc));
		else
			node__frame_defer(n, cl, node__now_us(n) - t);
	}
	node__lock_release(n);
	node__origin_free(n);
	node__start_next(n);
	node__frame_settle(n);
}

static void accept(node *n, unsigned j, const align_render_report *r)
{
	rop *ro = &n->ro;
	ro->got[j] = 1;
	ro->rec[j] = *r;
	ro->rec[j].index = j;
	n->org.deadline = node__now_ms(n) + 1000ull * n->pr.timeout;
	if (++ro->ngot == n->p)
		complete(n);
}

void node__render_done(node *n)
{
	rjob *j = &n->rj;
	if (!j->active)
		return;
	/* The frame before this view's, now that the other nodes have what
	 * they need to render it. */
	node__frame_flush(n);
	uint64_t t1 = node__now_us(n);
	align_render_report r = {.index = n->q, .rounds = n->op_rounds,
	                         .messages = n->op_messages, .sent = {n->op_sent[0], n->op_sent[1]},
	                         .align_us = t1 - j->t0};
	r.flags = ALIGN_STAGE_RENDER | (n->ex.steps ? ALIGN_STAGE_ALIGN : 0);
	size_t nu = j->g.nu, nv = j->g.nv, nr = 0, nc = 0;
	uint32_t *runs = malloc(2 * (nu ? nu : 1) * sizeof *runs);
	float *cols = NULL;
	align_render_stats st = {0, 0, 0, 0};
	int rc = runs ? align_base_runs(n->l, n->q, &j->g, runs, nu, &nr, &nc) : ALIGN_ENOMEM;
	if (rc == 0 && !(cols = malloc((nc ? nc : 1) * nv * 4 * sizeof *cols)))
		rc = ALIGN_ENOMEM;
	if (rc == 0)
		rc = align_render_tile(n->s, &n->info, j->tf, &j->o, &j->g, cols, nc, &st);
	r.rays = st.rays;
	r.samples = st.samples;
	r.skipped = st.skipped;
	r.terminated = st.terminated;
	r.render_us = node__now_us(n) - t1;
	uint32_t origin = n->ex.origin, seq = n->ex.seq;
	node__render_abort(n);
	unsigned char *bulk = NULL;
	size_t len = 0;
	if (rc == 0 && origin == n->q) {
		/* The entry's own tile goes straight into the base image. */
		client *cl = node__client(n, n->org.client);
		align_base *b = cl && cl->rs ? cl->rs->base : NULL;
		for (size_t k = 0, c = 0; b && k < nr; c += runs[2 * k + 1], k++)
			memcpy(b->rgba + 4 * (size_t)runs[2 * k] * nv, cols + 4 * c * nv,
			       (size_t)runs[2 * k + 1] * nv * 4 * sizeof *cols);
	} else if (rc == 0 && (rc = align_wire_tile_size(nr, nc, nv, &len)) == 0) {
		if (!(bulk = malloc(len))) {
			rc = ALIGN_ENOMEM;
		} else {
			align_wire_tile_pack(bulk, &r, runs, nr, cols, nc, nv);
			align_msg m = {.type = ALIGN_MSG_TILE, .id = seq};
			m.u.tile.origin = origin;
			m.u.tile.node = n->q;
			m.u.tile.nu = (uint32_t)nu;
			m.u.tile.nv = (uint32_t)nv;
			m.u.tile.nruns = (uint32_t)nr;
			m.u.tile.bulk = bulk;
			m.u.tile.len = len;
			if (node__send_ring(n, node__tile_dir(n, origin, n->q), &m))
				rc = ALIGN_ECONN;
		}
	}
	free(bulk);
	free(cols);
	free(runs);
	if (rc) {
		node__fail(n, rc, 1, "node %u: rendering its tile: %s", n->q, align_strerror(rc));
		return;
	}
	node__log(n, NODE_LOG_DEBUG, "rendered %llu rays (%llu samples, %llu skipped) in %.1f ms",
	          (unsigned long long)r.rays, (unsigned long long)r.samples,
	          (unsigned long long)r.skipped, r.render_us / 1e3);
	if (origin == n->q && n->org.kind == OP_RENDER && n->org.seq == seq && n->ro.got)
		accept(n, n->q, &r);
}

int node__tile_dir(const node *n, uint32_t origin, uint32_t j)
{
	unsigned right = (origin + n->p - j) % n->p; /* hops going right */
	return right <= n->p - right ? +1 : -1;
}

/* A TILE for this node as the origin, arrived from the neighbour on side
 * from. */
void node__render_tile(node *n, int from, const align_msg *m)
{
	rop *ro = &n->ro;
	uint32_t j = m->u.tile.node;
	if (n->org.kind != OP_RENDER || m->id != n->org.seq || !ro->got)
		return; /* of a render that failed meanwhile */
	if (j >= n->p || j == n->q || ro->got[j]) {
		node__fail(n, ALIGN_EPROTO, 1, "node %u: a stray tile from node %u", n->q, j);
		return;
	}
	client *cl = node__client(n, n->org.client);
	align_base *b = cl && cl->rs ? cl->rs->base : NULL;
	align_render_report r;
	int rc = 0;
	if (b) {
		size_t nr;
		uint32_t *want = malloc(2 * (ro->g.nu ? ro->g.nu : 1) * sizeof *want);
		rc = want ? align_base_runs(n->l, j, &ro->g, want, ro->g.nu, &nr, NULL) : ALIGN_ENOMEM;
		if (rc == 0)
			rc = align_wire_tile_unpack(m, want, nr, &r, b);
		free(want);
	} else {
		align_wire_rrecord_get(m->u.tile.bulk, &r);
	}
	if (rc) {
		node__fail(n, rc, 1, "node %u: tile from node %u (%s): %s", n->q, j,
		           node__addr(n, j), align_strerror(rc));
		return;
	}
	/* It crossed every link from node j to here, at the size it came:
	 * going right the links right of j, j + 1, ...; going left those left
	 * of j, j - 1, ...  (node_ring_msg saw it came the way it should.) */
	int dir = -from;
	unsigned hops = dir > 0 ? (n->q + n->p - j) % n->p : (j + n->p - n->q) % n->p;
	for (unsigned k = 0; k < hops; k++)
		ro->tile[dir > 0 ? (j + k) % n->p : (j + n->p - k) % n->p][dir < 0] += m->wire_len;
	accept(n, j, &r);
}
