/*
 * The whole pipeline in one process (align/render.h, align_renderer): p
 * simulated PUs, and per frame only the stages its changes call for.  The
 * alignment depends on yaw alone, the base-plane image on yaw, pitch, the
 * options and the transfer function, the frame on all of those plus roll,
 * zoom and size -- so a change of roll re-warps and nothing more.
 */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>
#include <string.h>
#include <time.h>
#include "internal.h"

struct align_renderer {
	const align_volume *vol;
	const align_tf *tf;
	align_render_opts o;
	align_layout *l;
	align_dvol *d;
	align_base *base;       /* also what a frame that changes nothing is warped from */
	align_stages st;
	unsigned threads;       /* 0: one per online processor */
	align__vsum *vs;        /* the volume's row ranges, for the skip tables */
	align__tflut *lut;      /* the frames' table, retimed per frame; NULL: none yet */
	align__pool *pool;      /* pool_t - 1 workers, kept between frames; NULL: none yet */
	unsigned pool_t;
};

/*
 * Work for the render threads: the owned slots of every PU in a row,
 * taken in chunks from a shared position so that fast threads take more.
 * Each chunk is one call of the ray loop, which sets up and summarizes a
 * chunk's neighbour columns afresh, so chunks are as large as balance
 * allows: a share of what is left (guided scheduling), never less than
 * MIN_CHUNK slots, never across two PUs, and the whole rest on one thread.
 */
#define MIN_CHUNK 2

typedef struct job {
	align_renderer *r;
	const align__tflut *lut;
	const size_t *start;    /* PU q's slots are positions start[q] .. start[q+1] */
	atomic_int *pays;       /* per PU, whether its pass's skip tables pay (-1: not known) */
	unsigned p, threads;
	atomic_size_t next;
	atomic_int rc;
	pthread_mutex_t lock;
	align_render_stats st;
} job;

/* Take the next chunk: PU *q's owned slots [*h0, *h1); 0 when none is left. */
static int take(job *j, unsigned *q, size_t *h0, size_t *h1)
{
	size_t total = j->start[j->p], c = atomic_load(&j->next), end;
	do {
		if (c >= total)
			return 0;
		/* The PU holding position c: the last with start <= c. */
		unsigned lo = 0, hi = j->p - 1;
		while (lo < hi) {
			unsigned mid = lo + (hi - lo + 1) / 2;
			if (j->start[mid] <= c)
				lo = mid;
			else
				hi = mid - 1;
		}
		*q = lo;
		size_t left = total - c, k = j->threads > 1 ? left / (2 * j->threads) : left;
		k = k < MIN_CHUNK ? MIN_CHUNK : k;
		end = c + k < j->start[lo + 1] ? c + k : j->start[lo + 1];
	} while (!atomic_compare_exchange_weak(&j->next, &c, end));
	*h0 = c - j->start[*q];
	*h1 = end - j->start[*q];
	return 1;
}

static void *render_worker(void *arg)
{
	job *j = arg;
	align_renderer *r = j->r;
	align_render_stats st = {0, 0, 0, 0};
	unsigned q;
	size_t h0, h1;
	while (!atomic_load(&j->rc) && take(j, &q, &h0, &h1)) {
		int rc = align__render_slots(align_dvol_slab_c(r->d, q), r->vol, r->tf, j->lut, r->vs,
		                             &r->o, r->base, h0, h1, &j->pays[q], &st);
		if (rc)
			atomic_store(&j->rc, rc);
	}
	pthread_mutex_lock(&j->lock);
	align__render_stats_add(&j->st, &st);
	pthread_mutex_unlock(&j->lock);
	return NULL;
}

/* The renderer's threads: 0 asks for one per online processor. */
static unsigned threads_of(const align_renderer *r)
{
	if (r->threads)
		return r->threads;
	long cpus = sysconf(_SC_NPROCESSORS_ONLN);
	return cpus > 0 && cpus < 64 ? (unsigned)cpus : 1;
}

/* fn(arg) on t threads, this one among them, from the renderer's pool
 * (made again when t changes): workers take their work from arg, so
 * fewer threads (some failing to start) only slow it. */
static void run_on(align_renderer *r, unsigned t, void *(*fn)(void *), void *arg)
{
	if (t <= 1) {
		fn(arg);
		return;
	}
	if (r->pool && r->pool_t != t) {
		align__pool_destroy(r->pool);
		r->pool = NULL;
	}
	if (!r->pool && align__pool_create(&r->pool, t - 1) == 0)
		r->pool_t = t;
	align__pool_run(r->pool, fn, arg);
}

/* The warp's rows in chunks of WARP_ROWS, taken from a shared position:
 * each row depends on its index alone (align__warp_rows). */
#define WARP_ROWS 16

typedef struct warp_job {
	const align__warp_map *m;
	const align_base *b;
	align_frame *f;
	atomic_size_t next;
} warp_job;

static void *warp_worker(void *arg)
{
	warp_job *j = arg;
	for (;;) {
		size_t j0 = atomic_fetch_add(&j->next, WARP_ROWS);
		if (j0 >= j->f->h)
			return NULL;
		size_t j1 = j0 + WARP_ROWS < j->f->h ? j0 + WARP_ROWS : j->f->h;
		align__warp_rows(j->m, j->b, j->f, j0, j1);
	}
}

/* align_warp() on the renderer's threads. */
static int warp_all(align_renderer *r, const align_view_angles *view, double zoom,
                    align_frame *f)
{
	align__warp_map m;
	int rc = align__warp_setup(r->base, view, zoom, f, &m);
	if (rc)
		return rc;
	warp_job j = {.m = &m, .b = r->base, .f = f};
	atomic_init(&j.next, 0);
	unsigned t = threads_of(r);
	run_on(r, (f->h + WARP_ROWS - 1) / WARP_ROWS < t ? 1 : t, warp_worker, &j);
	return 0;
}

/* Render every PU's rays into r->base on the renderer's threads. */
static int render_all(align_renderer *r, align_render_stats *st)
{
	unsigned p = align_layout_desc_of(r->l)->nodes;
	/* The PUs' first positions, then their atomic_int memos. */
	size_t *start = malloc((p + 1) * sizeof *start + p * sizeof(atomic_int));
	if (!start)
		return ALIGN_ENOMEM;
	int rc = r->lut ? align__tflut_retime(r->lut, &r->o, &r->base->g)
	                : align__tflut_create(&r->lut, r->tf, &r->o, &r->base->g);
	const align__tflut *lut = r->lut;
	if (rc == 0 && r->vs && r->o.skip_empty)
		rc = align__vsum_prepare(r->vs, lut, r->base->g.sector);
	if (rc) {
		free(start);
		return rc;
	}
	atomic_int *pays = (atomic_int *)(void *)(start + p + 1);
	start[0] = 0;
	for (unsigned q = 0; q < p; q++) {
		start[q + 1] = start[q] + align_layout_owned(r->l, q);
		atomic_init(&pays[q], -1);
	}
	unsigned t = threads_of(r);
	job j;
	j.r = r;
	j.lut = lut;
	j.start = start;
	j.pays = pays;
	j.p = p;
	j.threads = t;
	atomic_init(&j.next, 0);
	atomic_init(&j.rc, 0);
	memset(&j.st, 0, sizeof j.st);
	pthread_mutex_init(&j.lock, NULL);
	run_on(r, t, render_worker, &j);
	pthread_mutex_destroy(&j.lock);
	free(start);
	align__render_stats_add(st, &j.st);
	return atomic_load(&j.rc);
}

int align_renderer_threads(align_renderer *r, unsigned threads)
{
	if (!r || threads > 64)
		return ALIGN_EINVAL;
	r->threads = threads;
	return 0;
}

void align_stages_reset(align_stages *s)
{
	if (s)
		memset(s, 0, sizeof *s);
}

unsigned align_stages_need(const align_stages *s, const align_base_geom *g,
                           const align_view_angles *view, double zoom, size_t w, size_t h)
{
	unsigned need = 0;
	if (!s->aligned || g->yaw_index != s->yaw_index)
		need |= ALIGN_STAGE_ALIGN;
	if (!s->have_base || s->dirty || view->yaw != s->bview.yaw || view->pitch != s->bview.pitch)
		need |= ALIGN_STAGE_RENDER;
	if ((need & ALIGN_STAGE_RENDER) || !s->have_frame || memcmp(view, &s->fview, sizeof *view) ||
	    zoom != s->fzoom || w != s->fw || h != s->fh)
		need |= ALIGN_STAGE_WARP;
	return need;
}

void align_stages_done(align_stages *s, unsigned stage, const align_base_geom *g,
                       const align_view_angles *view, double zoom, size_t w, size_t h)
{
	if (stage & ALIGN_STAGE_ALIGN) {
		s->aligned = 1;
		s->yaw_index = g->yaw_index;
	}
	if (stage & ALIGN_STAGE_RENDER) {
		s->have_base = 1;
		s->dirty = 0;
		s->bview = *view;
	}
	if (stage & ALIGN_STAGE_WARP) {
		s->have_frame = 1;
		s->fview = *view;
		s->fzoom = zoom;
		s->fw = w;
		s->fh = h;
	}
}

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

void align_renderer_destroy(align_renderer *r)
{
	if (!r)
		return;
	align__vsum_destroy(r->vs);
	align__tflut_destroy(r->lut);
	align__pool_destroy(r->pool);
	align_base_destroy(r->base);
	align_dvol_destroy(r->d);
	align_layout_destroy(r->l);
	free(r);
}

int align_renderer_create(align_renderer **out, const align_volume *vol, unsigned nodes,
                          int partition, const align_tf *tf, const align_render_opts *o)
{
	if (!out)
		return ALIGN_EINVAL;
	*out = NULL;
	if (!vol || !vol->data || !tf || !o)
		return ALIGN_EINVAL;
	int pad = align_render_pad(o);
	if (pad < 0)
		return pad;
	align_layout_desc desc = {vol->nx, vol->ny, vol->nz, align_type_size(vol->type), nodes,
	                          partition, (unsigned)pad};
	if (!desc.voxel_bytes)
		return ALIGN_EINVAL;
	align_renderer *r = calloc(1, sizeof *r);
	if (!r)
		return ALIGN_ENOMEM;
	r->vol = vol;
	r->tf = tf;
	r->o = *o;
	int rc = align_layout_create(&r->l, &desc);
	if (rc == 0)
		rc = align_dvol_create(&r->d, r->l);
	if (rc == 0)
		rc = align_dvol_load(r->d, vol->data, align_volume_bytes(vol));
	if (rc == 0)
		rc = align__vsum_create(&r->vs, vol);
	if (rc) {
		align_renderer_destroy(r);
		return rc;
	}
	*out = r;
	return 0;
}

int align_renderer_set(align_renderer *r, const align_tf *tf, const align_render_opts *o)
{
	if (!r || (!tf && !o))
		return ALIGN_EINVAL;
	/* The table depends on the function and the shininess; the rest of
	 * the options only retime it (render --interactive's two levels). */
	int table = tf || (o && o->shininess != r->o.shininess);
	if (o) {
		int pad = align_render_pad(o);
		if (pad < 0)
			return pad;
		if ((unsigned)pad > align_layout_desc_of(r->l)->pad)
			return ALIGN_ESTATE;
		r->o = *o;
	}
	if (tf)
		r->tf = tf;
	if (table) {
		align__tflut_destroy(r->lut);
		r->lut = NULL;
	}
	r->st.dirty = 1;
	return 0;
}

const align_dvol *align_renderer_dvol(const align_renderer *r)
{
	return r ? r->d : NULL;
}

int align_renderer_frame(align_renderer *r, const align_view_angles *view, double zoom,
                         align_frame *f, align_frame_stats *st)
{
	if (!r || !view || !f || !f->rgba)
		return ALIGN_EINVAL;
	if (!isfinite(zoom) || !(zoom > 0))
		return ALIGN_ERANGE;
	align_base_geom g;
	int rc = align_base_geometry(r->vol, view, &g);
	if (rc)
		return rc;
	align_frame_stats s;
	memset(&s, 0, sizeof s);
	unsigned need = align_stages_need(&r->st, &g, view, zoom, f->w, f->h);
	double t = now();
	if (need & ALIGN_STAGE_ALIGN) {
		if ((rc = align_dvol_align(r->d, g.yaw_index, 0, &s.shift)) != 0)
			return rc;
		align_stages_done(&r->st, ALIGN_STAGE_ALIGN, &g, view, zoom, f->w, f->h);
		s.aligned = 1;
		s.align_s = now() - t;
	}
	if (need & ALIGN_STAGE_RENDER) {
		t = now();
		if (!r->base || r->base->g.nu != g.nu || r->base->g.nv != g.nv) {
			align_base_destroy(r->base);
			r->base = NULL;
			r->st.have_base = 0;
			if ((rc = align_base_create(&r->base, &g)) != 0)
				return rc;
		}
		r->base->g = g;
		align_base_clear(r->base);
		rc = render_all(r, &s.render);
		if (rc == 0)
			rc = align_base_fill(r->base, &r->o);
		if (rc) {
			r->st.have_base = 0;
			return rc;
		}
		align_stages_done(&r->st, ALIGN_STAGE_RENDER, &g, view, zoom, f->w, f->h);
		s.rendered = 1;
		s.render_s = now() - t;
	}
	/* A frame that needs no stage is the last one again: warped again from
	 * the same base image, bit for bit, which costs less than a copy of
	 * every frame kept for it. */
	t = now();
	if ((rc = warp_all(r, view, zoom, f)) != 0)
		return rc;
	if (need & ALIGN_STAGE_WARP) {
		align_stages_done(&r->st, ALIGN_STAGE_WARP, &g, view, zoom, f->w, f->h);
		s.warped = 1;
		s.warp_s = now() - t;
	}
	if (st)
		*st = s;
	return 0;
}
