/*
 * Authentication of peers (align/wire.h) with libsodium: keys from files
 * that only their owner can read, random nonces, crypto_auth MACs checked
 * in constant time.  Nothing cryptographic is done here by hand.
 */
#include <errno.h>
#include <fcntl.h>
#include <sodium.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/xattr.h>
#endif
#include "internal.h"
#include "wire.h"

_Static_assert(crypto_auth_BYTES == ALIGN_AUTH_BYTES && crypto_auth_KEYBYTES == 32,
               "crypto_auth sizes");

#define KEY_MIN 16
#define KEY_MAX 4096
/* A client key file: this line, then the key in hex (and a newline). */
#define CLIENT_MAGIC "alignd client key 1\n"
/* What any client key file starts with, whatever damage follows: such a
 * file is never taken as a cluster key's bytes. */
#define CLIENT_PREFIX "alignd client key"
#define CLIENT_LEN (sizeof CLIENT_MAGIC - 1 + 2 * 32)

_Static_assert(crypto_kdf_KEYBYTES == 32 && crypto_kdf_CONTEXTBYTES == 8, "crypto_kdf sizes");

/* A client key file's contents into key; 0, or -1 if it is not one. */
static int client_key(const unsigned char *buf, size_t len, align_auth_key *key)
{
	if (len < CLIENT_LEN || memcmp(buf, CLIENT_MAGIC, sizeof CLIENT_MAGIC - 1) ||
	    len > CLIENT_LEN + 1 || (len == CLIENT_LEN + 1 && buf[CLIENT_LEN] != '\n'))
		return -1;
	size_t got = 0;
	const char *hex = (const char *)buf + sizeof CLIENT_MAGIC - 1;
	if (sodium_hex2bin(key->k, sizeof key->k, hex, 64, NULL, &got, NULL) != 0 || got != 32)
		return -1;
	key->role = ALIGN_KEY_CLIENT;
	return 0;
}

/*
 * Who besides the file's owner may use a key file.  Without an ACL the
 * group and other bits must be clear.  With a POSIX ACL the group bits are
 * only its mask, so the entries decide: none may grant anything to a group
 * or to others, and a named user may only read, and only if it is this
 * process's own user -- which is how systemd hands a credential to a
 * service's user (a root-owned 0400 file plus user:UID:r, or where the file
 * system has no ACLs, a 0400 file chowned to that user).  0, or a message
 * in why.
 */
enum { ACL_USER_OBJ = 1, ACL_USER = 2, ACL_GROUP_OBJ = 4, ACL_GROUP = 8, ACL_MASK = 16,
       ACL_OTHER = 32 };

static unsigned le(const unsigned char *p, int n)
{
	unsigned v = 0;
	while (n--)
		v = v << 8 | p[n];
	return v;
}

static int key_private(int fd, const struct stat *st, char *why, size_t len)
{
	uid_t me = geteuid();
	unsigned mode = (unsigned)(st->st_mode & 0777);
	if (st->st_uid != me && st->st_uid != 0) {
		snprintf(why, len, "is owned by uid %u: it must be yours or root's",
		         (unsigned)st->st_uid);
		return -1;
	}
	unsigned char acl[4 + 8 * 64];
	ssize_t n = -1;
#ifdef __linux__
	n = fgetxattr(fd, "system.posix_acl_access", acl, sizeof acl);
#endif
	if (n < 4 || (n - 4) % 8 != 0 || le(acl, 4) != 2) {
		if (!(mode & 077))
			return 0;
		snprintf(why, len, "is accessible by group or others (mode %03o): chmod 600 it", mode);
		return -1;
	}
	unsigned mask = 7;
	for (ssize_t i = 4; i < n; i += 8)
		if (le(acl + i, 2) == ACL_MASK)
			mask = le(acl + i + 2, 2);
	for (ssize_t i = 4; i < n; i += 8) {
		unsigned tag = le(acl + i, 2), perm = le(acl + i + 2, 2), id = le(acl + i + 4, 4);
		if (tag != ACL_OTHER && tag != ACL_USER_OBJ)
			perm &= mask;
		int bad = tag == ACL_USER ? (perm & ~4u) || (perm && id != (unsigned)me)
		                          : tag != ACL_USER_OBJ && tag != ACL_MASK && perm;
		if (bad && tag == ACL_USER)
			snprintf(why, len, "has an ACL that lets user %u use it: setfacl -b it", id);
		else if (bad)
			snprintf(why, len, "is accessible by group or others (mode %03o, ACL): "
			         "chmod 600 and setfacl -b it", mode);
		if (bad)
			return -1;
	}
	return 0;
}

int align_auth_key_load(align_auth_key *key, const char *path, align_error *err)
{
	if (!key || !path)
		return align__fail(err, ALIGN_EINVAL, "key: no key or path");
	key->role = ALIGN_KEY_CLUSTER;
	char eb[128];
	if (sodium_init() < 0)
		return align__fail(err, ALIGN_EIO, "%s: libsodium cannot start", path);
	/* O_NONBLOCK: a FIFO is refused below, not waited on. */
	int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
	struct stat st;
	if (fd < 0 || fstat(fd, &st) != 0) {
		int e = errno;
		if (fd >= 0)
			close(fd);
		return align__fail(err, ALIGN_EIO, "key file %s: %s", path,
		                   align__syserr(e, eb, sizeof eb));
	}
	int rc = 0;
	unsigned char buf[KEY_MAX + 1];
	ssize_t n = 0;
	char why[96];
	if (!S_ISREG(st.st_mode)) {
		rc = align__fail(err, ALIGN_EFORMAT, "key file %s is not a regular file", path);
	} else if (key_private(fd, &st, why, sizeof why) != 0) {
		rc = align__fail(err, ALIGN_EAUTH, "key file %s %s", path, why);
	} else {
		size_t got = 0;
		while (got < sizeof buf && (n = read(fd, buf + got, sizeof buf - got)) > 0)
			got += (size_t)n;
		if (n < 0)
			rc = align__fail(err, ALIGN_EIO, "key file %s: %s", path,
			                 align__syserr(errno, eb, sizeof eb));
		else if (got >= sizeof CLIENT_PREFIX - 1 &&
		         memcmp(buf, CLIENT_PREFIX, sizeof CLIENT_PREFIX - 1) == 0)
			rc = client_key(buf, got, key) == 0 ? 0 :
			     align__fail(err, ALIGN_EFORMAT, "key file %s: a damaged client key (want "
			                 "the line 'alignd client key 1', then 64 hex digits, each "
			                 "line ending in a newline%s)", path,
			                 memchr(buf, '\r', got) ? "; these end in CR LF: tr -d '\\r'"
			                                         : "");
		else if (got < KEY_MIN || got > KEY_MAX)
			rc = align__fail(err, ALIGN_EFORMAT, "key file %s: %zu bytes, want %d to %d "
			                 "(e.g. head -c 32 /dev/urandom)", path, got, KEY_MIN, KEY_MAX);
		else
			crypto_generichash(key->k, sizeof key->k, buf, got, NULL, 0);
		if (rc == 0 && key->role != ALIGN_KEY_CLIENT)
			key->role = ALIGN_KEY_CLUSTER;
	}
	sodium_memzero(buf, sizeof buf);
	close(fd);
	return rc;
}

int align_auth_key_for(align_auth_key *out, const align_auth_key *key, unsigned role,
                       align_error *err)
{
	if (!out || !key || (role != ALIGN_KEY_NODE && role != ALIGN_KEY_CLIENT))
		return align__fail(err, ALIGN_EINVAL, "key: no key, or not a role");
	if (key->role == role) {
		*out = *key;
		return 0;
	}
	if (key->role != ALIGN_KEY_CLUSTER)
		return align__fail(err, ALIGN_EAUTH, "a client key cannot act as a node's: "
		                   "nodes need the cluster key");
	if (sodium_init() < 0)
		return align__fail(err, ALIGN_EIO, "key: libsodium cannot start");
	/* One-way: a client key tells nothing of the node key or the cluster's. */
	align_auth_key k = {{0}, role};
	crypto_kdf_derive_from_key(k.k, sizeof k.k, role, "alignkey", key->k);
	*out = k;
	sodium_memzero(&k, sizeof k);
	return 0;
}

int align_auth_key_save_client(const align_auth_key *cluster, const char *path,
                               align_error *err)
{
	align_auth_key c;
	if (!path)
		return align__fail(err, ALIGN_EINVAL, "key: no path");
	int rc = align_auth_key_for(&c, cluster, ALIGN_KEY_CLIENT, err);
	if (rc)
		return rc;
	char text[CLIENT_LEN + 2], eb[128];
	memcpy(text, CLIENT_MAGIC, sizeof CLIENT_MAGIC - 1);
	sodium_bin2hex(text + sizeof CLIENT_MAGIC - 1, 65, c.k, sizeof c.k);
	text[CLIENT_LEN] = '\n';
	sodium_memzero(&c, sizeof c);
	/* A new file only (never over the cluster key by a slip), readable by
	 * its owner alone from the start, as loading demands. */
	int fd = open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
	int ok = fd >= 0 && write(fd, text, CLIENT_LEN + 1) == (ssize_t)(CLIENT_LEN + 1);
	int e = errno;
	if (fd >= 0 && close(fd) != 0 && ok) {
		ok = 0;
		e = errno;
	}
	sodium_memzero(text, sizeof text);
	if (!ok) {
		if (fd >= 0)
			unlink(path);
		return align__fail(err, ALIGN_EIO, "key file %s: %s", path,
		                   align__syserr(e, eb, sizeof eb));
	}
	return 0;
}

int align_auth_nonce(unsigned char nonce[ALIGN_AUTH_BYTES])
{
	/* Without randomness nothing is safe to send: the caller refuses the
	 * connection (or the submit) instead. */
	if (sodium_init() < 0)
		return ALIGN_EIO;
	randombytes_buf(nonce, ALIGN_AUTH_BYTES);
	return 0;
}

/* What a response authenticates: who answers, whose nonce, its own. */
static void transcript(unsigned char t[16 + 2 * ALIGN_AUTH_BYTES], int acceptor,
                       const unsigned char *challenge, const unsigned char *own)
{
	memcpy(t, acceptor ? "ALN2 auth accept" : "ALN2 auth dialer", 16);
	memcpy(t + 16, challenge, ALIGN_AUTH_BYTES);
	memcpy(t + 16 + ALIGN_AUTH_BYTES, own, ALIGN_AUTH_BYTES);
}

void align_auth_response(const align_auth_key *key, int acceptor,
                         const unsigned char challenge[ALIGN_AUTH_BYTES],
                         const unsigned char own[ALIGN_AUTH_BYTES],
                         unsigned char mac[ALIGN_AUTH_BYTES])
{
	unsigned char t[16 + 2 * ALIGN_AUTH_BYTES];
	transcript(t, acceptor, challenge, own);
	crypto_auth(mac, t, sizeof t, key->k);
}

int align_auth_check(const align_auth_key *key, int acceptor,
                     const unsigned char challenge[ALIGN_AUTH_BYTES],
                     const unsigned char own[ALIGN_AUTH_BYTES],
                     const unsigned char mac[ALIGN_AUTH_BYTES])
{
	unsigned char t[16 + 2 * ALIGN_AUTH_BYTES];
	transcript(t, acceptor, challenge, own);
	return crypto_auth_verify(mac, t, sizeof t, key->k) == 0 ? 0 : ALIGN_EAUTH;
}
