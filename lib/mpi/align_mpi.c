/*
 * libalign_mpi (align_mpi.h): alignd's node core (daemon/node*.c) with MPI
 * as its transport.  Each rank runs one node; a ring message in direction
 * +1 goes to rank r+1 with tag TAG_RIGHT, -1 to rank r-1 with TAG_LEFT
 * (two tags, so that on a ring of two, where both neighbours are one rank,
 * the receiver still knows from which side it came).  The root is also
 * the node's one client: its requests go in as node_client_msg calls and
 * the node's answers come back through io client_send, encoded as on a
 * socket.  A collective call runs the progress loop on every rank --
 * completing sends, receiving and delivering ring messages -- until the
 * root has its answer; an MPI_Ibarrier that the root enters then lets
 * every rank leave, and the root's result is broadcast.  Messages still in
 * flight then (a lock release) wait in MPI until the next call.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "align_mpi.h"
#include "node.h"
#include "wire.h"
#include "wire_stats.h"

#define TAG_RIGHT 0x414c
#define TAG_LEFT 0x414d
#define CLIENT 1

typedef struct sendreq {
	struct sendreq *next;
	MPI_Request req;
	unsigned char *buf;
	size_t len;
	int dir;
} sendreq;

typedef struct reply {
	struct reply *next;
	unsigned char *buf;
	size_t len;
} reply;

struct align_mpi {
	MPI_Comm comm;
	int rank, size, root;
	node *n;
	sendreq *sends;
	size_t backlog[2];
	uint64_t bytes[2];
	reply *replies, **rtail;
	align_wire_decoder *dec;
	unsigned char *held;  /* the buffer of the reply last decoded */
	uint32_t next_id;
	uint64_t seed;
	char *names;          /* "rank q", 16 bytes each */
	int failed;           /* MPI itself failed: the ring is unusable */
	align_frame_stats last; /* the last frame's, on the root */
	char err[320];
};

/* ------------------------------------------------------------------------
 * node_io over MPI
 */
static int io_ring_send(void *ctx, int dir, unsigned char *buf, size_t len)
{
	align_mpi *m = ctx;
	sendreq *s = malloc(sizeof *s);
	int to = (m->rank + (dir > 0 ? 1 : m->size - 1)) % m->size;
	if (!s || len > (size_t)0x7fffffff ||
	    MPI_Isend(buf, (int)len, MPI_BYTE, to, dir > 0 ? TAG_RIGHT : TAG_LEFT, m->comm,
	              &s->req) != MPI_SUCCESS) {
		free(s);
		free(buf);
		return -1;
	}
	s->buf = buf;
	s->len = len;
	s->dir = dir;
	s->next = m->sends;
	m->sends = s;
	m->backlog[dir > 0 ? 0 : 1] += len;
	m->bytes[dir > 0 ? 0 : 1] += len;
	return 0;
}

static int io_client_send(void *ctx, node_client c, unsigned char *buf, size_t len)
{
	align_mpi *m = ctx;
	reply *r = malloc(sizeof *r);
	(void)c;
	if (!r) {
		free(buf);
		return -1;
	}
	*r = (reply){NULL, buf, len};
	*m->rtail = r;
	m->rtail = &r->next;
	return 0;
}

static void io_client_close(void *ctx, node_client c) { (void)ctx; (void)c; }
static void io_hold(void *ctx, node_client c, int on) { (void)ctx; (void)c; (void)on; }

static size_t io_backlog(void *ctx, int dir)
{
	return ((align_mpi *)ctx)->backlog[dir > 0 ? 0 : 1];
}

static uint64_t io_now(void *ctx)
{
	(void)ctx;
	return (uint64_t)(MPI_Wtime() * 1e6);
}

/* Volume ids need only differ between the volumes one ring holds in turn. */
static int io_random(void *ctx, void *buf, size_t n)
{
	align_mpi *m = ctx;
	for (size_t i = 0; i < n; i++) {
		m->seed = m->seed * 6364136223846793005ull + 1442695040888963407ull;
		((unsigned char *)buf)[i] = (unsigned char)(m->seed >> 56);
	}
	return 0;
}

/* The library never prints: a node's warnings become the error text. */
static void io_log(void *ctx, int level, const char *text)
{
	align_mpi *m = ctx;
	if (level == NODE_LOG_WARN)
		snprintf(m->err, sizeof m->err, "%s", text);
}

/* Messages name nodes by rank: "node 2 (rank 2)". */
static const char *io_peer(void *ctx, unsigned q)
{
	align_mpi *m = ctx;
	return q < (unsigned)m->size ? m->names + 16 * (size_t)q : NULL;
}

/* ------------------------------------------------------------------------
 * Progress
 */
static void reap(align_mpi *m)
{
	for (sendreq **pp = &m->sends; *pp;) {
		sendreq *s = *pp;
		int done = 0;
		if (MPI_Test(&s->req, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS)
			m->failed = 1;
		if (!done) {
			pp = &s->next;
			continue;
		}
		*pp = s->next;
		m->backlog[s->dir > 0 ? 0 : 1] -= s->len;
		free(s->buf);
		free(s);
	}
}

/* Deliver every ring message that has arrived. */
static void progress(align_mpi *m)
{
	reap(m);
	for (;;) {
		int flag = 0, count;
		MPI_Status st;
		if (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, m->comm, &flag, &st) != MPI_SUCCESS) {
			m->failed = 1;
			return;
		}
		if (!flag || (st.MPI_TAG != TAG_RIGHT && st.MPI_TAG != TAG_LEFT))
			return;
		MPI_Get_count(&st, MPI_BYTE, &count);
		unsigned char *buf = malloc(count > 0 ? (size_t)count : 1);
		if (!buf || MPI_Recv(buf, count, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, m->comm,
		                     MPI_STATUS_IGNORE) != MPI_SUCCESS) {
			free(buf);
			m->failed = 1;
			return;
		}
		size_t used;
		align_wire_frame f;
		align_msg msg;
		if (align_wire_feed(m->dec, buf, (size_t)count, &used, &f) == 1 &&
		    align_msg_decode(&f, &msg, NULL) == 0)
			node_ring_msg(m->n, st.MPI_TAG == TAG_RIGHT ? -1 : +1, &msg);
		else
			m->failed = 1; /* our own encoder made it: MPI lost bytes */
		free(buf);
	}
}

/* The root's next answer from its node, decoded; 0 if none yet. */
static int next_reply(align_mpi *m, align_msg *msg)
{
	reply *r = m->replies;
	if (!r)
		return 0;
	m->replies = r->next;
	if (!m->replies)
		m->rtail = &m->replies;
	free(m->held);
	m->held = r->buf;
	size_t used;
	align_wire_frame f;
	int rc = align_wire_feed(m->dec, r->buf, r->len, &used, &f) == 1 ?
	         align_msg_decode(&f, msg, NULL) : ALIGN_EPROTO;
	free(r);
	return rc ? rc : 1;
}

/* The root's client of its node: open, and greeted. */
static void client_hello(align_mpi *m)
{
	node_client_open(m->n, CLIENT);
	align_msg h = {.type = ALIGN_MSG_HELLO}, a;
	h.u.hello.role = ALIGN_ROLE_CLIENT;
	node_client_msg(m->n, CLIENT, &h);
	next_reply(m, &a);
}

/* The node refused req and dropped its client, as alignd hangs up on one:
 * the code and text of the ERROR it queued, and a new client in its place,
 * so that the ring stays usable (libalign_mpi(3)). */
static int refused(align_mpi *m)
{
	int rc = ALIGN_EPROTO;
	align_msg a;
	for (int got; (got = next_reply(m, &a)) != 0;)
		if (got > 0 && a.type == ALIGN_MSG_ERROR) {
			rc = a.u.error.code < 0 ? a.u.error.code : ALIGN_EPROTO;
			snprintf(m->err, sizeof m->err, "%s", a.u.error.text);
		}
	node_client_gone(m->n, CLIENT);
	client_hello(m);
	return rc;
}

/*
 * One collective step.  The root hands its node req (NULL: nothing) and,
 * if want is not 0, runs until an answer of type want or an ERROR comes,
 * into *ans.  Returns the root's code on every rank.
 */
static int collective(align_mpi *m, const align_msg *req, unsigned want, align_msg *ans)
{
	int rc = 0, entered = 0, done = 0;
	MPI_Request bar = MPI_REQUEST_NULL;
	if (m->rank == m->root && req) {
		align_msg r = *req;
		r.id = ++m->next_id;
		m->err[0] = '\0';
		if (node_client_msg(m->n, CLIENT, &r) < 0)
			rc = refused(m);
	}
	if (m->rank != m->root || !want || rc) {
		MPI_Ibarrier(m->comm, &bar);
		entered = 1;
	}
	while (!done) {
		progress(m);
		if (m->failed) {
			rc = ALIGN_ECONN;
			snprintf(m->err, sizeof m->err, "MPI failed on rank %d", m->rank);
			/* Wait for the others all the same: a collective ends together. */
		}
		if (!entered) {
			int got = next_reply(m, ans);
			if (got < 0 || m->failed) {
				rc = got < 0 ? got : rc;
			} else if (got && ans->type == ALIGN_MSG_ERROR) {
				rc = ans->u.error.code < 0 ? ans->u.error.code : ALIGN_EPROTO;
				snprintf(m->err, sizeof m->err, "%s", ans->u.error.text);
			} else if (got && ans->type != want) {
				continue; /* not ours (an answer that came late) */
			} else if (!got) {
				continue;
			}
			MPI_Ibarrier(m->comm, &bar);
			entered = 1;
		}
		if (MPI_Test(&bar, &done, MPI_STATUS_IGNORE) != MPI_SUCCESS)
			return ALIGN_ECONN;
	}
	MPI_Bcast(&rc, 1, MPI_INT, m->root, m->comm);
	return rc;
}

/* ------------------------------------------------------------------------
 * The interface
 */
int align_mpi_create(align_mpi **out, MPI_Comm comm, int root)
{
	int size, rank, ok = 1, all;
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (MPI_Comm_size(comm, &size) != MPI_SUCCESS || MPI_Comm_rank(comm, &rank) != MPI_SUCCESS)
		return ALIGN_ECONN;
	if (root < 0 || root >= size)
		return ALIGN_EINVAL;
	align_mpi *m = calloc(1, sizeof *m);
	if (!m || MPI_Comm_dup(comm, &m->comm) != MPI_SUCCESS) {
		free(m);
		ok = 0;
	}
	if (ok) {
		m->rank = rank;
		m->size = size;
		m->root = root;
		m->rtail = &m->replies;
		if ((m->names = malloc(16 * (size_t)size)) != NULL)
			for (int q = 0; q < size; q++)
				snprintf(m->names + 16 * (size_t)q, 16, "rank %d", q);
		m->seed = (uint64_t)(MPI_Wtime() * 1e9) ^ 0x9e3779b97f4a7c15ull;
		node_params pr = {.index = (unsigned)rank, .nodes = (unsigned)size, .ring_id = 0x4d5049,
		                  .timeout = 60, .max_message = (size_t)1 << 30,
		                  .max_volume = (size_t)-1 / 2, .max_frame_pixels = (size_t)1 << 28,
		                  .compress_min = 0, .name = "libalign_mpi"};
		node_io io = {.ctx = m, .ring_send = io_ring_send, .client_send = io_client_send,
		              .client_close = io_client_close, .ring_backlog = io_backlog,
		              .hold = io_hold, .now_us = io_now, .random = io_random, .log = io_log,
		              .peer_name = io_peer};
		ok = m->names && align_wire_decoder_create(&m->dec, ALIGN_WIRE_MAX) == 0 &&
		     node_create(&m->n, &pr, &io, NULL) == 0;
	}
	MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, comm);
	if (!all) {
		align_mpi_destroy(m); /* a rank that failed still enters no collective */
		return ALIGN_ENOMEM;
	}
	if (size > 1) {
		node_link(m->n, +1, 1);
		node_link(m->n, -1, 1);
	}
	if (rank == root)
		client_hello(m);
	*out = m;
	return 0;
}

void align_mpi_destroy(align_mpi *m)
{
	if (!m)
		return;
	if (m->n && !m->failed) {
		/* A STATUS round the ring follows every message still on its way
		 * right, so none is left unreceived. */
		align_msg st = {.type = ALIGN_MSG_STATUS}, a;
		collective(m, &st, ALIGN_MSG_REPORT, &a);
	}
	while (m->sends) {
		sendreq *s = m->sends;
		MPI_Wait(&s->req, MPI_STATUS_IGNORE);
		m->sends = s->next;
		free(s->buf);
		free(s);
	}
	node_destroy(m->n);
	while (m->replies) {
		reply *r = m->replies;
		m->replies = r->next;
		free(r->buf);
		free(r);
	}
	free(m->held);
	free(m->names);
	align_wire_decoder_destroy(m->dec);
	if (m->comm != MPI_COMM_NULL && m->comm)
		MPI_Comm_free(&m->comm);
	free(m);
}

const char *align_mpi_error(const align_mpi *m)
{
	return m ? m->err : "";
}

void align_mpi_stats(const align_mpi *m, align_frame_stats *st)
{
	if (m)
		*st = m->last;
	else
		memset(st, 0, sizeof *st);
}

void align_mpi_bytes(const align_mpi *m, uint64_t bytes[2])
{
	bytes[0] = m ? m->bytes[0] : 0;
	bytes[1] = m ? m->bytes[1] : 0;
}

int align_mpi_distribute(align_mpi *m, const align_volume *v, int partition, unsigned pad)
{
	if (!m)
		return ALIGN_EINVAL;
	int rc = 0;
	align_msg b = {.type = ALIGN_MSG_SUBMIT_BEGIN}, a;
	size_t vb = 0;
	if (m->rank == m->root) {
		vb = v ? align_type_size(v->type) : 0;
		if (!vb)
			rc = ALIGN_EINVAL;
		else {
			b.u.submit.nx = (uint32_t)v->nx;
			b.u.submit.ny = (uint32_t)v->ny;
			b.u.submit.nz = (uint32_t)v->nz;
			b.u.submit.voxel_bytes = (uint32_t)vb;
			b.u.submit.vtype = (uint32_t)v->type;
			b.u.submit.partition = (uint32_t)partition;
			b.u.submit.pad = pad;
			b.u.submit.spacing[0] = v->sx;
			b.u.submit.spacing[1] = v->sy;
			b.u.submit.spacing[2] = v->sz;
		}
	}
	MPI_Bcast(&rc, 1, MPI_INT, m->root, m->comm);
	if (rc)
		return rc;
	if ((rc = collective(m, &b, ALIGN_MSG_REPORT, &a)) != 0)
		return rc;
	/* Slices one at a time, each a collective step: the ring forwards
	 * it while the root reads the next. */
	unsigned long nx = m->rank == m->root ? (unsigned long)v->nx : 0;
	MPI_Bcast(&nx, 1, MPI_UNSIGNED_LONG, m->root, m->comm);
	unsigned char *buf = NULL;
	if (m->rank == m->root && !(buf = malloc(v->ny * v->nz * vb)))
		rc = ALIGN_ENOMEM;
	MPI_Bcast(&rc, 1, MPI_INT, m->root, m->comm);
	for (size_t x = 0; x < nx && !rc; x++) {
		align_msg s = {.type = ALIGN_MSG_SLICE};
		if (m->rank == m->root) {
			const unsigned char *d = v->data;
			for (size_t z = 0; z < v->nz; z++)
				for (size_t y = 0; y < v->ny; y++)
					memcpy(buf + (y + v->ny * z) * vb, d + (x + v->nx * (y + v->ny * z)) * vb, vb);
			s.u.slice.x = (uint32_t)x;
			s.u.slice.data = buf;
			s.u.slice.len = v->ny * v->nz * vb;
		}
		rc = collective(m, &s, 0, &a);
	}
	free(buf);
	if (rc)
		return rc;
	align_msg e = {.type = ALIGN_MSG_SUBMIT_END};
	e.u.end.slices = (uint32_t)nx;
	return collective(m, &e, ALIGN_MSG_REPORT, &a);
}

/* Slice x (y fastest) of a rank's local array of count slices, x fastest. */
static void local_slice(const unsigned char *local, size_t i, size_t count, size_t ny,
                        size_t nz, size_t vb, unsigned char *out)
{
	for (size_t z = 0; z < nz; z++)
		for (size_t y = 0; y < ny; y++)
			memcpy(out + (y + ny * z) * vb, local + (i + count * (y + ny * z)) * vb, vb);
}

int align_mpi_register(align_mpi *m, size_t nx, size_t ny, size_t nz, int type,
                       const double spacing[3], int partition, unsigned pad,
                       const void *local, size_t local_bytes)
{
	if (!m)
		return ALIGN_EINVAL;
	size_t vb = align_type_size(type);
	align_layout_desc d = {nx, ny, nz, vb, (unsigned)m->size, partition, pad};
	align_layout *l = NULL;
	align_slab *s = NULL;
	int rc = vb ? align_layout_create(&l, &d) : ALIGN_EINVAL;
	if (!rc)
		rc = align_slab_create(&s, l, (unsigned)m->rank);
	/* Which x this rank owns (local index), and which it holds. */
	size_t side = l ? align_layout_side(l) : 0, count = 0, slice = ny * nz * vb;
	size_t *index = rc ? NULL : calloc(nx, sizeof *index);
	unsigned char *buf = rc ? NULL : malloc(slice ? slice : 1);
	if (!rc && (!index || !buf))
		rc = ALIGN_ENOMEM;
	for (size_t x = 0; !rc && x < nx; x++)
		if (align_layout_owner(l, x) == (unsigned)m->rank)
			index[x] = count++;
	if (!rc && (local_bytes != count * slice || (count && !local)))
		rc = ALIGN_EINVAL;
	int all;
	MPI_Allreduce(&rc, &all, 1, MPI_INT, MPI_MIN, m->comm);
	if (all) {
		rc = rc ? rc : all;
		goto out;
	}
	align_slab_reset(s);
	/* Own slices in place; then each x a neighbour's pads show goes from
	 * its owner to every rank holding it -- ring neighbours, never the
	 * root.  Every rank walks the same x in the same order. */
	for (size_t x = 0; x < nx && !rc; x++) {
		unsigned o = align_layout_owner(l, x);
		int mine = o == (unsigned)m->rank;
		if (mine) {
			local_slice(local, index[x], count, ny, nz, vb, buf);
			rc = align_slab_load_slice(s, x, buf, slice);
		}
		for (long k = -(long)pad; k <= (long)pad && !rc; k++) {
			if (k == 0)
				continue;
			/* The owner of the slot x is a pad of, seen from x. */
			unsigned h = align_layout_owner(l, (x + side + (size_t)(k + (long)side)) % side);
			if (h == o)
				continue;
			if (mine)
				MPI_Send(buf, (int)slice, MPI_BYTE, (int)h, (int)(x & 0x3fff), m->comm);
			else if (h == (unsigned)m->rank) {
				MPI_Recv(buf, (int)slice, MPI_BYTE, (int)o, (int)(x & 0x3fff), m->comm,
				         MPI_STATUS_IGNORE);
				rc = align_slab_load_slice(s, x, buf, slice);
			}
		}
	}
	/* One id for the volume, the root's. */
	uint64_t id = 0;
	if (m->rank == m->root)
		while (!id)
			io_random(m, &id, sizeof id);
	MPI_Bcast(&id, 1, MPI_UINT64_T, m->root, m->comm);
	align_volume info = {.nx = nx, .ny = ny, .nz = nz, .type = type,
	                     .sx = spacing ? spacing[0] : 1, .sy = spacing ? spacing[1] : 1,
	                     .sz = spacing ? spacing[2] : 1};
	if (!rc) {
		rc = node_adopt(m->n, l, s, &info, id);
		l = NULL;
		s = NULL;
	}
	MPI_Allreduce(&rc, &all, 1, MPI_INT, MPI_MIN, m->comm);
	rc = all;
out:
	free(index);
	free(buf);
	align_slab_destroy(s);
	align_layout_destroy(l);
	return rc;
}

int align_mpi_settings(align_mpi *m, const align_tf *tf, const align_render_opts *o,
                       size_t w, size_t h, double zoom)
{
	if (!m)
		return ALIGN_EINVAL;
	align_msg r = {.type = ALIGN_MSG_RENDER}, a;
	unsigned char *pts = NULL;
	int rc = 0;
	if (m->rank == m->root) {
		size_t n = tf && o ? align_tf_points(tf) : 0;
		if (!n || w > UINT32_MAX || h > UINT32_MAX || !(pts = malloc(n * ALIGN_WIRE_TF_POINT)))
			rc = n ? ALIGN_ENOMEM : ALIGN_EINVAL;
		else {
			align_wire_tf_put(pts, tf);
			r.u.render.op = ALIGN_RENDER_SETUP;
			r.u.render.w = (uint32_t)w;
			r.u.render.h = (uint32_t)h;
			r.u.render.zoom = zoom;
			r.u.render.opts = *o;
			r.u.render.points = (uint32_t)n;
			r.u.render.tf = pts;
		}
	}
	MPI_Bcast(&rc, 1, MPI_INT, m->root, m->comm);
	if (!rc)
		rc = collective(m, &r, ALIGN_MSG_REPORT, &a);
	free(pts);
	return rc;
}

int align_mpi_render(align_mpi *m, const align_view_angles *view, align_frame *f)
{
	if (!m)
		return ALIGN_EINVAL;
	align_msg r = {.type = ALIGN_MSG_RENDER}, a;
	int rc = 0;
	if (m->rank == m->root) {
		if (!view || !f)
			rc = ALIGN_EINVAL;
		r.u.render.op = ALIGN_RENDER_VIEW;
		if (view)
			r.u.render.view = *view;
	}
	MPI_Bcast(&rc, 1, MPI_INT, m->root, m->comm);
	memset(&m->last, 0, sizeof m->last);
	if (rc || (rc = collective(m, &r, ALIGN_MSG_FRAME, &a)) != 0)
		return rc;
	if (m->rank == m->root) {
		align_wire_frame_stats(&a, &m->last);
		if (a.u.frame.w != f->w || a.u.frame.h != f->h)
			rc = ALIGN_EMISMATCH;
		else
			rc = align_wire_px_get(&a, f);
	}
	MPI_Bcast(&rc, 1, MPI_INT, m->root, m->comm);
	return rc;
}
