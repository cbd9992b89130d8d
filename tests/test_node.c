/*
 * The node core (daemon/node*.c) on its own: p nodes on an in-memory ring
 * with a fake clock, driven message by message -- submit, align, render,
 * aborts, a node lost mid-round and in the commit pass, timeouts and the
 * ring lock.  Messages go through the real encoder and decoder, volumes are
 * kept by alignd's own store (store.c) in scratch directories, and frames
 * are compared bit for bit with the in-process renderer.  Nothing sleeps:
 * time moves only when a test moves it.
 */
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
#include "testutil.h"
#include "node.h"
/* A session's base images (test_render_pending_memory); its submit type
 * under another name, the tests' submit() being an operation. */
#define submit node_submit_state
#include "node_priv.h"
#undef submit
#include "store.h"
#include "wire.h"

#define PMAX 4

typedef struct pkt {
	struct pkt *next;
	unsigned to;        /* node, or the client's node */
	int from;           /* as the receiver sees it: -1 from its left */
	node_client cl;     /* 0 for ring messages */
	unsigned char *buf;
	size_t len;
} pkt;

typedef struct tring tring;
typedef struct tnode {
	tring *r;
	unsigned q;
	node *n;            /* NULL: the node is down */
	store st;
	node_store ns;
	char dir[128];
	char name[16];
} tnode;

struct tring {
	unsigned p;
	tnode t[PMAX];
	uint64_t now;               /* the fake clock, microseconds */
	pkt *ring, **ring_tail;     /* ring messages in flight, in send order */
	pkt *out, **out_tail;       /* messages to clients */
	int silent[PMAX];           /* messages to this node are lost */
	uint64_t rnd;
	align_wire_decoder *dec;
	unsigned char *last;        /* the client message last handed out */
	char top[64];
};

/* ------------------------------------------------------------------------
 * The node_io of a node on the test ring
 */
static void push(pkt ***tail, unsigned to, int from, node_client cl, unsigned char *buf,
                 size_t len)
{
	pkt *k = calloc(1, sizeof *k);
	assert_non_null(k);
	*k = (pkt){NULL, to, from, cl, buf, len};
	**tail = k;
	*tail = &k->next;
}

static int io_ring_send(void *ctx, int dir, unsigned char *buf, size_t len)
{
	tnode *t = ctx;
	tring *r = t->r;
	unsigned to = (t->q + r->p + (dir > 0 ? 1 : r->p - 1)) % r->p;
	if (!r->t[to].n) {
		free(buf);
		return -1;
	}
	push(&r->ring_tail, to, -dir, 0, buf, len);
	return 0;
}

static int io_client_send(void *ctx, node_client c, unsigned char *buf, size_t len)
{
	tnode *t = ctx;
	push(&t->r->out_tail, t->q, 0, c, buf, len);
	return 0;
}

static void io_client_close(void *ctx, node_client c) { (void)ctx; (void)c; }
static size_t io_backlog(void *ctx, int dir) { (void)ctx; (void)dir; return 0; }
static void io_hold(void *ctx, node_client c, int on) { (void)ctx; (void)c; (void)on; }

static uint64_t io_now(void *ctx)
{
	return ((tnode *)ctx)->r->now;
}

static int io_random(void *ctx, void *buf, size_t n)
{
	tring *r = ((tnode *)ctx)->r;
	for (size_t i = 0; i < n; i++) {
		r->rnd ^= r->rnd << 13;
		r->rnd ^= r->rnd >> 7;
		r->rnd ^= r->rnd << 17;
		((unsigned char *)buf)[i] = (unsigned char)r->rnd;
	}
	return 0;
}

static void io_log(void *ctx, int level, const char *text)
{
	if (getenv("TEST_NODE_LOG"))
		fprintf(stderr, "  [node %u/%d] %s\n", ((tnode *)ctx)->q, level, text);
}

static const char *io_peer(void *ctx, unsigned q)
{
	tring *r = ((tnode *)ctx)->r;
	return q < r->p ? r->t[q].name : NULL;
}

/* ------------------------------------------------------------------------
 * The ring
 */
static void node_up(tring *r, unsigned q)
{
	tnode *t = &r->t[q];
	node_params pr = {.index = q, .nodes = r->p, .ring_id = 0x5eed, .timeout = 5,
	                  .max_message = (size_t)64 << 20, .max_volume = (size_t)1 << 30,
	                  .max_frame_pixels = (size_t)1 << 22, .compress_min = 4096,
	                  .name = "test_node"};
	node_io io = {.ctx = t, .ring_send = io_ring_send, .client_send = io_client_send,
	              .client_close = io_client_close, .ring_backlog = io_backlog,
	              .hold = io_hold, .now_us = io_now, .random = io_random, .log = io_log,
	              .peer_name = io_peer};
	assert_int_equal(store_init(&t->st, &t->ns, t->dir, q, r->p, 0x5eed), 1);
	AOK(node_create(&t->n, &pr, &io, &t->ns));
	node_restore(t->n);
	/* Links come up with the neighbours that are up, as HELLOs would. */
	for (int dir = -1; dir <= 1; dir += 2) {
		unsigned o = (q + r->p + (dir > 0 ? 1 : r->p - 1)) % r->p;
		if (r->p > 1 && r->t[o].n) {
			align_msg h;
			char why[160];
			node_hello(r->t[o].n, &h);
			assert_int_equal(node_hello_ok(t->n, dir, &h, why, sizeof why), 1);
			node_link(t->n, dir, 1);
			if (o != q)
				node_link(r->t[o].n, -dir, 1);
		}
	}
}

/* Node q dies: its neighbours see their links fail. */
static void node_down(tring *r, unsigned q)
{
	node_destroy(r->t[q].n);
	r->t[q].n = NULL;
	for (int dir = -1; dir <= 1; dir += 2) {
		unsigned o = (q + r->p + (dir > 0 ? 1 : r->p - 1)) % r->p;
		if (r->t[o].n)
			node_link(r->t[o].n, -dir, 0);
	}
}

static tring *ring_new(unsigned p)
{
	tring *r = calloc(1, sizeof *r);
	assert_non_null(r);
	r->p = p;
	r->now = 1000000;
	r->rnd = 0x9e3779b97f4a7c15ull;
	r->ring_tail = &r->ring;
	r->out_tail = &r->out;
	AOK(align_wire_decoder_create(&r->dec, ALIGN_WIRE_MAX));
	snprintf(r->top, sizeof r->top, "/tmp/test_node.XXXXXX");
	assert_non_null(mkdtemp(r->top));
	for (unsigned q = 0; q < p; q++) {
		tnode *t = &r->t[q];
		t->r = r;
		t->q = q;
		snprintf(t->name, sizeof t->name, "node%u", q);
		snprintf(t->dir, sizeof t->dir, "%s/n%u", r->top, q);
		assert_int_equal(mkdir(t->dir, 0700), 0);
	}
	for (unsigned q = 0; q < p; q++)
		node_up(r, q);
	return r;
}

static void drop_list(pkt *k)
{
	while (k) {
		pkt *next = k->next;
		free(k->buf);
		free(k);
		k = next;
	}
}

static void ring_free(tring *r)
{
	for (unsigned q = 0; q < r->p; q++)
		node_destroy(r->t[q].n);
	drop_list(r->ring);
	drop_list(r->out);
	free(r->last);
	align_wire_decoder_destroy(r->dec);
	char cmd[160];
	snprintf(cmd, sizeof cmd, "rm -rf %s", r->top);
	assert_int_equal(system(cmd), 0);
	free(r);
}

static void decode(tring *r, const pkt *k, align_msg *m)
{
	size_t used;
	align_wire_frame f;
	assert_int_equal(align_wire_feed(r->dec, k->buf, k->len, &used, &f), 1);
	assert_int_equal(used, k->len);
	AOK(align_msg_decode(&f, m, NULL));
}

/* Deliver the oldest ring message; 0 when none is in flight. */
static int step(tring *r)
{
	pkt *k = r->ring;
	if (!k)
		return 0;
	r->ring = k->next;
	if (!r->ring)
		r->ring_tail = &r->ring;
	if (r->t[k->to].n && !r->silent[k->to]) {
		align_msg m;
		decode(r, k, &m);
		node_ring_msg(r->t[k->to].n, k->from, &m);
	}
	free(k->buf);
	free(k);
	return 1;
}

/* Deliver until the ring is quiet; how many went. */
static unsigned run(tring *r)
{
	unsigned n = 0;
	while (step(r))
		assert_true(++n < 1000000);
	return n;
}

/* Deliver until a message of type (flags: SUBMIT_END's) is next for node
 * to; 1, or 0 if the ring went quiet first. */
static int run_until(tring *r, unsigned type, unsigned flags, unsigned to)
{
	for (unsigned n = 0; r->ring; n++) {
		assert_true(n < 1000000);
		align_msg m;
		decode(r, r->ring, &m);
		if (m.type == type && r->ring->to == to &&
		    (type != ALIGN_MSG_SUBMIT_END || (m.u.end.flags & flags) == flags))
			return 1;
		step(r);
	}
	return 0;
}

/* The next message for client c, valid until the next call; 0 if none. */
static int client_next(tring *r, node_client c, align_msg *m)
{
	for (pkt **pp = &r->out; *pp; pp = &(*pp)->next) {
		pkt *k = *pp;
		if (k->cl != c)
			continue;
		*pp = k->next;
		if (!*pp)
			r->out_tail = pp;
		decode(r, k, m);
		free(r->last);
		r->last = k->buf; /* m points into it */
		free(k);
		return 1;
	}
	return 0;
}

static void say(tring *r, unsigned q, node_client c, align_msg *m)
{
	static uint32_t id = 100;
	m->id = ++id;
	assert_int_equal(node_client_msg(r->t[q].n, c, m), 0);
}

static void client_open(tring *r, unsigned q, node_client c)
{
	node_client_open(r->t[q].n, c);
	align_msg h = {.type = ALIGN_MSG_HELLO}, m;
	h.u.hello.role = ALIGN_ROLE_CLIENT;
	say(r, q, c, &h);
	assert_true(client_next(r, c, &m));
	assert_int_equal(m.type, ALIGN_MSG_HELLO);
	assert_int_equal(m.u.hello.nodes, r->p);
}

/* A request, the ring run, and its answer, which must be of type want. */
static void ask(tring *r, unsigned q, node_client c, align_msg *req, unsigned want,
                align_msg *m)
{
	say(r, q, c, req);
	run(r);
	assert_true(client_next(r, c, m));
	if (m->type != want)
		fail_msg("%s answered %s: %s", align_msg_name(req->type), align_msg_name(m->type),
		         m->type == ALIGN_MSG_ERROR ? m->u.error.text : "");
	assert_int_equal(m->id, req->id);
}

/* ------------------------------------------------------------------------
 * Operations as alignctl does them
 */
static align_volume *phantom(size_t n)
{
	align_volume *v;
	AOK(align_phantom(&v, "chiral", n, NULL));
	return v;
}

/* Rows z0 .. z0+k-1 of slices 0 .. upto-1, as alignctl sends a window of
 * z-planes. */
static void send_rows(tring *r, unsigned q, node_client c, const align_volume *v,
                      size_t upto, size_t z0, size_t k)
{
	unsigned char *buf = malloc(v->ny * k);
	assert_non_null(buf);
	for (size_t x = 0; x < upto; x++) {
		for (size_t z = 0; z < k; z++)
			for (size_t y = 0; y < v->ny; y++)
				buf[y + v->ny * z] = ((const unsigned char *)v->data)[x + v->nx * (y + v->ny * (z0 + z))];
		align_msg s = {.type = ALIGN_MSG_SLICE};
		s.u.slice.x = (uint32_t)x;
		s.u.slice.z = (uint32_t)z0;
		s.u.slice.data = buf;
		s.u.slice.len = v->ny * k;
		say(r, q, c, &s);
		run(r);
	}
	free(buf);
}

static void send_slices(tring *r, unsigned q, node_client c, const align_volume *v,
                        size_t upto)
{
	send_rows(r, q, c, v, upto, 0, v->nz);
}

static void submit_begin(tring *r, unsigned q, node_client c, const align_volume *v,
                         int partition, unsigned pad)
{
	align_msg m = {.type = ALIGN_MSG_SUBMIT_BEGIN}, a;
	m.u.submit.nx = (uint32_t)v->nx;
	m.u.submit.ny = (uint32_t)v->ny;
	m.u.submit.nz = (uint32_t)v->nz;
	m.u.submit.voxel_bytes = 1;
	m.u.submit.vtype = ALIGN_U8;
	m.u.submit.partition = (uint32_t)partition;
	m.u.submit.pad = pad;
	m.u.submit.spacing[0] = m.u.submit.spacing[1] = m.u.submit.spacing[2] = 1;
	ask(r, q, c, &m, ALIGN_MSG_REPORT, &a);
	assert_int_equal(a.u.report.op, ALIGN_OP_SUBMIT);
}

/* The whole submit; the records of its answer into rec (p of them). */
static void submit(tring *r, unsigned q, node_client c, const align_volume *v, int partition,
                   unsigned pad, align_node_report *rec)
{
	submit_begin(r, q, c, v, partition, pad);
	send_slices(r, q, c, v, v->nx);
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END}, a;
	e.u.end.slices = (uint32_t)v->nx;
	ask(r, q, c, &e, ALIGN_MSG_REPORT, &a);
	assert_int_equal(a.u.report.count, r->p);
	for (unsigned i = 0; rec && i < r->p; i++)
		align_wire_record_get(a.u.report.records + i * ALIGN_WIRE_RECORD, &rec[i]);
}

/* Align the ring to yaw; 0 and the records (CRCs of owned cells), or the
 * ERROR's code. */
static int align_to(tring *r, unsigned q, node_client c, double yaw, align_node_report *rec)
{
	align_msg m = {.type = ALIGN_MSG_ALIGN}, a;
	m.u.align.yaw = yaw;
	m.u.align.flags = ALIGN_WIRE_WANT_CRC;
	say(r, q, c, &m);
	run(r);
	assert_true(client_next(r, c, &a));
	if (a.type == ALIGN_MSG_ERROR)
		return a.u.error.code;
	assert_int_equal(a.type, ALIGN_MSG_REPORT);
	assert_int_equal(a.u.report.count, r->p);
	for (unsigned i = 0; rec && i < r->p; i++) {
		align_wire_record_get(a.u.report.records + i * ALIGN_WIRE_RECORD, &rec[i]);
		assert_int_equal(rec[i].code, 0);
	}
	return 0;
}

static void same_crcs(const align_node_report *a, const align_node_report *b, unsigned p)
{
	for (unsigned i = 0; i < p; i++) {
		assert_int_equal(a[i].index, b[i].index);
		assert_int_equal(a[i].crc, b[i].crc);
	}
}

/* Render settings (w x h, default options, a ramp) on client c. */
static void render_setup(tring *r, unsigned q, node_client c, const align_tf *tf,
                         const align_render_opts *o, unsigned w, unsigned h)
{
	size_t n = align_tf_points(tf);
	unsigned char *pts = malloc(n * ALIGN_WIRE_TF_POINT);
	assert_non_null(pts);
	align_wire_tf_put(pts, tf);
	align_msg m = {.type = ALIGN_MSG_RENDER}, a;
	m.u.render.op = ALIGN_RENDER_SETUP;
	m.u.render.w = w;
	m.u.render.h = h;
	m.u.render.zoom = 1;
	m.u.render.opts = *o;
	m.u.render.points = (uint32_t)n;
	m.u.render.tf = pts;
	ask(r, q, c, &m, ALIGN_MSG_REPORT, &a);
	free(pts);
}

/* One view: 0 with its pixels in f, or the ERROR's code. */
static int render_view(tring *r, unsigned q, node_client c, const align_view_angles *v,
                       align_frame *f)
{
	align_msg m = {.type = ALIGN_MSG_RENDER}, a;
	m.u.render.op = ALIGN_RENDER_VIEW;
	m.u.render.view = *v;
	say(r, q, c, &m);
	run(r);
	assert_true(client_next(r, c, &a));
	if (a.type == ALIGN_MSG_ERROR)
		return a.u.error.code;
	assert_int_equal(a.type, ALIGN_MSG_FRAME);
	assert_int_equal(a.u.frame.w, f->w);
	assert_int_equal(a.u.frame.h, f->h);
	assert_int_equal(a.u.frame.pixels, ALIGN_WIRE_PX_FLOAT);
	AOK(align_wire_px_get(&a, f));
	/* Tiles came the shorter way: the nodes up to half the ring to the
	 * left of the entry sent right, the others left, and the entry's
	 * links carry only those; so no link carries more than half of them. */
	unsigned right = 0, left = 0;
	for (uint32_t j = 0; j < a.u.frame.count && r->p > 1; j++) {
		align_render_report rec;
		align_wire_rrecord_get(a.u.frame.bulk + (size_t)j * ALIGN_WIRE_RREC, &rec);
		unsigned hops = (q + r->p - rec.index) % r->p, goes_right = 2 * hops <= r->p;
		if (rec.index == q) {
			assert_true(rec.tile[0] == 0 && rec.tile[1] == 0);
			continue;
		}
		assert_true(goes_right ? rec.tile[0] > 0 && rec.tile[1] == 0
		                       : rec.tile[0] == 0 && rec.tile[1] > 0);
		right += goes_right;
		left += !goes_right;
	}
	if (r->p > 1)
		assert_true(right == r->p / 2 && left == (r->p - 1) / 2);
	return 0;
}

/* The in-process pipeline's frame of the same view. */
static void local_frame(const align_volume *v, int partition, const align_tf *tf,
                        const align_render_opts *o, const align_view_angles *a, align_frame *f)
{
	align_renderer *rr;
	AOK(align_renderer_create(&rr, v, 1, partition, tf, o));
	AOK(align_renderer_threads(rr, 1));
	AOK(align_renderer_frame(rr, a, 1, f, NULL));
	align_renderer_destroy(rr);
}

static const align_view_angles views[] = {{0, 0, 0}, {30, 10, 0}, {100, -20, 15}, {225, 5, 0}};
#define NVIEWS (sizeof views / sizeof views[0])

/* ------------------------------------------------------------------------
 * Tests
 */

/* Submit, then a full turn and back: every node's owned cells are what
 * they were, bit for bit; a node's status tells the yaw. */
static void test_submit_align(void **state)
{
	(void)state;
	align_volume *v = phantom(14);
	for (unsigned p = 1; p <= 3; p++) {
		tring *r = ring_new(p);
		align_node_report r0[PMAX], ra[PMAX];
		client_open(r, 0, 1);
		submit(r, 0, 1, v, ALIGN_PART_SLAB, 1, r0);
		for (unsigned i = 0; i < p; i++) {
			assert_int_equal(r0[i].index, i);
			assert_int_equal(r0[i].nx, 14);
			assert_true(r0[i].flags & ALIGN_NODE_VOLUME);
			assert_int_equal(r0[i].volume, r0[0].volume);
		}
		AOK(align_to(r, 0, 1, 37, ra));
		int moved = 0; /* the ring did shift something */
		for (unsigned i = 0; i < p; i++) {
			assert_true(ra[i].yaw == 37);
			moved |= ra[i].crc != r0[i].crc;
		}
		assert_true(moved);
		for (double y = 90; y <= 360; y += 90)
			AOK(align_to(r, 0, 1, y, ra));
		same_crcs(r0, ra, p);
		AOK(align_to(r, 0, 1, 0, ra));
		same_crcs(r0, ra, p);
		ring_free(r);
	}
	align_volume_destroy(v);
}

/* A 12^3 phantom, a ramp, default settings and a 24 x 20 frame. */
static void render_fixture(align_volume **v, align_tf **tf, align_render_opts *o,
                           align_frame **f)
{
	*v = phantom(12);
	AOK(align_tf_ramp(tf, 0, 255));
	align_render_opts_default(o);
	AOK(align_frame_create(f, 24, 20));
}

/* Frames from the ring of p = 1..4 nodes, slab and cyclic, are the
 * in-process renderer's bit for bit. */
static void test_render_local(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	align_render_opts o;
	align_frame *want, *got;
	render_fixture(&v, &tf, &o, &want);
	o.sampling = ALIGN_SAMPLE_BILINEAR;
	AOK(align_frame_create(&got, 24, 20));
	for (int part = ALIGN_PART_SLAB; part <= ALIGN_PART_CYCLIC; part++)
		for (unsigned p = 1; p <= PMAX; p++) {
			tring *r = ring_new(p);
			client_open(r, p - 1, 7);
			submit(r, p - 1, 7, v, part, (unsigned)align_render_pad(&o), NULL);
			render_setup(r, p - 1, 7, tf, &o, 24, 20);
			for (size_t i = 0; i < NVIEWS; i++) {
				local_frame(v, part, tf, &o, &views[i], want);
				AOK(render_view(r, p - 1, 7, &views[i], got));
				if (!align_frame_equal(want, got))
					fail_msg("p %u partition %d view %zu: frame differs from --local", p,
					         part, i);
			}
			ring_free(r);
		}
	align_frame_destroy(want);
	align_frame_destroy(got);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* The next message for c: the FRAME for request id, its pixels in f. */
static void frame_for(tring *r, node_client c, uint32_t id, align_frame *f)
{
	align_msg a;
	assert_true(client_next(r, c, &a));
	if (a.type != ALIGN_MSG_FRAME)
		fail_msg("a view answered %s: %s", align_msg_name(a.type),
		         a.type == ALIGN_MSG_ERROR ? a.u.error.text : "");
	assert_int_equal(a.id, id);
	AOK(align_wire_px_get(&a, f));
}

/* A stream with a view ahead: the entry takes the next view while the
 * frame before it is being made and answers both in order, each the
 * in-process renderer's frame bit for bit, whether the view ahead needs
 * the ring or only a warp of the base image being made; a third request
 * before the first frame is a protocol error. */
static void test_render_ahead(void **state)
{
	(void)state;
	static const align_view_angles pairs[][2] = {
		{{20, 5, 0}, {20, 5, 30}},   /* then a roll: a warp of the same base */
		{{40, 0, 0}, {75, -10, 0}},  /* both round the ring */
		{{75, -10, 10}, {80, 0, 0}}, /* a warp first, then the ring */
	};
	align_volume *v = phantom(12);
	align_tf *tf;
	AOK(align_tf_ramp(&tf, 0, 255));
	align_render_opts o;
	align_render_opts_default(&o);
	align_frame *want, *got;
	AOK(align_frame_create(&want, 24, 20));
	AOK(align_frame_create(&got, 24, 20));
	for (unsigned p = 1; p <= 3; p += 2) {
		tring *r = ring_new(p);
		client_open(r, 0, 4);
		submit(r, 0, 4, v, ALIGN_PART_SLAB, (unsigned)align_render_pad(&o), NULL);
		render_setup(r, 0, 4, tf, &o, 24, 20);
		for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
			align_msg m[2] = {{.type = ALIGN_MSG_RENDER}, {.type = ALIGN_MSG_RENDER}};
			for (int k = 0; k < 2; k++) {
				m[k].u.render.op = ALIGN_RENDER_VIEW;
				m[k].u.render.view = pairs[i][k];
				say(r, 0, 4, &m[k]);
			}
			run(r);
			for (int k = 0; k < 2; k++) {
				frame_for(r, 4, m[k].id, got);
				local_frame(v, ALIGN_PART_SLAB, tf, &o, &pairs[i][k], want);
				if (!align_frame_equal(want, got))
					fail_msg("p %u pair %zu view %d: frame differs from --local", p, i, k);
			}
		}
		if (p > 1) { /* the first view is still on the ring when the others come */
			align_msg m[3] = {{.type = ALIGN_MSG_RENDER}, {.type = ALIGN_MSG_RENDER},
			                  {.type = ALIGN_MSG_RENDER}}, e;
			for (int k = 0; k < 3; k++) {
				m[k].u.render.op = ALIGN_RENDER_VIEW;
				m[k].u.render.view = (align_view_angles){100 + 10 * k, 0, 0};
				if (k < 2)
					say(r, 0, 4, &m[k]);
			}
			m[2].id = 999;
			assert_true(node_client_msg(r->t[0].n, 4, &m[2]) < 0);
			assert_true(client_next(r, 4, &e));
			assert_int_equal(e.type, ALIGN_MSG_ERROR);
			assert_int_equal(e.u.error.code, ALIGN_EPROTO);
			assert_non_null(strstr(e.u.error.text, "one view ahead"));
		}
		ring_free(r);
	}
	align_frame_destroy(want);
	align_frame_destroy(got);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Deliver ring messages until node 0 has taken a TILE: with p = 2, the
 * last of the render on the ring. */
static void run_past_tile(tring *r)
{
	assert_true(run_until(r, ALIGN_MSG_TILE, 0, 0));
	step(r);
}

/* The id of the RENDER in flight to node 1: the ring operation's seq. */
static uint32_t render_seq(tring *r)
{
	for (pkt *k = r->ring; k; k = k->next) {
		align_msg m;
		decode(r, k, &m);
		if (m.type == ALIGN_MSG_RENDER && k->to == 1)
			return m.id;
	}
	fail_msg("no RENDER in flight");
	return 0;
}

/* A frame whose tiles are in waits until its stream's next view has gone
 * round (alignd makes it while the other nodes render that view): the
 * client hears nothing yet, then the frame, bit for bit --local's, before
 * anything the next view brings (here a failure during its alignment),
 * and once the stream pauses the frame comes at once.  A client gone or a
 * node stopped while its frame waits leaves nothing behind (ASan). */
static void test_render_pending(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	align_render_opts o;
	align_frame *want, *got;
	render_fixture(&v, &tf, &o, &want);
	AOK(align_frame_create(&got, 24, 20));
	for (int ending = 0; ending < 3; ending++) {
		tring *r = ring_new(2);
		client_open(r, 0, 4);
		submit(r, 0, 4, v, ALIGN_PART_SLAB, (unsigned)align_render_pad(&o), NULL);
		render_setup(r, 0, 4, tf, &o, 24, 20);
		align_msg m[3] = {{.type = ALIGN_MSG_RENDER}, {.type = ALIGN_MSG_RENDER},
		                  {.type = ALIGN_MSG_RENDER}}, e;
		for (int k = 0; k < 3; k++) {
			m[k].u.render.op = ALIGN_RENDER_VIEW;
			m[k].u.render.view = (align_view_angles){10 + 25 * k, 5, 0};
		}
		say(r, 0, 4, &m[0]);
		say(r, 0, 4, &m[1]);
		run_past_tile(r);
		assert_false(client_next(r, 4, &e)); /* view 0's frame waits for view 1's rounds */
		if (ending == 1) { /* the client leaves */
			node_client_gone(r->t[0].n, 4);
			run(r);
			assert_false(client_next(r, 4, &e));
			client_open(r, 0, 5);
			render_setup(r, 0, 5, tf, &o, 24, 20);
			AOK(render_view(r, 0, 5, &m[2].u.render.view, got));
			local_frame(v, ALIGN_PART_SLAB, tf, &o, &m[2].u.render.view, want);
			assert_true(align_frame_equal(want, got));
		} else if (ending == 2) { /* the entry stops */
			ring_free(r);
			continue;
		}
		if (ending == 0) {
			/* View 1's frame pending too, view 2 taken; a bad ROUND fails
			 * view 2 while frame 1 waits: the client hears frame 1, then
			 * the failure. */
			assert_true(run_until(r, ALIGN_MSG_TILE, 0, 0)); /* view 1 rendered at 0 */
			frame_for(r, 4, m[0].id, got);
			local_frame(v, ALIGN_PART_SLAB, tf, &o, &m[0].u.render.view, want);
			assert_true(align_frame_equal(want, got));
			say(r, 0, 4, &m[2]);
			step(r);
			assert_false(client_next(r, 4, &e));
			align_msg bad = {.type = ALIGN_MSG_ROUND, .id = render_seq(r)};
			bad.u.round.step = 99;
			bad.u.round.round = 1;
			bad.u.round.dir = +1; /* from the right: the wrong way */
			node_ring_msg(r->t[0].n, +1, &bad);
			frame_for(r, 4, m[1].id, got);
			local_frame(v, ALIGN_PART_SLAB, tf, &o, &m[1].u.render.view, want);
			assert_true(align_frame_equal(want, got));
			assert_true(client_next(r, 4, &e));
			assert_int_equal(e.type, ALIGN_MSG_ERROR);
			assert_int_equal(e.id, m[2].id);
			run(r);
			/* The stream pauses: the next frame comes without a view after it. */
			submit(r, 0, 4, v, ALIGN_PART_SLAB, (unsigned)align_render_pad(&o), NULL);
			render_setup(r, 0, 4, tf, &o, 24, 20);
			say(r, 0, 4, &m[0]);
			run_past_tile(r);
			frame_for(r, 4, m[0].id, got);
			local_frame(v, ALIGN_PART_SLAB, tf, &o, &m[0].u.render.view, want);
			assert_true(align_frame_equal(want, got));
		}
		ring_free(r);
	}
	align_frame_destroy(want);
	align_frame_destroy(got);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* Once a stream's frames are out, the entry keeps one base image for the
 * client, not the second one its view ahead rendered into (alignd.8). */
static void test_render_pending_memory(void **state)
{
	(void)state;
	align_volume *v;
	align_tf *tf;
	align_render_opts o;
	align_frame *got;
	render_fixture(&v, &tf, &o, &got);
	for (unsigned p = 2; p <= 3; p++)
		for (int nv = 2; nv <= 3; nv++) {
			tring *r = ring_new(p);
			client_open(r, 0, 4);
			submit(r, 0, 4, v, ALIGN_PART_SLAB, (unsigned)align_render_pad(&o), NULL);
			render_setup(r, 0, 4, tf, &o, 24, 20);
			align_msg m[3];
			for (int k = 0; k < nv; k++) {
				m[k] = (align_msg){.type = ALIGN_MSG_RENDER};
				m[k].u.render.op = ALIGN_RENDER_VIEW;
				m[k].u.render.view = (align_view_angles){10 + 25 * k, 5, 0};
				if (k < 2)
					say(r, 0, 4, &m[k]);
			}
			run(r);
			frame_for(r, 4, m[0].id, got);
			if (nv == 3) {
				say(r, 0, 4, &m[2]);
				run(r);
			}
			frame_for(r, 4, m[1].id, got);
			if (nv == 3)
				frame_for(r, 4, m[2].id, got);
			const rsession *rs = node__client(r->t[0].n, 4)->rs;
			assert_non_null(rs->base);
			if (rs->spare)
				fail_msg("p %u, %d views: the stream is over, yet its entry keeps a second "
				         "base image", p, nv);
			ring_free(r);
		}
	align_frame_destroy(got);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A stream as alignctl runs one: views sent one ahead of the frame due. */
typedef struct tstream {
	node_client c;
	const align_view_angles *v;
	unsigned nv, sent, got;
	uint32_t id[8];
	align_frame *want[8];
} tstream;

static void stream_send(tring *r, tstream *s)
{
	align_msg m = {.type = ALIGN_MSG_RENDER};
	m.u.render.op = ALIGN_RENDER_VIEW;
	m.u.render.view = s->v[s->sent];
	m.id = 500 + 100 * (uint32_t)s->c + s->sent;
	if (node_client_msg(r->t[0].n, s->c, &m) < 0) {
		align_msg e;
		fail_msg("client %lu view %u refused: %s", (unsigned long)s->c, s->sent,
		         client_next(r, s->c, &e) && e.type == ALIGN_MSG_ERROR ? e.u.error.text : "");
	}
	s->id[s->sent++] = m.id;
}

/* Frames that came for s, each checked; the next view out for each. */
static void stream_take(tring *r, tstream *s, align_frame *got)
{
	align_msg a;
	while (s->got < s->sent && client_next(r, s->c, &a)) {
		if (a.type != ALIGN_MSG_FRAME)
			fail_msg("client %lu view %u answered %s: %s", (unsigned long)s->c, s->got,
			         align_msg_name(a.type), a.type == ALIGN_MSG_ERROR ? a.u.error.text : "");
		assert_int_equal(a.id, s->id[s->got]);
		AOK(align_wire_px_get(&a, got));
		if (!align_frame_equal(s->want[s->got], got))
			fail_msg("client %lu view %u: frame differs from --local", (unsigned long)s->c,
			         s->got);
		if (++s->got && s->sent < s->nv)
			stream_send(r, s);
	}
}

/* Two streams on one entry, each one view ahead as alignctl keeps it:
 * the second's first two views come while the first holds the ring, and
 * each next view while the other stream's view is on the ring or waits
 * before its own.  Every view waits its turn, and each stream gets all its
 * frames, in order, bit for bit --local's (roll-only views among them,
 * warped again from the stream's own base image).  A client that sends a
 * third view before its first frame, or a request while its views wait,
 * is refused with a protocol error and dropped, alone: the other stream
 * goes on. */
static void test_render_two_streams(void **state)
{
	(void)state;
	static const align_view_angles va[] = {{0, 0, 0}, {0, 0, 20}, {40, 10, 0}, {40, 10, -15},
	                                        {100, -20, 0}, {225, 5, 0}};
	static const align_view_angles vb[] = {{10, 5, 0}, {60, -10, 0}, {60, -10, 30},
	                                        {170, 0, 0}, {300, 20, 10}, {300, 20, 0}};
	align_volume *v;
	align_tf *tf;
	align_render_opts o;
	align_frame *got;
	render_fixture(&v, &tf, &o, &got);
	tstream s[2] = {{.c = 4, .v = va, .nv = 6}, {.c = 5, .v = vb, .nv = 6}};
	for (int k = 0; k < 2; k++)
		for (unsigned i = 0; i < s[k].nv; i++) {
			AOK(align_frame_create(&s[k].want[i], 24, 20));
			local_frame(v, ALIGN_PART_SLAB, tf, &o, &s[k].v[i], s[k].want[i]);
		}
	for (unsigned p = 1; p <= 3; p++) {
		tring *r = ring_new(p);
		for (int k = 0; k < 2; k++) {
			s[k].sent = s[k].got = 0;
			client_open(r, 0, s[k].c);
			if (k == 0)
				submit(r, 0, 4, v, ALIGN_PART_SLAB, (unsigned)align_render_pad(&o), NULL);
			render_setup(r, 0, s[k].c, tf, &o, 24, 20);
		}
		stream_send(r, &s[0]); /* its render holds the ring (p > 1) */
		stream_send(r, &s[0]);
		stream_send(r, &s[1]);
		stream_send(r, &s[1]);
		for (unsigned n = 0; s[0].got < s[0].nv || s[1].got < s[1].nv; n++) {
			assert_true(n < 100000);
			if (!step(r) && !r->out)
				fail_msg("p %u: the ring is quiet, frames %u and %u of %u are out", p,
				         s[0].got, s[1].got, s[0].nv);
			stream_take(r, &s[0], got);
			stream_take(r, &s[1], got);
		}
		assert_false(r->out != NULL);

		/* Limits: stream 0's view on the ring (or made at once with p = 1),
		 * stream 1's two views waiting; a third from stream 1, and a
		 * STATUS from a third client whose view waits, are refused. */
		client_open(r, 0, 6);
		render_setup(r, 0, 6, tf, &o, 24, 20);
		s[0].sent = s[0].got = s[1].sent = s[1].got = 0;
		s[0].nv = 1;
		s[1].nv = 2;
		stream_send(r, &s[0]);
		stream_send(r, &s[1]);
		stream_send(r, &s[1]);
		align_msg m = {.type = ALIGN_MSG_RENDER}, st = {.type = ALIGN_MSG_STATUS}, e;
		m.u.render.op = ALIGN_RENDER_VIEW;
		m.u.render.view = vb[2];
		m.id = 999;
		align_msg w = m;
		w.id = 998;
		if (p > 1) {
			assert_true(node_client_msg(r->t[0].n, 5, &m) < 0);
			assert_true(client_next(r, 5, &e));
			assert_int_equal(e.type, ALIGN_MSG_ERROR);
			assert_int_equal(e.id, 999);
			assert_int_equal(e.u.error.code, ALIGN_EPROTO);
			assert_non_null(strstr(e.u.error.text, "one view ahead"));
			node_client_gone(r->t[0].n, 5);
			s[1].sent = 0;
			AOK(node_client_msg(r->t[0].n, 6, &w));
			st.id = 997;
			assert_true(node_client_msg(r->t[0].n, 6, &st) < 0);
			assert_true(client_next(r, 6, &e));
			assert_int_equal(e.type, ALIGN_MSG_ERROR);
			assert_int_equal(e.id, 997);
			assert_non_null(strstr(e.u.error.text, "one request at a time"));
			node_client_gone(r->t[0].n, 6);
		}
		for (unsigned n = 0; s[0].got < s[0].nv || s[1].got < s[1].sent; n++) {
			assert_true(n < 100000);
			if (!step(r) && !r->out)
				fail_msg("p %u: stream 0's frame did not come after the others left", p);
			stream_take(r, &s[0], got);
			stream_take(r, &s[1], got);
		}
		s[0].nv = s[1].nv = 6;
		ring_free(r);
	}
	for (int k = 0; k < 2; k++)
		for (unsigned i = 0; i < s[k].nv; i++)
			align_frame_destroy(s[k].want[i]);
	align_frame_destroy(got);
	align_tf_destroy(tf);
	align_volume_destroy(v);
}

/* A node dies while the ring shifts: the client hears which link failed,
 * every survivor takes its volume back at yaw 0, and with the node back
 * (it too takes its volume back) the ring renders as before. */
static void test_node_lost_mid_round(void **state)
{
	(void)state;
	align_volume *v = phantom(12);
	tring *r = ring_new(3);
	align_node_report r0[PMAX], ra[PMAX];
	client_open(r, 0, 1);
	submit(r, 0, 1, v, ALIGN_PART_SLAB, 1, r0);
	align_msg m = {.type = ALIGN_MSG_ALIGN}, a;
	m.u.align.yaw = 40;
	say(r, 0, 1, &m);
	assert_true(run_until(r, ALIGN_MSG_ROUND, 0, 2));
	node_down(r, 2);
	run(r);
	assert_true(client_next(r, 1, &a));
	assert_int_equal(a.type, ALIGN_MSG_ERROR);
	assert_int_equal(a.u.error.code, ALIGN_ECONN);
	assert_non_null(strstr(a.u.error.text, "node 2 (node2)"));
	/* While it is down the ring says so. */
	assert_int_equal(align_to(r, 0, 1, 10, NULL), ALIGN_ECONN);
	node_up(r, 2);
	AOK(align_to(r, 0, 1, 0, ra));
	same_crcs(r0, ra, 3);
	AOK(align_to(r, 0, 1, 40, ra));
	ring_free(r);
	align_volume_destroy(v);
}

/* A node that stops answering (no link failure: silence) fails the
 * operation after the ring timeout, by the clock alone. */
static void test_timeout(void **state)
{
	(void)state;
	align_volume *v = phantom(12);
	tring *r = ring_new(3);
	align_node_report r0[PMAX], ra[PMAX];
	client_open(r, 0, 1);
	submit(r, 0, 1, v, ALIGN_PART_SLAB, 1, r0);
	align_msg m = {.type = ALIGN_MSG_ALIGN}, a;
	m.u.align.yaw = 60;
	say(r, 0, 1, &m);
	r->silent[1] = 1;
	run(r);
	assert_false(client_next(r, 1, &a)); /* nothing yet: it is only late */
	r->now += 4000000;
	for (unsigned q = 0; q < 3; q++)
		node_tick(r->t[q].n);
	run(r);
	assert_false(client_next(r, 1, &a));
	r->now += 2000000; /* past the 5 s timeout */
	for (unsigned q = 0; q < 3; q++)
		node_tick(r->t[q].n);
	r->silent[1] = 0;
	run(r);
	assert_true(client_next(r, 1, &a));
	assert_int_equal(a.type, ALIGN_MSG_ERROR);
	assert_int_equal(a.u.error.code, ALIGN_ETIMEDOUT);
	/* Node 1 heard the failure notice too: the ring serves again, from
	 * yaw 0 on every node. */
	AOK(align_to(r, 0, 1, 0, ra));
	same_crcs(r0, ra, 3);
	ring_free(r);
	align_volume_destroy(v);
}

/* Two clients on different entry nodes ask at once: node 0's lock runs
 * them one after the other, each sees its own yaw, none fails. */
static void test_lock(void **state)
{
	(void)state;
	align_volume *v = phantom(12);
	tring *r = ring_new(4);
	client_open(r, 0, 1);
	client_open(r, 2, 2);
	client_open(r, 3, 3);
	submit(r, 0, 1, v, ALIGN_PART_CYCLIC, 1, NULL);
	align_msg m1 = {.type = ALIGN_MSG_ALIGN}, m2 = {.type = ALIGN_MSG_ALIGN},
	          st = {.type = ALIGN_MSG_STATUS}, a;
	m1.u.align.yaw = 20;
	m2.u.align.yaw = 70;
	say(r, 2, 2, &m2);
	say(r, 0, 1, &m1);
	say(r, 3, 3, &st); /* STATUS takes no lock */
	run(r);
	int seen = 0;
	for (node_client c = 1; c <= 2; c++) {
		assert_true(client_next(r, c, &a));
		assert_int_equal(a.type, ALIGN_MSG_REPORT);
		align_node_report rec;
		for (unsigned i = 0; i < 4; i++) {
			align_wire_record_get(a.u.report.records + i * ALIGN_WIRE_RECORD, &rec);
			assert_int_equal(rec.code, 0);
			/* each op's records show its own yaw on every node */
			assert_true(rec.yaw == (c == 1 ? 20 : 70));
		}
		seen++;
	}
	assert_int_equal(seen, 2);
	assert_true(client_next(r, 3, &a));
	assert_int_equal(a.type, ALIGN_MSG_REPORT);
	assert_int_equal(a.u.report.op, ALIGN_OP_STATUS);
	/* The lock is free again: another request goes through at once. */
	align_node_report ra[PMAX];
	AOK(align_to(r, 3, 3, 0, ra));
	ring_free(r);
	align_volume_destroy(v);
}

static uint64_t volume_of(tring *r, unsigned q, node_client c)
{
	align_msg st = {.type = ALIGN_MSG_STATUS}, a;
	ask(r, q, c, &st, ALIGN_MSG_REPORT, &a);
	align_node_report rec;
	align_wire_record_get(a.u.report.records, &rec);
	for (unsigned i = 1; i < a.u.report.count; i++) {
		align_node_report o;
		align_wire_record_get(a.u.report.records + i * ALIGN_WIRE_RECORD, &o);
		if (o.volume != rec.volume)
			return 0; /* the nodes disagree */
	}
	return rec.volume;
}

/* A submit fails atomically: the client gone mid-stream, a bad slice, an
 * abandoned submit -- every node keeps the volume it held. */
/* Node q's data directory holds the kept volume's files and nothing
 * else: no prepared pair, no temporary file. */
static void only_kept(tring *r, unsigned q)
{
	DIR *d = opendir(r->t[q].dir);
	assert_non_null(d);
	for (struct dirent *e; (e = readdir(d)) != NULL;)
		if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..") &&
		    strcmp(e->d_name, "alignd.slab") && strcmp(e->d_name, "alignd.volume"))
			fail_msg("node %u left %s", q, e->d_name);
	closedir(d);
}

static void test_aborts(void **state)
{
	(void)state;
	align_volume *v = phantom(12), *w = phantom(16);
	tring *r = ring_new(3);
	align_node_report r0[PMAX], ra[PMAX];
	client_open(r, 0, 1);
	submit(r, 0, 1, v, ALIGN_PART_SLAB, 1, r0);
	uint64_t id = volume_of(r, 0, 1);
	assert_true(id != 0);

	client_open(r, 1, 2);
	submit_begin(r, 1, 2, w, ALIGN_PART_SLAB, 1);
	send_rows(r, 1, 2, w, w->nx, 0, 6); /* files begun, then abandoned */
	send_rows(r, 1, 2, w, 5, 6, 4);
	node_client_gone(r->t[1].n, 2);
	run(r);
	assert_int_equal(volume_of(r, 0, 1), id);
	for (unsigned q = 0; q < 3; q++)
		only_kept(r, q);

	client_open(r, 2, 3);
	submit_begin(r, 2, 3, w, ALIGN_PART_SLAB, 1);
	align_msg s = {.type = ALIGN_MSG_SLICE}, a;
	unsigned char junk[7] = {0};
	s.u.slice.x = 0;
	s.u.slice.data = junk;
	s.u.slice.len = sizeof junk;
	s.id = 9;
	assert_int_equal(node_client_msg(r->t[2].n, 3, &s), -1);
	run(r);
	assert_true(client_next(r, 3, &a));
	assert_int_equal(a.type, ALIGN_MSG_ERROR);
	assert_int_equal(a.u.error.code, ALIGN_EFORMAT);
	assert_int_equal(volume_of(r, 0, 1), id);

	client_open(r, 2, 4);
	submit_begin(r, 2, 4, w, ALIGN_PART_SLAB, 1);
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END};
	e.u.end.flags = ALIGN_WIRE_ABORT;
	ask(r, 2, 4, &e, ALIGN_MSG_ERROR, &a);
	assert_int_equal(a.u.error.code, ALIGN_ETRUNCATED);
	assert_int_equal(volume_of(r, 0, 1), id);
	/* The nodes' own flags from a client: refused, the volume kept. */
	static const uint32_t nodes_only[] = {ALIGN_WIRE_COMMIT, ALIGN_WIRE_PREPARE};
	for (size_t i = 0; i < 2; i++) {
		client_open(r, 2, 5 + (unsigned)i);
		submit_begin(r, 2, 5 + (unsigned)i, w, ALIGN_PART_SLAB, 1);
		send_rows(r, 2, 5 + (unsigned)i, w, w->nx, 0, w->nz);
		e.u.end.flags = nodes_only[i];
		ask(r, 2, 5 + (unsigned)i, &e, ALIGN_MSG_ERROR, &a);
		assert_int_equal(a.u.error.code, ALIGN_EPROTO);
		assert_non_null(strstr(a.u.error.text, "is for nodes"));
		assert_int_equal(volume_of(r, 0, 1), id);
	}
	AOK(align_to(r, 0, 1, 0, ra));
	same_crcs(r0, ra, 3);
	for (unsigned q = 0; q < 3; q++)
		only_kept(r, q);
	/* and after a restart */
	node_down(r, 1);
	run(r);
	node_up(r, 1);
	run(r);
	AOK(align_to(r, 0, 1, 0, ra));
	same_crcs(r0, ra, 3);
	ring_free(r);
	align_volume_destroy(v);
	align_volume_destroy(w);
}

/* A node lost in the commit pass, after the nodes before it switched to
 * the new volume and before the rest did.  See alignd(8) CAVEATS: the
 * ring then holds two volumes, says so naming both ids, and a new submit
 * brings it back. */
/* Ring r is given v, then, by client 1 at node 0, w up to the moment w's
 * COMMIT is about to reach node at; v's id. */
static uint64_t submit_to_commit(tring *r, align_volume *v, align_volume *w, unsigned at)
{
	client_open(r, 0, 1);
	submit(r, 0, 1, v, ALIGN_PART_SLAB, 1, NULL);
	uint64_t old = volume_of(r, 0, 1);
	submit_begin(r, 0, 1, w, ALIGN_PART_SLAB, 1);
	send_slices(r, 0, 1, w, w->nx);
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END};
	e.u.end.slices = (uint32_t)w->nx;
	say(r, 0, 1, &e);
	assert_true(run_until(r, ALIGN_MSG_SUBMIT_END, ALIGN_WIRE_COMMIT, at));
	return old;
}

/* rec, records of an align to yaw 10, are those of a ring of p that was
 * given w and never failed. */
static void as_never_failed(const align_node_report *rec, align_volume *w, unsigned p)
{
	align_node_report ref[PMAX];
	tring *clean = ring_new(p);
	client_open(clean, 0, 1);
	submit(clean, 0, 1, w, ALIGN_PART_SLAB, 1, NULL);
	assert_int_equal(align_to(clean, 0, 1, 10, ref), 0);
	same_crcs(rec, ref, p);
	for (unsigned i = 1; i < p; i++)
		assert_true(rec[i].volume == rec[0].volume);
	ring_free(clean);
}

/* A node lost in the commit pass: nodes 0 and 1 switch to the new volume,
 * 2 (restarted) and 3 keep it prepared.  The ring shows which volume won
 * -- an operation carrying it, or the failure notice of a node holding it
 * -- and the nodes that missed the commit take it then, without a new
 * submit.  entry: the node the client asks next (0 committed, 2 not: 3
 * took the commit from the notice of node 1, which holds it). */
static void lost_in_commit(unsigned entry)
{
	align_volume *v = phantom(12), *w = phantom(16);
	tring *r = ring_new(4);
	align_node_report rec[PMAX];
	align_msg a;
	uint64_t old = submit_to_commit(r, v, w, 2);
	node_down(r, 2);
	run(r);
	assert_true(client_next(r, 1, &a));
	assert_int_equal(a.type, ALIGN_MSG_ERROR);
	assert_int_equal(a.u.error.code, ALIGN_ECONN);
	/* A temporary file, as a crash mid-write leaves, goes at the start;
	 * the prepared pair stays, its commit perhaps only cut off. */
	char p[160];
	snprintf(p, sizeof p, "%s/alignd.slab.new.tmp", r->t[2].dir);
	FILE *f = fopen(p, "wb");
	assert_non_null(f);
	fclose(f);
	node_up(r, 2);
	assert_int_not_equal(access(p, F_OK), 0);
	snprintf(p, sizeof p, "%s/alignd.slab.new", r->t[2].dir);
	assert_int_equal(access(p, F_OK), 0);
	/* Nodes 0 and 1 switched, 2 and 3 did not: status shows it. */
	assert_int_equal(volume_of(r, 0, 1), 0);
	client_open(r, entry, 2);
	if (entry != 0) {
		/* The entry missed the commit: its ALIGN names its old volume, node 0
		 * refuses it, and the notice of node 0's failure names the one it
		 * holds, which every node that missed it takes. */
		align_msg m = {.type = ALIGN_MSG_ALIGN};
		m.u.align.yaw = 10;
		say(r, entry, 2, &m);
		run(r);
		assert_true(client_next(r, 2, &a));
		assert_int_equal(a.type, ALIGN_MSG_ERROR);
		assert_int_equal(a.u.error.code, ALIGN_EMISMATCH);
		assert_non_null(strstr(a.u.error.text, "has taken it now: try again"));
	}
	assert_int_equal(align_to(r, entry, 2, 10, rec), 0);
	uint64_t now = volume_of(r, 0, 1);
	assert_true(now != 0 && now != old && rec[0].volume == now);
	as_never_failed(rec, w, 4);
	ring_free(r);
	align_volume_destroy(v);
	align_volume_destroy(w);
}

static void test_node_lost_in_commit(void **state)
{
	(void)state;
	lost_in_commit(0);
}

static void test_node_lost_in_commit_entry(void **state)
{
	(void)state;
	lost_in_commit(2);
}

/* The origin lost in its own commit pass, on a ring of 3, with the COMMIT
 * on its way to node `at`: nodes hear of the lost link before the COMMIT
 * already sent to them (at 1: only the origin had switched; at 2: node 1
 * too), and that COMMIT, or the notice of a node that took it, still
 * switches them; the origin restarts holding the new volume. */
static void origin_lost_in_commit(unsigned at)
{
	align_volume *v = phantom(12), *w = phantom(16);
	tring *r = ring_new(3);
	align_node_report rec[PMAX];
	submit_to_commit(r, v, w, at);
	node_down(r, 0);
	run(r);
	node_up(r, 0);
	client_open(r, 1, 2);
	assert_int_equal(align_to(r, 1, 2, 10, rec), 0);
	as_never_failed(rec, w, 3);
	ring_free(r);
	align_volume_destroy(v);
	align_volume_destroy(w);
}

static void test_origin_lost_in_commit(void **state)
{
	(void)state;
	origin_lost_in_commit(1);
	origin_lost_in_commit(2);
}

/* The ring HELLO check: the node refuses the wrong neighbour, another ring
 * and a client's HELLO. */
/* The nodes save a new volume at once when its last slice has gone, not
 * one after another as the submit's REPORT comes round: each has saved
 * before the REPORT reaches it. */
static void test_prepare_at_once(void **state)
{
	(void)state;
	align_volume *v = phantom(12);
	tring *r = ring_new(4);
	client_open(r, 0, 1);
	submit_begin(r, 0, 1, v, ALIGN_PART_SLAB, 1);
	send_slices(r, 0, 1, v, v->nx);
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END}, a;
	e.u.end.slices = (uint32_t)v->nx;
	say(r, 0, 1, &e);
	for (unsigned q = 1; q < 4; q++) {
		char path[160];
		struct stat sb;
		assert_true(run_until(r, ALIGN_MSG_REPORT, 0, q));
		snprintf(path, sizeof path, "%s/alignd.slab.new", r->t[q].dir);
		if (stat(path, &sb) != 0)
			fail_msg("node %u has not saved the volume when the REPORT reaches it", q);
	}
	run(r);
	assert_true(client_next(r, 1, &a));
	assert_int_equal(a.type, ALIGN_MSG_REPORT);
	assert_int_equal(a.u.report.count, 4);
	ring_free(r);
	align_volume_destroy(v);
}

/* Each node writes its slab file as the planes fill, not all at the
 * prepare: once a window of z-planes has gone round, its rows are in
 * every node's alignd.slab.new.tmp, as they will be in the saved slab,
 * before SUBMIT_END is sent. */
static void test_files_as_slices_come(void **state)
{
	(void)state;
	align_volume *v = phantom(16);
	tring *r = ring_new(4);
	unsigned char *early[PMAX];
	size_t n[PMAX];
	char p[160];
	client_open(r, 0, 1);
	submit_begin(r, 0, 1, v, ALIGN_PART_SLAB, 1);
	send_rows(r, 0, 1, v, v->nx, 0, 5);
	for (unsigned q = 0; q < 4; q++) {
		snprintf(p, sizeof p, "%s/alignd.slab.new.tmp", r->t[q].dir);
		early[q] = tu_slurp(p, &n[q]);
		snprintf(p, sizeof p, "%s/alignd.slab.new", r->t[q].dir);
		assert_int_not_equal(access(p, F_OK), 0);
	}
	send_rows(r, 0, 1, v, v->nx, 5, 6);
	send_rows(r, 0, 1, v, v->nx, 11, 5);
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END}, a;
	e.u.end.slices = (uint32_t)v->nx;
	ask(r, 0, 1, &e, ALIGN_MSG_REPORT, &a);
	for (unsigned q = 0; q < 4; q++) {
		size_t len;
		snprintf(p, sizeof p, "%s/alignd.slab", r->t[q].dir);
		unsigned char *saved = tu_slurp(p, &len);
		size_t row = (len - 80) / 16; /* the side: 16 planes */
		assert_int_equal(n[q], 80 + 5 * row);
		assert_memory_equal(early[q] + 80, saved + 80, 5 * row);
		free(saved);
		free(early[q]);
		only_kept(r, q);
	}
	ring_free(r);
	align_volume_destroy(v);
}

/* A node that cannot save the new volume fails the submit; the ring keeps
 * the old volume, and no node keeps what it prepared of the new one: the
 * origin, which never committed it, aborts it round the ring. */
static void test_prepare_fails(void **state)
{
	(void)state;
	align_volume *v = phantom(12), *w = phantom(16);
	tring *r = ring_new(4);
	align_node_report r0[PMAX], ra[PMAX];
	align_msg a;
	char p[160];
	client_open(r, 0, 1);
	submit(r, 0, 1, v, ALIGN_PART_SLAB, 1, r0);
	uint64_t id = volume_of(r, 0, 1);
	AOK(align_to(r, 0, 1, 0, r0));
	/* Node 1's slab file cannot be made: a directory has its name (made
	 * once SUBMIT_BEGIN has cleared the way). */
	submit_begin(r, 0, 1, w, ALIGN_PART_SLAB, 1);
	snprintf(p, sizeof p, "%s/alignd.slab.new.tmp", r->t[1].dir);
	assert_int_equal(mkdir(p, 0700), 0);
	send_slices(r, 0, 1, w, w->nx);
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END};
	e.u.end.slices = (uint32_t)w->nx;
	say(r, 0, 1, &e);
	run(r);
	assert_true(client_next(r, 1, &a));
	assert_int_equal(a.type, ALIGN_MSG_ERROR);
	if (!strstr(a.u.error.text, "node 1: cannot save the new volume"))
		fail_msg("the error does not name node 1's save: %s", a.u.error.text);
	assert_int_equal(volume_of(r, 0, 1), id);
	AOK(align_to(r, 0, 1, 0, ra));
	same_crcs(r0, ra, 4);
	for (unsigned q = 0; q < 4; q++)
		only_kept(r, q);
	ring_free(r);
	align_volume_destroy(v);
	align_volume_destroy(w);
}

static void test_hello(void **state)
{
	(void)state;
	tring *r = ring_new(3);
	align_msg h;
	char why[160];
	node_hello(r->t[1].n, &h);
	assert_int_equal(node_hello_ok(r->t[2].n, -1, &h, why, sizeof why), 1);
	assert_int_equal(node_hello_ok(r->t[0].n, -1, &h, why, sizeof why), 0);
	assert_non_null(strstr(why, "peer is node 1, expected node 2"));
	h.u.hello.ring ^= 1;
	assert_int_equal(node_hello_ok(r->t[2].n, -1, &h, why, sizeof why), 0);
	assert_non_null(strstr(why, "ring mismatch"));
	node_hello(r->t[1].n, &h);
	h.u.hello.role = ALIGN_ROLE_CLIENT;
	assert_int_equal(node_hello_ok(r->t[2].n, -1, &h, why, sizeof why), 0);
	h.type = ALIGN_MSG_STATUS;
	assert_int_equal(node_hello_ok(r->t[2].n, -1, &h, why, sizeof why), 0);
	assert_non_null(strstr(why, "expected a node's HELLO"));
	ring_free(r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_prepare_at_once),
		cmocka_unit_test(test_files_as_slices_come),
		cmocka_unit_test(test_prepare_fails),
		cmocka_unit_test(test_hello),
		cmocka_unit_test(test_submit_align),
		cmocka_unit_test(test_render_local),
		cmocka_unit_test(test_render_ahead),
		cmocka_unit_test(test_render_pending),
		cmocka_unit_test(test_render_pending_memory),
		cmocka_unit_test(test_render_two_streams),
		cmocka_unit_test(test_node_lost_mid_round),
		cmocka_unit_test(test_timeout),
		cmocka_unit_test(test_lock),
		cmocka_unit_test(test_aborts),
		cmocka_unit_test(test_node_lost_in_commit),
		cmocka_unit_test(test_node_lost_in_commit_entry),
		cmocka_unit_test(test_origin_lost_in_commit),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
