/*
 * alignctl render --ring: the volume (when given) and the render settings
 * to an alignd ring, once; then the views of an angle stream, each
 * answered by its frame (alignd-protocol(7)), one view ahead of the frame
 * being made unless views are chosen as frames come.  Angles are read
 * as they arrive, so a script can drive the ring live; with --latest the
 * views that queued up while a frame was on its way are dropped for the
 * newest, never reordered; with --interactive they come as previews while
 * views queue up and at full quality once the stream pauses (views.h).
 * Frames are numbered by their view, so a dropped view leaves a gap in
 * the numbers (and a full frame replaces its view's preview).
 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "frameout.h"
#include "ringcmd.h"
#include "stop.h"
#include "views.h"
#include "wire_stats.h"

/* The pixels o's output needs from the entry: halves for a --half EXR,
 * the 8-bit pixels of a PNG or PPM (over the background), else floats. */
static unsigned wanted_pixels(const frameout *o)
{
	switch (o->kind) {
	case FRAMEOUT_EXR: return o->half ? ALIGN_WIRE_PX_HALF : ALIGN_WIRE_PX_FLOAT;
	case FRAMEOUT_PNG: return ALIGN_WIRE_PX_SRGB8A;
	default:           return ALIGN_WIRE_PX_SRGB8;
	}
}

/* A FRAME out to o, through f unless its pixels are 8-bit.  CLI_OK or
 * CLI_FAIL. */
static int put_frame(frameout *o, const align_msg *m, const view *v, const char *quality,
                     align_frame **f)
{
	size_t w = m->u.frame.w, h = m->u.frame.h;
	unsigned px = m->u.frame.pixels;
	align_error err = {0, ""};
	/* What we asked for, or floats when the entry could not make it. */
	if (px != ALIGN_WIRE_PX_FLOAT && px != wanted_pixels(o))
		return cli_error("frame %lu: the entry sent pixels of format %u, not the %u asked for",
		                 v->index, px, wanted_pixels(o));
	if (px >= ALIGN_WIRE_PX_SRGB8A)
		return frameout_write8(o, align_wire_frame_px(m), w, h, v->index, &err) ? CLI_FAIL
		                                                                       : CLI_OK;
	if (!*f || (*f)->w != w || (*f)->h != h) {
		align_frame_destroy(*f);
		*f = NULL;
		int e = align_frame_create(f, w, h);
		if (e)
			return cli_align_error(e, "frame");
	}
	align_wire_px_get(m, *f);
	if (frameout_write_q(o, *f, v->index, quality, &err))
		return CLI_FAIL; /* said by cli_report */
	return CLI_OK;
}

static void account(const scene *s, const align_msg *m, const view *v, const char *quality,
                    double t0, ring_totals *tot)
{
	if (s->stats) {
		align_frame_stats st;
		align_wire_frame_stats(m, &st);
		scene_print_stats(stderr, v->index, &v->a, quality, &st, views_now() - t0);
		fprintf(stderr, "  client %zu bytes pixels %s\n", m->wire_len,
		        (const char *[]){"float", "half", "srgb8a", "srgb8"}[m->u.frame.pixels]);
	}
	for (uint32_t j = 0; j < m->u.frame.count; j++) {
		align_render_report r;
		align_wire_rrecord_get(m->u.frame.bulk + (size_t)j * ALIGN_WIRE_RREC, &r);
		if (s->stats)
			fprintf(stderr, "  node %u right %llu left %llu tiles %llu %llu\n", r.index,
			        (unsigned long long)r.sent[0], (unsigned long long)r.sent[1],
			        (unsigned long long)r.tile[0], (unsigned long long)r.tile[1]);
		if (tot && r.index < RING_MAX_NODES) {
			tot->sent[r.index][0] += r.sent[0];
			tot->sent[r.index][1] += r.sent[1];
			tot->tile[r.index][0] += r.tile[0];
			tot->tile[r.index][1] += r.tile[1];
		}
	}
}

/* The settings (s's, with options ro, pixels for o): answered by a REPORT
 * without records.  Once, and again when an interactive stream changes
 * level. */
static int setup(ringclient *c, const scene *s, const align_render_opts *ro, const align_tf *tf,
                 const frameout *o)
{
	size_t n = align_tf_points(tf);
	unsigned char *pts = malloc(n * ALIGN_WIRE_TF_POINT);
	if (!pts)
		return cli_error("out of memory");
	align_wire_tf_put(pts, tf);
	align_msg m = {.type = ALIGN_MSG_RENDER}, r;
	m.u.render.op = ALIGN_RENDER_SETUP;
	m.u.render.w = (uint32_t)s->w;
	m.u.render.h = (uint32_t)s->h;
	m.u.render.zoom = s->zoom;
	m.u.render.opts = *ro;
	m.u.render.points = (uint32_t)n;
	m.u.render.tf = pts;
	m.u.render.pixels = wanted_pixels(o);
	for (int k = 0; k < 3 && m.u.render.pixels == ALIGN_WIRE_PX_SRGB8; k++)
		m.u.render.background[k] = o->background[k];
	int rc = rc_send(c, &m) || rc_expect_report(c, m.id, ALIGN_OP_RENDER, &r, -1);
	free(pts);
	return rc ? cli_error("render settings: %s", c->err) : CLI_OK;
}

/* A view out and its frame not yet back. */
typedef struct sent_view {
	uint32_t id;
	view v;
	int level;
	double t0;
} sent_view;

/* The stream, frames back as they come.  A plain stream keeps one view
 * ahead of the frame being made, so the entry starts on it the moment that
 * frame is out and no node waits for this side's round trip; --latest and
 * --interactive choose each view when the frame before it is in, so they
 * send one at a time.  A frame's time in --stats runs from its view's send,
 * or from the frame before it if that came later: the times add up to the
 * stream's. */
static int stream(ringclient *c, const scene *s, const ring_render *rr, const align_tf *tf,
                  views *l, frameout *o)
{
	align_frame *f = NULL;
	view cur = {{0, 0, 0}, 0, 0};
	pacer pc = {s->interactive, rr->latest, s->pause, 0, cur, 0};
	sent_view q[2];
	unsigned nq = 0, depth = rr->latest || s->interactive ? 1 : 2;
	double last = 0, wait = -1;
	int tty = isatty(2) && !s->stats && !rr->quiet, rc = CLI_FAIL, set = LEVEL_FULL, level = 0;
	int over = 0;
	unsigned long done = 0;
	for (;;) {
		if (!nq && s->interactive && views_drain(l))
			break;
		int next = nq < depth && !over ? pacer_next(&pc, l, views_now(), &cur, &level, &wait)
		                               : 0;
		if (next == 1) {
			align_render_opts lo;
			level_opts(level, &s->opts, &lo);
			if (level != set && setup(c, s, &lo, tf, o))
				break;
			set = level;
			align_msg m = {.type = ALIGN_MSG_RENDER};
			m.u.render.op = ALIGN_RENDER_VIEW;
			m.u.render.view = cur.a;
			if (rc_send(c, &m)) {
				cli_error("frame %lu: %s", cur.index, c->err);
				break;
			}
			q[nq++] = (sent_view){m.id, cur, level, views_now()};
			if (nq < depth)
				continue; /* the next view, if there is one now */
		}
		over |= next < 0;
		if (over && !nq) {
			rc = CLI_OK;
			break;
		}
		int sock = rc_pending(c);
		if (!sock) {
			int in = !l->eof && !over && nq < depth;
			struct pollfd pf[2] = {{c->fd, POLLIN, 0}, {l->fd, POLLIN, 0}};
			int ms = nq ? c->timeout_ms : wait < 0 ? -1 : (int)(wait * 1e3) + 1;
			int w = stop_signal() ? -1 : poll(pf, in ? 2 : 1, ms);
			if (stop_signal())
				break; /* the frames received are written (render_ring) */
			if (w < 0 && errno == EINTR)
				continue;
			if (w == 0 && !nq)
				continue; /* a pause: the owed full frame is due */
			if (w == 0) {
				cli_error("frame %lu: node %u (%s): no frame in %d s", q[0].v.index, c->node,
				          c->addr, c->timeout_ms / 1000);
				break;
			}
			if (in && (pf[1].revents & (POLLIN | POLLHUP | POLLERR)) && views_read(l))
				break;
			sock = (pf[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0;
		}
		if (!sock)
			continue;
		align_msg m;
		if (rc_recv(c, &m, -1)) {
			cli_error("frame %lu: %s", nq ? q[0].v.index : cur.index, c->err);
			break;
		}
		if (m.type == ALIGN_MSG_ERROR) {
			const view *v = nq > 1 && m.id == q[1].id ? &q[1].v : nq ? &q[0].v : &cur;
			cli_error("frame %lu (%s:%lu): %s (%s)", v->index, l->name, v->line,
			          m.u.error.text, align_err_name(m.u.error.code));
			break;
		}
		if (m.type != ALIGN_MSG_FRAME || !nq || m.id != q[0].id) {
			cli_error("node %u (%s): unexpected %s", c->node, c->addr, align_msg_name(m.type));
			break;
		}
		sent_view fv = q[0];
		q[0] = q[1];
		nq--;
		const char *qn = s->interactive ? level_names[fv.level] : NULL;
		if (put_frame(o, &m, &fv.v, qn, &f))
			break;
		double now = views_now();
		account(s, &m, &fv.v, qn, fv.t0 > last ? fv.t0 : last, rr->tot);
		last = now;
		done++;
		if (tty)
			fprintf(stderr, "\rframe %lu", fv.v.index);
	}
	if (tty && done)
		fputc('\n', stderr);
	if (rr->tot)
		rr->tot->frames += done, rr->tot->dropped += pc.dropped;
	align_frame_destroy(f);
	return rc;
}

int render_ring(scene *s, const ring_render *rr)
{
	align_volume *v = NULL;
	align_tf *tf = NULL;
	ringclient c;
	frameout o = {.q = NULL};
	align_error err = {0, ""};
	int rc = CLI_FAIL, connected = 0;
	views *l = calloc(1, sizeof *l);
	if (!l)
		return cli_error("out of memory");
	l->fd = -1;
	int pad = align_render_pad(&s->opts);
	if (pad < 0) {
		cli_align_error(pad, "render options");
		goto out;
	}
	if (!s->volume[0] && !s->tf[0]) {
		rc = cli_usage("render", "render --ring without --volume needs --tf FILE "
		                         "(the default ramp spans the volume's values)");
		goto out;
	}
	if (!s->volume[0] && scene_cut_world(s)) {
		rc = cli_usage("render", "render --ring: %s is in world coordinates, which need "
		               "--volume (or crop in voxels with --crop)", scene_cut_world(s));
		goto out;
	}
	if ((s->volume[0] && !(v = scene_load_volume(s))) || !(tf = scene_load_tf(s, v)) ||
	    scene_cut(s, v))
		goto out;
	if (frameout_open(&o, s->out, s->half, s->exr_compression, s->background, &err) ||
	    frameout_start(&o, cli_report, &err)) {
		cli_error("%s", err.msg);
		goto out;
	}
	if (ring_connect(rr->ring, rr->key, rr->node, rr->timeout, &c))
		goto out;
	connected = 1;
	if (v) {
		volsrc vs;
		volsrc_borrow(&vs, v);
		if (ring_submit(&c, &vs, VOLSRC_WINDOW, s->partition, (unsigned)pad, NULL, NULL))
			goto out;
	}
	if (setup(&c, s, &s->opts, tf, &o))
		goto out;
	l->name = s->angles;
	l->fd = strcmp(s->angles, "-") == 0 ? STDIN_FILENO : open(s->angles, O_RDONLY);
	if (l->fd < 0) {
		cli_error("%s: %s", s->angles, strerror(errno));
		goto out;
	}
	double t = views_now();
	stop_graceful(1); /* from here a signal lets the frames received be written */
	rc = stream(&c, s, rr, tf, l, &o);
	/* The last frames are still being written: they count, and can fail. */
	if (frameout_close(&o, &err) != 0)
		rc = CLI_FAIL; /* said by cli_report */
	if (rr->tot)
		rr->tot->seconds += views_now() - t, rr->tot->nodes = c.nodes;
	if (rc == CLI_OK && l->bad)
		rc = CLI_FAIL;
out:
	if (frameout_close(&o, &err) != 0)
		rc = CLI_FAIL; /* said by cli_report */
	if (connected)
		rc_close(&c);
	if (l->fd > STDIN_FILENO)
		close(l->fd);
	free(l->q);
	free(l);
	align_tf_destroy(tf);
	align_volume_destroy(v);
	return rc;
}
