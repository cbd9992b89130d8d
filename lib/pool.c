/*
 * A renderer's worker threads, kept from frame to frame: starting a thread
 * costs 50-100 us on this project's VM, a few percent of a 128x128x84
 * frame, and more than threading a 256^2 warp saves.  Each run hands every
 * worker the same function and argument; the function takes its share of
 * the work from the argument, so a worker that never started only slows it.
 *
 * Waking a sleeping thread takes 25-70 us here (a halted vCPU), and a
 * frame has four such waits (the workers for its rays and its warp, this
 * thread for each's end): so each wait first watches for SPIN_NS, the gap
 * between a frame's stages and between frames that follow each other,
 * before it sleeps.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <time.h>
#include "renderer_int.h"

#define SPIN_NS 200000

struct align__pool {
	pthread_mutex_t lock;
	pthread_cond_t go, done;
	void *(*fn)(void *);
	void *arg;
	atomic_ulong gen;    /* runs handed out */
	unsigned n;          /* workers started */
	atomic_uint busy;    /* workers still in this run */
	atomic_int quit;
	pthread_t th[ALIGN__POOL_MAX];
};

static long long now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (long long)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static inline void relax(void)
{
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
	__builtin_ia32_pause();
#endif
}

/* Watch until done(p) holds or SPIN_NS pass; whether it holds.  The
 * caller then takes the lock and sleeps on the condition if need be. */
static int spin(const align__pool *p, int (*done)(const align__pool *, unsigned long),
                unsigned long v)
{
	long long end = now_ns() + SPIN_NS;
	for (unsigned i = 0;; i++) {
		if (done(p, v))
			return 1;
		if (i % 64 == 63 && now_ns() > end)
			return 0;
		relax();
	}
}

static int handed(const align__pool *p, unsigned long seen)
{
	return atomic_load(&p->quit) || atomic_load(&p->gen) != seen;
}

static int finished(const align__pool *p, unsigned long unused)
{
	(void)unused;
	return atomic_load(&p->busy) == 0;
}

static void *worker(void *arg)
{
	align__pool *p = arg;
	unsigned long seen = 0;
	for (;;) {
		spin(p, handed, seen);
		pthread_mutex_lock(&p->lock);
		while (!handed(p, seen))
			pthread_cond_wait(&p->go, &p->lock);
		if (p->quit)
			break;
		seen = p->gen;
		void *(*fn)(void *) = p->fn;
		void *fa = p->arg;
		pthread_mutex_unlock(&p->lock);
		fn(fa);
		pthread_mutex_lock(&p->lock);
		if (atomic_fetch_sub(&p->busy, 1) == 1)
			pthread_cond_signal(&p->done);
		pthread_mutex_unlock(&p->lock);
	}
	pthread_mutex_unlock(&p->lock);
	return NULL;
}

int align__pool_create(align__pool **out, unsigned workers)
{
	align__pool *p = calloc(1, sizeof *p);
	if (!p)
		return ALIGN_ENOMEM;
	if (pthread_mutex_init(&p->lock, NULL)) {
		free(p);
		return ALIGN_ENOMEM;
	}
	if (pthread_cond_init(&p->go, NULL)) {
		pthread_mutex_destroy(&p->lock);
		free(p);
		return ALIGN_ENOMEM;
	}
	if (pthread_cond_init(&p->done, NULL)) {
		pthread_cond_destroy(&p->go);
		pthread_mutex_destroy(&p->lock);
		free(p);
		return ALIGN_ENOMEM;
	}
	for (unsigned i = 0; i < workers && i < ALIGN__POOL_MAX; i++)
		if (pthread_create(&p->th[p->n], NULL, worker, p) == 0)
			p->n++;
	*out = p;
	return 0;
}

void align__pool_run(align__pool *p, void *(*fn)(void *), void *arg)
{
	if (!p || !p->n) {
		fn(arg);
		return;
	}
	pthread_mutex_lock(&p->lock);
	p->fn = fn, p->arg = arg;
	atomic_store(&p->busy, p->n);
	atomic_fetch_add(&p->gen, 1);
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->lock);
	fn(arg); /* this thread works too */
	if (spin(p, finished, 0))
		return;
	pthread_mutex_lock(&p->lock);
	while (!finished(p, 0))
		pthread_cond_wait(&p->done, &p->lock);
	pthread_mutex_unlock(&p->lock);
}

void align__pool_destroy(align__pool *p)
{
	if (!p)
		return;
	pthread_mutex_lock(&p->lock);
	atomic_store(&p->quit, 1);
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->lock);
	for (unsigned i = 0; i < p->n; i++)
		pthread_join(p->th[i], NULL);
	pthread_cond_destroy(&p->done);
	pthread_cond_destroy(&p->go);
	pthread_mutex_destroy(&p->lock);
	free(p);
}
