/*
 * The entry's frames (node_priv.h): warped from the session's base image,
 * encoded in the precision the client asked for and sent.
 *
 * Once every tile of a render is in, the frame is not made at once: the
 * stream's next view, already waiting, goes round the ring first, and the
 * frame is made when that view's alignment is done, just before the entry
 * casts its own rays.  The other nodes then render the next view while the
 * entry makes this frame, where they used to wait for it, idle, before
 * each view: the warp and the encoding are a fixed cost of every frame
 * that only the entry pays.  Without a next view (the stream ends or
 * pauses, another operation is next, or the entry waits for the ring
 * lock) the frame is made at once.
 *
 * While a frame is pending, the next render writes into the session's
 * other base image (spare), and the client is corked: what else it is sent
 * (an error of the next view) waits behind the frame, so it hears in the
 * order it asked.  Nothing but the ROUNDs of the node's own render happens
 * meanwhile: every other event makes the frame first (node.c).
 */
#include <stdlib.h>
#include <string.h>
#include "node_priv.h"

int node__frame_warp(rsession *rs, const align_base *b, const align_view_angles *view,
                     size_t w, size_t h)
{
	if (!rs->frame || rs->frame->w != w || rs->frame->h != h) {
		align_frame_destroy(rs->frame);
		rs->frame = NULL;
		rs->st.have_frame = 0;
		int rc = align_frame_create(&rs->frame, w, h);
		if (rc)
			return rc;
	}
	return align_warp(b, view, rs->zoom, rs->frame);
}

/* Does client c have a render on the ring now (its next frame coming)? */
static int rendering(const node *n, node_client c)
{
	return n->org.kind == OP_RENDER && n->org.client == c;
}

int node__frame_send(node *n, node_client c, uint32_t id, rsession *rs, unsigned stages,
                     const align_render_report *rec, unsigned count, uint64_t warp_us)
{
	align_frame *f = rs->frame;
	size_t at = (size_t)count * ALIGN_WIRE_RREC, px = f->w * f->h;
	unsigned char *bulk = malloc(at + px * align_wire_px_bytes(rs->pixels));
	if (!bulk)
		return ALIGN_ENOMEM;
	for (unsigned i = 0; i < count; i++)
		align_wire_rrecord_put(bulk + (size_t)i * ALIGN_WIRE_RREC, &rec[i]);
	/* A frame the format cannot hold goes as floats: the client's writer
	 * then refuses it as it refuses such a frame rendered in-process. */
	unsigned fmt = rs->pixels;
	if (align_wire_px_put(bulk + at, f, fmt, rs->background, NULL) != 0) {
		unsigned char *fb = realloc(bulk, at + px * 16);
		if (!fb) {
			free(bulk);
			return ALIGN_ENOMEM;
		}
		bulk = fb;
		align_wire_px_put(bulk + at, f, fmt = ALIGN_WIRE_PX_FLOAT, NULL, NULL);
	}
	size_t len = at + px * align_wire_px_bytes(fmt);
	align_msg m = {.type = ALIGN_MSG_FRAME, .id = id};
	m.u.frame.pixels = fmt;
	m.u.frame.w = (uint32_t)f->w;
	m.u.frame.h = (uint32_t)f->h;
	/* A session keeps its base image, never its frames: an idle client
	 * holds no frame memory, and the next view warps again.  A stream's
	 * next view, waiting or on the ring, warps into the same pixels, not
	 * a fresh allocation to clear. */
	client *cl = node__client(n, c);
	if (!cl || !(cl->waiting || rendering(n, c))) {
		align_frame_destroy(f);
		rs->frame = NULL;
	}
	rs->st.have_frame = 0;
	m.u.frame.stages = stages;
	m.u.frame.count = count;
	m.u.frame.warp_us = warp_us;
	m.u.frame.bulk = bulk;
	m.u.frame.len = len;
	node__send_client(n, c, &m);
	free(bulk);
	return 0;
}

void node__frame_defer(node *n, client *cl, uint64_t fill_us)
{
	node__frame_flush(n); /* one at a time (none is pending here) */
	rop *ro = &n->ro;
	pframe *pf = &n->pf;
	pf->active = 1;
	pf->client = cl->id;
	pf->id = n->org.req;
	pf->rs = cl->rs;
	pf->base = cl->rs->base;
	pf->view = ro->view;
	pf->w = ro->w;
	pf->h = ro->h;
	pf->stages = ro->need;
	pf->rec = ro->rec;
	pf->count = n->p;
	pf->us = fill_us;
	ro->rec = NULL;
	cl->corked = 1;
}

void node__frame_settle(node *n)
{
	if (n->pf.active && !(n->org.kind == OP_RENDER && n->org.locked))
		node__frame_flush(n);
}

static void pf_clear(node *n)
{
	free(n->pf.rec);
	memset(&n->pf, 0, sizeof n->pf);
}

void node__frame_flush(node *n)
{
	pframe f = n->pf; /* f.rec is freed below */
	if (!f.active)
		return;
	memset(&n->pf, 0, sizeof n->pf);
	client *cl = node__client(n, f.client);
	rsession *rs = f.rs;
	if (cl) {
		cl->corked = 0;
		int rc = 0;
		uint64_t t = node__now_us(n);
		if (cl->rs == rs && (rc = node__frame_warp(rs, f.base, &f.view, f.w, f.h)) == 0)
			rc = node__frame_send(n, cl->id, f.id, rs, f.stages, f.rec, f.count,
			                      f.us + node__now_us(n) - t);
		if (rc)
			node__client_error(n, cl->id, f.id, rc, "frame: %s", align_strerror(rc));
		while (cl->out) {
			outmsg *o = cl->out;
			cl->out = o->next;
			n->io.client_send(n->io.ctx, cl->id, o->buf, o->len);
			free(o);
		}
		cl->out_tail = &cl->out;
	}
	/* The other image is kept for the stream's next render, which writes
	 * into one while the other shows its frame; with none going the
	 * client keeps one base image, whichever this frame came from. */
	if (!rendering(n, f.client)) {
		align_base_destroy(rs->spare);
		rs->spare = NULL;
	}
	free(f.rec);
}

void node__frame_drop(node *n)
{
	if (n->pf.active) {
		client *cl = node__client(n, n->pf.client);
		if (cl)
			cl->corked = 0;
	}
	pf_clear(n);
}

int node__frame_hold(client *cl, unsigned char *buf, size_t len)
{
	outmsg *o = malloc(sizeof *o);
	if (!o) {
		free(buf);
		return -1;
	}
	o->next = NULL;
	o->buf = buf;
	o->len = len;
	if (!cl->out)
		cl->out_tail = &cl->out;
	*cl->out_tail = o;
	cl->out_tail = &o->next;
	return 0;
}

void node__client_out_free(client *cl)
{
	while (cl->out) {
		outmsg *o = cl->out;
		cl->out = o->next;
		free(o->buf);
		free(o);
	}
	cl->out_tail = &cl->out;
}
