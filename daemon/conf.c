/*
 * The configuration file: one directive per line, '#' to the end of a line
 * is a comment.  Every error names the file and line.  Defaults live here
 * and in alignd.conf(5); keep the two in step.
 */
#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include "conf.h"
#include "inputs.h"
#include "log.h"

static int failf(char *err, size_t len, const char *fmt, ...) LOG_PRINTF(3, 4);
static int failf(char *err, size_t len, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, len, fmt, ap);
	va_end(ap);
	return -1;
}

int conf_parse_addr(const char *s, conf_addr *a, int allow_zero)
{
	if (align__parse_hostport(s, a->host, sizeof a->host, &a->port, allow_zero))
		return -1;
	snprintf(a->text, sizeof a->text, "%s", s);
	return 0;
}

static int parse_uint(const char *s, unsigned max, unsigned *out)
{
	size_t v;
	if (align__parse_bytes(s, &v) || v > max || strpbrk(s, "kKmMgG"))
		return -1;
	*out = (unsigned)v;
	return 0;
}

static void defaults(conf *c)
{
	memset(c, 0, sizeof *c);
	conf_parse_addr("127.0.0.1:7070", &c->listen, 1);
	c->index = -1;
	c->max_message = (size_t)64 << 20;
	c->max_volume = (size_t)1 << 30;
	c->max_clients = 16;
	c->timeout = 30;
	c->client_timeout = 30;
	c->peer_timeout = 10;
	c->handshake_timeout = 2;
	c->max_frame_pixels = (size_t)4 << 20;
	c->client_queue = (size_t)64 << 20;
	c->max_inflight = 8;
	c->compress_min = 0; /* deflate is slower than the links rings run on */
	c->log_level = LOG_LEVEL_INFO;
	snprintf(c->data_dir, sizeof c->data_dir, "/var/lib/alignd");
}

static int directive(conf *c, char *key, char *val, char *err, size_t elen,
                     const char *where, unsigned no)
{
	if (!val)
		return failf(err, elen, "%s: '%s' needs a value", where, key);
	if (strcmp(key, "listen") == 0) {
		if (conf_parse_addr(val, &c->listen, 1))
			return failf(err, elen, "%s: bad address '%s' (want host:port)", where, val);
		c->listen.line = no;
	} else if (strcmp(key, "node") == 0) {
		if (c->nodes == CONF_MAX_NODES)
			return failf(err, elen, "%s: more than %d nodes", where, CONF_MAX_NODES);
		conf_addr *a = realloc(c->node, (c->nodes + 1) * sizeof *a);
		if (!a)
			return failf(err, elen, "%s: out of memory", where);
		c->node = a;
		if (conf_parse_addr(val, &c->node[c->nodes], 0))
			return failf(err, elen, "%s: bad address '%s' (want host:port, port > 0)",
			             where, val);
		c->node[c->nodes++].line = no;
	} else if (strcmp(key, "index") == 0) {
		unsigned v;
		if (parse_uint(val, CONF_MAX_NODES - 1, &v))
			return failf(err, elen, "%s: bad index '%s'", where, val);
		c->index = (int)v;
	} else if (strcmp(key, "max-message") == 0) {
		if (align__parse_bytes(val, &c->max_message) || c->max_message < 4096 ||
		    c->max_message > ((size_t)1 << 30))
			return failf(err, elen, "%s: max-message must be 4K..1G", where);
	} else if (strcmp(key, "max-volume") == 0) {
		if (align__parse_bytes(val, &c->max_volume) || c->max_volume == 0)
			return failf(err, elen, "%s: bad size '%s'", where, val);
	} else if (strcmp(key, "max-clients") == 0) {
		if (parse_uint(val, 65535, &c->max_clients) || !c->max_clients)
			return failf(err, elen, "%s: max-clients must be 1..65535", where);
	} else if (strcmp(key, "timeout") == 0) {
		if (parse_uint(val, 86400, &c->timeout) || !c->timeout)
			return failf(err, elen, "%s: timeout must be 1..86400 seconds", where);
	} else if (strcmp(key, "client-timeout") == 0) {
		if (parse_uint(val, 86400, &c->client_timeout) || !c->client_timeout)
			return failf(err, elen, "%s: client-timeout must be 1..86400 seconds", where);
	} else if (strcmp(key, "peer-timeout") == 0) {
		if (parse_uint(val, 86400, &c->peer_timeout) || c->peer_timeout < 2)
			return failf(err, elen, "%s: peer-timeout must be 2..86400 seconds", where);
	} else if (strcmp(key, "handshake-timeout") == 0) {
		if (parse_uint(val, 600, &c->handshake_timeout) || !c->handshake_timeout)
			return failf(err, elen, "%s: handshake-timeout must be 1..600 seconds", where);
	} else if (strcmp(key, "max-frame-pixels") == 0) {
		if (align__parse_bytes(val, &c->max_frame_pixels) || !c->max_frame_pixels)
			return failf(err, elen, "%s: bad max-frame-pixels '%s'", where, val);
	} else if (strcmp(key, "client-queue") == 0) {
		if (align__parse_bytes(val, &c->client_queue) || c->client_queue < 4096 ||
		    c->client_queue > ((size_t)4 << 30))
			return failf(err, elen, "%s: client-queue must be 4K..4G", where);
	} else if (strcmp(key, "max-inflight") == 0) {
		if (parse_uint(val, 1024, &c->max_inflight) || !c->max_inflight)
			return failf(err, elen, "%s: max-inflight must be 1..1024", where);
	} else if (strcmp(key, "key") == 0) {
		if (strlen(val) >= sizeof c->key_file)
			return failf(err, elen, "%s: path too long", where);
		strcpy(c->key_file, val);
		c->key_line = no;
	} else if (strcmp(key, "compress-threshold") == 0) {
		if (align__parse_bytes(val, &c->compress_min))
			return failf(err, elen, "%s: bad size '%s'", where, val);
	} else if (strcmp(key, "log-level") == 0) {
		if (strcmp(val, "warn") == 0)
			c->log_level = LOG_LEVEL_WARN;
		else if (strcmp(val, "info") == 0)
			c->log_level = LOG_LEVEL_INFO;
		else if (strcmp(val, "debug") == 0)
			c->log_level = LOG_LEVEL_DEBUG;
		else
			return failf(err, elen, "%s: log-level is warn, info or debug", where);
	} else if (strcmp(key, "log-file") == 0) {
		if (strlen(val) >= sizeof c->log_file)
			return failf(err, elen, "%s: path too long", where);
		strcpy(c->log_file, val);
		c->log_file_line = no;
	} else if (strcmp(key, "data-dir") == 0) {
		if (strlen(val) >= sizeof c->data_dir)
			return failf(err, elen, "%s: path too long", where);
		strcpy(c->data_dir, strcmp(val, "none") ? val : "");
		c->data_dir_line = no;
	} else {
		return failf(err, elen, "%s: unknown directive '%s'", where, key);
	}
	return 0;
}

/* A line's problem, one, into err after the bad ones before it, a line
 * each. */
static void also(char *err, size_t elen, const char *one, unsigned *bad)
{
	size_t at = *bad ? strlen(err) : 0;
	if (at + 1 < elen)
		snprintf(err + at, elen - at, "%s%s", *bad ? "\n" : "", one);
	++*bad;
}

int conf_parse(conf *c, const char *name, const char *text, size_t len,
               char *err, size_t elen)
{
	defaults(c);
	c->path = name;
	/* Lines as fgets() into this buffer would take them: at most
	 * sizeof line - 2 characters before the LF. */
	char line[2048], where[1100], one[1200];
	unsigned no = 1, bad = 0;
	/* Every line is read, each problem named: a file is mended at once. */
	for (size_t pos = 0; pos < len; no++) {
		const char *nl = memchr(text + pos, '\n', len - pos);
		size_t n = nl ? (size_t)(nl - (text + pos)) : len - pos;
		const char *at = text + pos;
		pos += n + 1;
		snprintf(where, sizeof where, "%s:%u", name, no);
		if (n > sizeof line - 2) {
			failf(one, sizeof one, "%s: line too long", where);
			also(err, elen, one, &bad);
			continue;
		}
		if (memchr(at, '\0', n)) {
			failf(one, sizeof one, "%s: NUL byte", where);
			also(err, elen, one, &bad);
			continue;
		}
		memcpy(line, at, n);
		line[n] = '\0';
		char *hash = strchr(line, '#');
		if (hash)
			*hash = '\0';
		char *key = strtok(line, " \t\r\n"), *val = strtok(NULL, " \t\r\n");
		if (!key)
			continue;
		int r = val && strtok(NULL, " \t\r\n")
		            ? failf(one, sizeof one, "%s: '%s' takes one value", where, key)
		            : directive(c, key, val, one, sizeof one, where, no);
		if (r)
			also(err, elen, one, &bad);
	}
	int rc = bad ? -1 : 0;
	if (rc == 0 && c->nodes == 0)
		rc = failf(err, elen, "%s: no 'node' lines: the ring needs at least one", name);
	if (rc == 0) {
		/* Every node must list the same ring in the same order. */
		uLong crc = crc32(0L, Z_NULL, 0);
		for (unsigned i = 0; i < c->nodes; i++) {
			crc = crc32(crc, (const Bytef *)c->node[i].text, (uInt)strlen(c->node[i].text));
			crc = crc32(crc, (const Bytef *)"\n", 1);
		}
		c->ring_id = (uint32_t)crc;
	}
	if (rc)
		conf_free(c);
	return rc;
}

int conf_load(conf *c, const char *path, char *err, size_t elen)
{
	defaults(c);
	FILE *f = fopen(path, "r");
	if (!f)
		return failf(err, elen, "%s: %s", path, strerror(errno));
	/* One byte more than the limit, to tell a file at the limit from a
	 * longer one. */
	char *text = malloc(CONF_FILE_MAX + 1);
	if (!text) {
		fclose(f);
		return failf(err, elen, "%s: out of memory", path);
	}
	size_t len = fread(text, 1, CONF_FILE_MAX + 1, f);
	int rc = 0;
	if (ferror(f))
		rc = failf(err, elen, "%s: read error", path);
	else if (len > CONF_FILE_MAX)
		rc = failf(err, elen, "%s: larger than %u bytes", path, CONF_FILE_MAX);
	fclose(f);
	if (rc == 0)
		rc = conf_parse(c, path, text, len, err, elen);
	free(text);
	return rc;
}

void conf_free(conf *c)
{
	free(c->node);
	c->node = NULL;
	c->nodes = 0;
}

int conf_resolve(const conf_addr *a, struct sockaddr_storage *out)
{
	struct addrinfo hints, *res;
	char port[8];
	memset(&hints, 0, sizeof hints);
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_STREAM;
	snprintf(port, sizeof port, "%u", a->port);
	if (getaddrinfo(a->host, port, &hints, &res) != 0)
		return -1;
	memcpy(out, res->ai_addr, res->ai_addrlen);
	freeaddrinfo(res);
	return 0;
}

/* "file:12" for a directive, "file" for a default. */
static const char *at(char *buf, size_t len, const char *file, unsigned line)
{
	if (line)
		snprintf(buf, len, "%s:%u", file, line);
	else
		snprintf(buf, len, "%s", file);
	return buf;
}

/* The address and port of s, IPv4 mapped into IPv6, so that 127.0.0.1,
 * localhost and ::ffff:127.0.0.1 compare equal; any: the wildcard. */
static void endpoint(const struct sockaddr_storage *s, unsigned char a[16], unsigned *port,
                     int *any)
{
	static const unsigned char mapped[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff};
	if (s->ss_family == AF_INET) {
		const struct sockaddr_in *v4 = (const struct sockaddr_in *)s;
		memcpy(a, mapped, 12);
		memcpy(a + 12, &v4->sin_addr, 4);
		*port = ntohs(v4->sin_port);
	} else {
		const struct sockaddr_in6 *v6 = (const struct sockaddr_in6 *)s;
		memcpy(a, &v6->sin6_addr, 16);
		*port = ntohs(v6->sin6_port);
	}
	static const unsigned char zero[16];
	*any = !memcmp(a, zero, 16) || (!memcmp(a, mapped, 12) && !memcmp(a + 12, zero, 4));
}

/* Would binding one take the other's port? */
static int alias(const struct sockaddr_storage *x, const struct sockaddr_storage *y)
{
	unsigned char a[16], b[16];
	unsigned pa, pb;
	int wa, wb;
	endpoint(x, a, &pa, &wa);
	endpoint(y, b, &pb, &wb);
	return pa == pb && pa != 0 && (wa || wb || !memcmp(a, b, 16));
}

static int check_addrs(const conf *c, const char *file, char *err, size_t elen)
{
	char w[1100];
	struct sockaddr_storage *ss = calloc(c->nodes + 1, sizeof *ss);
	if (!ss)
		return failf(err, elen, "%s: out of memory", file);
	int rc = 0;
	for (unsigned i = 0; rc == 0 && i <= c->nodes; i++) {
		const conf_addr *a = i < c->nodes ? &c->node[i] : &c->listen;
		if (conf_resolve(a, &ss[i]) != 0)
			rc = failf(err, elen, "%s: cannot resolve %s", at(w, sizeof w, file, a->line),
			           a->text);
		for (unsigned j = 0; rc == 0 && j < i; j++) {
			if (!alias(&ss[i], &ss[j]))
				continue;
			if (i < c->nodes)
				rc = failf(err, elen, "%s: node %s is node %u's endpoint %s again "
				           "(line %u): every node needs its own", at(w, sizeof w, file, a->line),
				           a->text, j, c->node[j].text, c->node[j].line);
			else
				rc = failf(err, elen, "%s: listen %s takes node %u's ring port (%s, line %u): "
				           "clients need a port of their own", at(w, sizeof w, file, a->line),
				           a->text, j, c->node[j].text, c->node[j].line);
		}
	}
	free(ss);
	return rc;
}

/* Can this process create files in dir (W_OK|X_OK, which counts read-only
 * mounts such as systemd's ProtectSystem= too)? */
static int check_dir(const char *dir, const char *what, const char *where, char *err,
                     size_t elen)
{
	struct stat st;
	if (stat(dir, &st) != 0)
		return failf(err, elen, "%s: %s %s: %s", where, what, dir, strerror(errno));
	if (!S_ISDIR(st.st_mode))
		return failf(err, elen, "%s: %s %s is not a directory", where, what, dir);
	if (access(dir, W_OK | X_OK) != 0)
		return failf(err, elen, "%s: %s %s is not writable: %s", where, what, dir,
		             strerror(errno));
	return 0;
}

/* A relative path as one from where alignd started: it runs from / once in
 * the background. */
static int absolute(char *path, size_t size, const char *where, char *err, size_t elen)
{
	char cwd[1024], buf[2100];
	if (!path[0] || path[0] == '/')
		return 0;
	if (!getcwd(cwd, sizeof cwd))
		return failf(err, elen, "%s: %s: %s", where, path, strerror(errno));
	snprintf(buf, sizeof buf, "%s/%s", cwd, path);
	if (strlen(buf) >= size)
		return failf(err, elen, "%s: %s: path too long", where, path);
	strcpy(path, buf);
	return 0;
}

int conf_check(conf *c, const char *file, char *err, size_t elen)
{
	char w[1100];
	const char *sd = getenv("STATE_DIRECTORY");
	if (!c->data_dir_line && sd && *sd) /* systemd's StateDirectory=, first of a list */
		snprintf(c->data_dir, sizeof c->data_dir, "%.*s", (int)strcspn(sd, ":"), sd);
	if (strncmp(c->key_file, "credential:", 11) == 0) {
		const char *name = c->key_file + 11, *dir = getenv("CREDENTIALS_DIRECTORY");
		if (!*name || strchr(name, '/') || !strcmp(name, ".") || !strcmp(name, ".."))
			return failf(err, elen, "%s: key %s: not a credential name",
			             at(w, sizeof w, file, c->key_line), c->key_file);
		if (!dir || !*dir)
			return failf(err, elen, "%s: key %s, but no $CREDENTIALS_DIRECTORY: systemd sets "
			             "it for a unit with LoadCredential=%s, when it finds the credential "
			             "(/etc/credstore/%s)", at(w, sizeof w, file, c->key_line), c->key_file,
			             name, name);
		snprintf(c->key_path, sizeof c->key_path, "%s/%s", dir, name);
	} else {
		snprintf(c->key_path, sizeof c->key_path, "%s", c->key_file);
	}
	if (check_addrs(c, file, err, elen) ||
	    absolute(c->data_dir, sizeof c->data_dir, at(w, sizeof w, file, c->data_dir_line),
	             err, elen) ||
	    absolute(c->log_file, sizeof c->log_file, at(w, sizeof w, file, c->log_file_line),
	             err, elen))
		return -1;
	if (c->data_dir[0] && check_dir(c->data_dir, "data-dir",
	                                at(w, sizeof w, file, c->data_dir_line), err, elen)) {
		if (!c->data_dir_line) /* say how to get rid of a default that fails */
			snprintf(err + strlen(err), elen - strlen(err), " (the default; name one with "
			         "'data-dir DIR', or 'data-dir none' to save nothing)");
		return -1;
	}
	if (c->log_file[0]) {
		at(w, sizeof w, file, c->log_file_line);
		struct stat st;
		if (stat(c->log_file, &st) == 0) {
			if (S_ISDIR(st.st_mode) || access(c->log_file, W_OK) != 0)
				return failf(err, elen, "%s: log-file %s: %s", w, c->log_file,
				             S_ISDIR(st.st_mode) ? strerror(EISDIR) : strerror(errno));
		} else {
			char dir[1024];
			const char *slash = strrchr(c->log_file, '/');
			if (!slash)
				snprintf(dir, sizeof dir, ".");
			else
				snprintf(dir, sizeof dir, "%.*s", slash == c->log_file ? 1 :
				         (int)(slash - c->log_file), c->log_file);
			if (check_dir(dir, "log-file's directory", w, err, elen))
				return -1;
		}
	}
	return 0;
}
