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
#include "internal.h"
#include "align/wire.h"

_Static_assert(crypto_auth_BYTES == ALIGN_AUTH_BYTES && crypto_auth_KEYBYTES == 32,
               "crypto_auth sizes");

#define KEY_MIN 16
#define KEY_MAX 4096

int align_auth_key_load(align_auth_key *key, const char *path, align_error *err)
{
	if (!key || !path)
		return align__fail(err, ALIGN_EINVAL, "key: no key or path");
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
	if (st.st_mode & (S_IRWXG | S_IRWXO)) {
		rc = align__fail(err, ALIGN_EAUTH, "key file %s is accessible by group or others "
		                 "(mode %03o): chmod 600 it", path, (unsigned)(st.st_mode & 0777));
	} else if (!S_ISREG(st.st_mode)) {
		rc = align__fail(err, ALIGN_EFORMAT, "key file %s is not a regular file", path);
	} else {
		size_t got = 0;
		while (got < sizeof buf && (n = read(fd, buf + got, sizeof buf - got)) > 0)
			got += (size_t)n;
		if (n < 0)
			rc = align__fail(err, ALIGN_EIO, "key file %s: %s", path,
			                 align__syserr(errno, eb, sizeof eb));
		else if (got < KEY_MIN || got > KEY_MAX)
			rc = align__fail(err, ALIGN_EFORMAT, "key file %s: %zu bytes, want %d to %d "
			                 "(e.g. head -c 32 /dev/urandom)", path, got, KEY_MIN, KEY_MAX);
		else
			crypto_generichash(key->k, sizeof key->k, buf, got, NULL, 0);
	}
	sodium_memzero(buf, sizeof buf);
	close(fd);
	return rc;
}

void align_auth_nonce(unsigned char nonce[ALIGN_AUTH_BYTES])
{
	if (sodium_init() < 0)
		abort(); /* no randomness: nothing safe to do */
	randombytes_buf(nonce, ALIGN_AUTH_BYTES);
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
