/* The client's side of a ring's answers (client/ringclient.c): a REPORT
 * is believed only when its records are this ring's nodes, in order. */
#include <sys/socket.h>
#include <unistd.h>
#include "testutil.h"
#include "ringclient.h"

#define P 3

/* A REPORT of op with count records, record j naming node index[j] of a
 * ring of nodes[j], sent down fd. */
static void send_report(int fd, uint32_t id, unsigned op, uint32_t count, const uint32_t *index,
                        const uint32_t *nodes)
{
	unsigned char rec[8 * ALIGN_WIRE_RECORD];
	for (uint32_t j = 0; j < count; j++) {
		align_node_report r;
		memset(&r, 0, sizeof r);
		r.index = index[j], r.nodes = nodes[j];
		align_wire_record_put(rec + (size_t)j * ALIGN_WIRE_RECORD, &r);
	}
	align_msg m = {.type = ALIGN_MSG_REPORT, .id = id};
	m.u.report.op = op, m.u.report.count = count, m.u.report.records = rec;
	unsigned char *buf;
	size_t len;
	assert_int_equal(align_msg_encode(&m, 0, &buf, &len), 0);
	assert_int_equal(write(fd, buf, len), (ssize_t)len);
	free(buf);
}

static void test_reports_match_the_ring(void **state)
{
	(void)state;
	static const uint32_t in_order[P] = {0, 1, 2}, swapped[P] = {0, 2, 1}, ps[P] = {P, P, P};
	static const uint32_t bigger[P] = {P, P + 1, P};
	static const struct {
		unsigned op;
		uint32_t count;
		const uint32_t *index, *nodes;
		const char *why; /* NULL: believed */
	} c[] = {
		{ALIGN_OP_STATUS, P, in_order, ps, NULL},
		{ALIGN_OP_SUBMIT, 0, NULL, NULL, NULL}, /* the ring locked for a submit */
		{ALIGN_OP_STATUS, 0, NULL, NULL, "answered with 0 node records, for a ring of 3"},
		{ALIGN_OP_ALIGN, 0, NULL, NULL, "answered with 0 node records"},
		{ALIGN_OP_STATUS, 2, in_order, ps, "answered with 2 node records"},
		{ALIGN_OP_SUBMIT, 2, in_order, ps, "answered with 2 node records"},
		{ALIGN_OP_STATUS, P, swapped, ps, "its record 1 is of node 2 of 3"},
		{ALIGN_OP_ALIGN, P, in_order, bigger, "its record 1 is of node 1 of 4"},
	};
	int sv[2];
	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
	ringclient rc;
	memset(&rc, 0, sizeof rc);
	rc.fd = sv[0], rc.nodes = P, rc.timeout_ms = 5000;
	strcpy(rc.addr, "127.0.0.1:1");
	assert_int_equal(align_wire_decoder_create(&rc.dec, ALIGN_WIRE_MAX), 0);
	for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
		align_msg m;
		send_report(sv[1], (uint32_t)i + 1, c[i].op, c[i].count, c[i].index, c[i].nodes);
		int got = rc_expect_report(&rc, (uint32_t)i + 1, c[i].op, &m, -1);
		if (!c[i].why) {
			assert_int_equal(got, 0);
			continue;
		}
		assert_int_not_equal(got, 0);
		if (!strstr(rc.err, c[i].why))
			fail_msg("case %zu: '%s' does not say '%s'", i, rc.err, c[i].why);
		assert_non_null(strstr(rc.err, "node 0 (127.0.0.1:1)"));
	}
	align_wire_decoder_destroy(rc.dec);
	close(sv[0]);
	close(sv[1]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_reports_match_the_ring),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
