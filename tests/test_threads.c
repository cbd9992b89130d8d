/*
 * No global state: threads working on distinct objects at once get the
 * same bits as one thread working alone.  Results only show races that
 * change them; `make tsan` runs this under ThreadSanitizer, which reports
 * every unordered access to shared memory, whatever it changed.
 */
#include <pthread.h>
#include "dvtest.h"
#include "wire.h"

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

/* What one thread does with the text formats, the wire codec and a
 * renderer of its own (which starts threads of its own, or casts alone). */
typedef struct work {
	unsigned seed, threads; /* the renderer's */
	double spacing[3], tf_value, angles[3];
	char msg[256];
	unsigned char wire_sum;
	align_frame *frame;
} work;

static void *formats(void *arg)
{
	work *w = arg;
	char hdr[256], line[64];
	align_volume *v;
	align_error err;
	double s = 0.25 * (w->seed + 1);
	int n = snprintf(hdr, sizeof hdr, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\n"
	                 "spacings: %.17g 1.5 2.5\nencoding: raw\n\n\1", s);
	if (align_nrrd_read_mem(hdr, (size_t)n, NULL, &v, &err))
		return NULL;
	w->spacing[0] = v->sx, w->spacing[1] = v->sy, w->spacing[2] = v->sz;
	align_volume_destroy(v);

	align_tf *tf;
	snprintf(line, sizeof line, "0 0 0 0 0\n%.17g 1 1 1 0.5\n", 10.5 + w->seed);
	if (align_tf_parse(line, strlen(line), &tf, &err) == 0) {
		align_tf_point(tf, 1, &w->tf_value, NULL);
		align_tf_destroy(tf);
	}
	align_view_angles a;
	snprintf(line, sizeof line, "%u.5 -%u.25 0.125", w->seed, w->seed);
	if (align_angles_parse_line(line, &a, &err) == 1)
		w->angles[0] = a.yaw, w->angles[1] = a.pitch, w->angles[2] = a.roll;
	align_angles_parse_line("0 91.5", &a, &err); /* a message with a number */
	memcpy(w->msg, err.msg, sizeof w->msg);

	/* A deflated message through a decoder fed in small pieces. */
	unsigned char cells[3000], *buf;
	size_t len, off = 0, used;
	for (size_t i = 0; i < sizeof cells; i++)
		cells[i] = (unsigned char)((i / 7) * (w->seed + 3));
	align_msg m = {.type = ALIGN_MSG_ROUND, .id = w->seed};
	m.u.round.round = 1;
	m.u.round.dir = 1;
	m.u.round.data = cells;
	m.u.round.len = sizeof cells;
	align_wire_decoder *d;
	if (align_msg_encode(&m, 64, &buf, &len) || align_wire_decoder_create(&d, 1 << 16))
		return NULL;
	while (off < len) {
		align_wire_frame f;
		align_msg o;
		int rc = align_wire_feed(d, buf + off, len - off < 100 ? len - off : 100, &used, &f);
		off += used;
		if (rc < 0)
			break;
		if (rc == 1 && align_msg_decode(&f, &o, NULL) == 0)
			for (size_t i = 0; i < o.u.round.len; i++)
				w->wire_sum = (unsigned char)(w->wire_sum * 31 +
				                              ((const unsigned char *)o.u.round.data)[i]);
	}
	align_wire_decoder_destroy(d);
	free(buf);

	align_renderer *r;
	align_render_opts o;
	align_render_opts_default(&o);
	if (align_phantom(&v, "marschner-lobb", 12 + w->seed, &err))
		return NULL;
	if (align_tf_ramp(&tf, 0, 255) == 0 &&
	    align_renderer_create(&r, v, 2, ALIGN_PART_SLAB, tf, &o) == 0) {
		align_renderer_threads(r, w->threads);
		if (align_frame_create(&w->frame, 20, 20) == 0)
			align_renderer_frame(r, &(align_view_angles){30.0 * w->seed, 10, 0}, 1,
			                     w->frame, NULL);
		align_renderer_destroy(r);
	}
	align_tf_destroy(tf);
	align_volume_destroy(v);
	return NULL;
}

static void test_threads_formats(void **state)
{
	(void)state;
	work w[THREADS], alone[THREADS];
	pthread_t th[THREADS];
	memset(w, 0, sizeof w);
	memset(alone, 0, sizeof alone);
	for (unsigned i = 0; i < THREADS; i++) {
		w[i].seed = alone[i].seed = i;
		w[i].threads = 3, alone[i].threads = 1;
	}
	for (int i = 0; i < THREADS; i++)
		assert_int_equal(pthread_create(&th[i], NULL, formats, &w[i]), 0);
	for (int i = 0; i < THREADS; i++)
		assert_int_equal(pthread_join(th[i], NULL), 0);
	for (int i = 0; i < THREADS; i++) {
		formats(&alone[i]);
		assert_true(w[i].spacing[0] == 0.25 * (i + 1) && w[i].spacing[2] == 2.5);
		assert_true(w[i].tf_value == 10.5 + i && w[i].angles[2] == 0.125);
		assert_memory_equal(w[i].spacing, alone[i].spacing, sizeof w[i].spacing);
		assert_memory_equal(w[i].angles, alone[i].angles, sizeof w[i].angles);
		assert_non_null(strstr(w[i].msg, "91.5"));
		assert_string_equal(w[i].msg, alone[i].msg);
		assert_true(w[i].wire_sum != 0);
		assert_int_equal(w[i].wire_sum, alone[i].wire_sum);
		assert_non_null(w[i].frame);
		assert_true(align_frame_equal(w[i].frame, alone[i].frame));
		align_frame_destroy(w[i].frame);
		align_frame_destroy(alone[i].frame);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_threads_distinct_objects),
		cmocka_unit_test(test_threads_formats),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
