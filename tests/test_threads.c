/*
 * No global state: threads working on distinct objects at once get the
 * same bits as one thread working alone.
 */
#include <pthread.h>
#include "dvtest.h"

#define THREADS 4

typedef struct job {
	dvt t;
	unsigned seed;
	int rc;
} job;

static void *spin(void *arg)
{
	job *j = arg;
	double yaw = 0;
	for (int i = 0; i < 400 && j->rc == 0; i++) {
		yaw += (double)((j->seed * 7919u + (unsigned)i * 104729u) % 2000) / 100.0 - 9.0;
		j->rc = align_dvol_align(j->t.d, yaw, 0, NULL);
	}
	return NULL;
}

static void test_threads_distinct_objects(void **state)
{
	(void)state;
	job jobs[THREADS], alone[THREADS];
	pthread_t th[THREADS];
	for (int i = 0; i < THREADS; i++) {
		dvt_open(&jobs[i].t, 24, 2, 24, (unsigned)i + 2, ALIGN_PART_SLAB, 1);
		dvt_open(&alone[i].t, 24, 2, 24, (unsigned)i + 2, ALIGN_PART_SLAB, 1);
		jobs[i].seed = alone[i].seed = (unsigned)i;
		jobs[i].rc = alone[i].rc = 0;
	}
	for (int i = 0; i < THREADS; i++)
		assert_int_equal(pthread_create(&th[i], NULL, spin, &jobs[i]), 0);
	for (int i = 0; i < THREADS; i++)
		assert_int_equal(pthread_join(th[i], NULL), 0);
	for (int i = 0; i < THREADS; i++) {
		spin(&alone[i]);
		AOK(jobs[i].rc);
		AOK(alone[i].rc);
		dvt_assert_same(&jobs[i].t, &alone[i].t);
		dvt_check_mapping(&jobs[i].t);
		dvt_close(&jobs[i].t);
		dvt_close(&alone[i].t);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_threads_distinct_objects),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
