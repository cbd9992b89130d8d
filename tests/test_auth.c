/* Authentication: key files only their owner reads, responses that check
 * out under the same key only, and never for the other side's role. */
#include <errno.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/xattr.h>
#endif
#include "testutil.h"
#include "wire.h"

static void write_key(const char *p, const char *text, mode_t mode)
{
	FILE *f = fopen(p, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
	assert_int_equal(chmod(p, mode), 0);
}

/* A key file of a fresh name (p: a mkstemp template) and this mode. */
static void new_key(char *p, mode_t mode)
{
	int fd = mkstemp(p);
	assert_true(fd >= 0);
	close(fd);
	write_key(p, "0123456789abcdef-cluster", mode);
}

static void test_key_files(void **state)
{
	(void)state;
	char p[] = "/tmp/test_auth.XXXXXX";
	new_key(p, 0600);
	align_auth_key k;
	align_error e = {0, ""};
	AOK(align_auth_key_load(&k, p, &e));
	write_key(p, "0123456789abcdef-cluster", 0644);
	assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EAUTH);
	assert_non_null(strstr(e.msg, "chmod 600"));
	write_key(p, "short", 0600);
	assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EFORMAT);
	unlink(p);
	assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EIO);
}

#ifdef __linux__
/* A POSIX ACL as the kernel stores it: version 2, then (tag, perm, id)
 * little-endian; entries in the order the kernel wants them. */
static int set_acl(const char *p, unsigned named_uid, unsigned named_perm, unsigned group)
{
	const unsigned e[5][3] = {{1, 4, ~0u}, {2, named_perm, named_uid}, {4, group, ~0u},
	                          {16, named_perm | group, ~0u}, {32, 0, ~0u}};
	unsigned char b[4 + 5 * 8] = {2, 0, 0, 0};
	for (int i = 0; i < 5; i++) {
		unsigned char *q = b + 4 + 8 * i;
		q[0] = (unsigned char)e[i][0];
		q[2] = (unsigned char)e[i][1];
		for (int j = 0; j < 4; j++)
			q[4 + j] = (unsigned char)(e[i][2] >> 8 * j);
	}
	return setxattr(p, "system.posix_acl_access", b, sizeof b, 0);
}
#endif

/* What systemd makes of a LoadCredential= key: a 0400 file, root's with an
 * ACL entry letting the service's user read it (mode shows 0440), or on a
 * file system without ACLs chowned to that user.  Anyone else in the ACL,
 * and another owner, are refused. */
static void test_key_credentials(void **state)
{
	(void)state;
#ifdef __linux__
	char p[] = "/tmp/test_auth.XXXXXX";
	new_key(p, 0400);
	align_auth_key k;
	align_error e = {0, ""};
	if (set_acl(p, (unsigned)geteuid(), 4, 0) != 0) {
		printf("# no ACLs on /tmp (%s): skipped\n", strerror(errno));
		unlink(p);
		return;
	}
	struct stat st;
	assert_int_equal(stat(p, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0440); /* the group bits are the mask */
	AOK(align_auth_key_load(&k, p, &e));
	assert_int_equal(set_acl(p, (unsigned)geteuid() + 1, 4, 0), 0);
	assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EAUTH);
	assert_non_null(strstr(e.msg, "lets user"));
	assert_int_equal(set_acl(p, (unsigned)geteuid(), 6, 0), 0); /* we may not write */
	assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EAUTH);
	assert_int_equal(set_acl(p, (unsigned)geteuid(), 4, 4), 0); /* nor the group read */
	assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EAUTH);
	assert_non_null(strstr(e.msg, "group or others"));
	write_key(p, "0123456789abcdef-cluster", 0400); /* chmod drops the named entry's mask */
	assert_int_equal(removexattr(p, "system.posix_acl_access"), 0);
	AOK(align_auth_key_load(&k, p, &e));
	if (geteuid() == 0) {
		assert_int_equal(chown(p, 4242, 0), 0);
		assert_int_equal(align_auth_key_load(&k, p, &e), ALIGN_EAUTH);
		assert_non_null(strstr(e.msg, "owned by uid 4242"));
	}
	unlink(p);
#endif
}

static void test_responses(void **state)
{
	(void)state;
	align_auth_key a, b;
	memset(&a, 1, sizeof a);
	memset(&b, 2, sizeof b);
	unsigned char n1[ALIGN_AUTH_BYTES], n2[ALIGN_AUTH_BYTES], mac[ALIGN_AUTH_BYTES];
	AOK(align_auth_nonce(n1));
	AOK(align_auth_nonce(n2));
	assert_memory_not_equal(n1, n2, sizeof n1);
	align_auth_response(&a, 0, n1, n2, mac);
	AOK(align_auth_check(&a, 0, n1, n2, mac));
	assert_int_equal(align_auth_check(&b, 0, n1, n2, mac), ALIGN_EAUTH); /* other key */
	assert_int_equal(align_auth_check(&a, 1, n1, n2, mac), ALIGN_EAUTH); /* reflected */
	assert_int_equal(align_auth_check(&a, 0, n2, n1, mac), ALIGN_EAUTH); /* swapped */
	mac[7] ^= 1;
	assert_int_equal(align_auth_check(&a, 0, n1, n2, mac), ALIGN_EAUTH);
}

/* Roles: node and client keys derived one way from the cluster key; a
 * client key file holds the client key only and cannot become a node's. */
static void test_roles(void **state)
{
	(void)state;
	char p[] = "/tmp/test_auth.XXXXXX", c[sizeof p + 8];
	int fd = mkstemp(p);
	assert_true(fd >= 0);
	close(fd);
	snprintf(c, sizeof c, "%s.client", p);
	align_auth_key k, node, client, ck, again;
	align_error e = {0, ""};
	write_key(p, "0123456789abcdef-cluster", 0600);
	AOK(align_auth_key_load(&k, p, &e));
	assert_int_equal(k.role, ALIGN_KEY_CLUSTER);
	AOK(align_auth_key_for(&node, &k, ALIGN_KEY_NODE, &e));
	AOK(align_auth_key_for(&client, &k, ALIGN_KEY_CLIENT, &e));
	assert_memory_not_equal(node.k, client.k, 32);
	assert_memory_not_equal(node.k, k.k, 32);
	AOK(align_auth_key_save_client(&k, c, &e));
	struct stat st;
	assert_int_equal(stat(c, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0600);
	/* Never over an existing file (the cluster key, by a slip). */
	assert_int_equal(align_auth_key_save_client(&k, p, &e), ALIGN_EIO);
	AOK(align_auth_key_load(&again, p, &e));
	assert_memory_equal(again.k, k.k, 32);
	AOK(align_auth_key_load(&ck, c, &e));
	assert_int_equal(ck.role, ALIGN_KEY_CLIENT);
	AOK(align_auth_key_for(&again, &ck, ALIGN_KEY_CLIENT, &e));
	assert_memory_equal(again.k, client.k, 32);
	assert_int_equal(align_auth_key_for(&again, &ck, ALIGN_KEY_NODE, &e), ALIGN_EAUTH);
	/* What a client proves does not pass as a node's. */
	unsigned char n1[ALIGN_AUTH_BYTES], n2[ALIGN_AUTH_BYTES], mac[ALIGN_AUTH_BYTES];
	AOK(align_auth_nonce(n1));
	AOK(align_auth_nonce(n2));
	align_auth_response(&again, 0, n1, n2, mac);
	AOK(align_auth_check(&client, 0, n1, n2, mac));
	assert_int_equal(align_auth_check(&node, 0, n1, n2, mac), ALIGN_EAUTH);
	/* A damaged client key file is named as one. */
	write_key(c, "alignd client key 1\n00ff", 0600);
	assert_int_equal(align_auth_key_load(&ck, c, &e), ALIGN_EFORMAT);
	assert_non_null(strstr(e.msg, "damaged client key"));
	/* So is one with the first line's damage, never taken as a cluster
	 * key's bytes: CR LF ends, another version, a blank after it. */
	char hex[65], text[160];
	for (int i = 0; i < 64; i++)
		hex[i] = "0123456789abcdef"[i % 16];
	hex[64] = '\0';
	const char *const heads[] = {"alignd client key 1\r\n%s\r\n", "alignd client key 2\n%s\n",
	                             "alignd client key 1 \n%s\n", "alignd client key"};
	for (size_t i = 0; i < sizeof heads / sizeof heads[0]; i++) {
		snprintf(text, sizeof text, heads[i], hex);
		write_key(c, text, 0600);
		assert_int_equal(align_auth_key_load(&ck, c, &e), ALIGN_EFORMAT);
		assert_non_null(strstr(e.msg, "damaged client key"));
		assert_true((i == 0) == (strstr(e.msg, "CR LF") != NULL));
		unlink(c);
	}
	snprintf(text, sizeof text, "alignd client key 1\n%s\n", hex);
	write_key(c, text, 0600);
	AOK(align_auth_key_load(&ck, c, &e));
	assert_int_equal(ck.role, ALIGN_KEY_CLIENT);
	unlink(c);
	unlink(p);
}

/* AUTH and PING survive the wire; the volume ids travel with their ops. */
static void test_messages(void **state)
{
	(void)state;
	align_msg m = {.type = ALIGN_MSG_AUTH, .id = 3}, o;
	m.u.auth.op = ALIGN_AUTH_RESPONSE;
	for (int i = 0; i < ALIGN_AUTH_BYTES; i++)
		m.u.auth.data[i] = (unsigned char)(i * 7);
	align_msg a = {.type = ALIGN_MSG_ALIGN, .id = 4};
	a.u.align.yaw = 10;
	a.u.align.volume = 0x0123456789abcdefull;
	align_msg p = {.type = ALIGN_MSG_PING, .id = 5};
	const align_msg *in[] = {&m, &a, &p};
	for (int i = 0; i < 3; i++) {
		unsigned char *buf;
		size_t len;
		AOK(align_msg_encode(in[i], 0, &buf, &len));
		align_wire_frame f = {in[i]->type, 0, in[i]->id, buf + ALIGN_WIRE_HEADER,
		                      len - ALIGN_WIRE_HEADER, len};
		AOK(align_msg_decode(&f, &o, NULL));
		free(buf);
		assert_int_equal(o.type, in[i]->type);
		if (i == 0)
			assert_memory_equal(o.u.auth.data, m.u.auth.data, ALIGN_AUTH_BYTES);
		if (i == 1)
			assert_true(o.u.align.volume == a.u.align.volume);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_key_files),
		cmocka_unit_test(test_key_credentials),
		cmocka_unit_test(test_responses),
		cmocka_unit_test(test_roles),
		cmocka_unit_test(test_messages),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
