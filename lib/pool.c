/*
 * A renderer's worker threads, kept from frame to frame: starting a thread
 * costs 50-100 us on this project's VM, a few percent of a 128x128x84
 * frame, and more than threading a 256^2 warp saves.  Each run hands every
 * worker the same function and argument; the function takes its share of
 * the work from the argument, so a worker that never started only slows it.
 */
#include <pthread.h>
#include <stdlib.h>
#include "renderer_int.h"

struct align__pool {
	pthread_mutex_t lock;
	pthread_cond_t go, done;
	void *(*fn)(void *);
	void *arg;
	unsigned long gen; /* runs handed out */
	unsigned n, busy;  /* workers started; still in this run */
	int quit;
	pthread_t th[ALIGN__POOL_MAX];
};

static void *worker(void *arg)
{
	align__pool *p = arg;
	unsigned long seen = 0;
	pthread_mutex_lock(&p->lock);
	for (;;) {
		while (!p->quit && p->gen == seen)
			pthread_cond_wait(&p->go, &p->lock);
		if (p->quit)
			break;
		seen = p->gen;
		void *(*fn)(void *) = p->fn;
		void *fa = p->arg;
		pthread_mutex_unlock(&p->lock);
		fn(fa);
		pthread_mutex_lock(&p->lock);
		if (--p->busy == 0)
			pthread_cond_signal(&p->done);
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
	p->busy = p->n;
	p->gen++;
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->lock);
	fn(arg); /* this thread works too */
	pthread_mutex_lock(&p->lock);
	while (p->busy)
		pthread_cond_wait(&p->done, &p->lock);
	pthread_mutex_unlock(&p->lock);
}

void align__pool_destroy(align__pool *p)
{
	if (!p)
		return;
	pthread_mutex_lock(&p->lock);
	p->quit = 1;
	pthread_cond_broadcast(&p->go);
	pthread_mutex_unlock(&p->lock);
	for (unsigned i = 0; i < p->n; i++)
		pthread_join(p->th[i], NULL);
	pthread_cond_destroy(&p->done);
	pthread_cond_destroy(&p->go);
	pthread_mutex_destroy(&p->lock);
	free(p);
}
