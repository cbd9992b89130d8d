/* Helpers shared by the frame tests: a scratch directory, frames, files. */
#ifndef ALIGN_FRAMEUTIL_H
#define ALIGN_FRAMEUTIL_H

#include <dirent.h>
#include <math.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "testutil.h"

/* Created by setup(), removed with everything in it by teardown(). */
static char dir[] = "/tmp/align-frame-XXXXXX";

static inline int setup(void **state)
{
	(void)state;
	return mkdtemp(dir) ? 0 : -1;
}

static inline int teardown(void **state)
{
	(void)state;
	char cmd[128];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	return system(cmd) == 0 ? 0 : -1;
}

static inline const char *tpath(const char *name)
{
	static char buf[256];
	snprintf(buf, sizeof buf, "%s/%s", dir, name);
	return buf;
}

/* Number of entries of directory d whose name contains ".tmp-". */
static inline int temp_files(const char *d)
{
	DIR *dp = opendir(d);
	int n = 0;
	assert_non_null(dp);
	for (struct dirent *e; (e = readdir(dp));)
		n += strstr(e->d_name, ".tmp-") != NULL;
	closedir(dp);
	return n;
}

static inline int exists(const char *p)
{
	struct stat sb;
	return stat(p, &sb) == 0;
}

static inline align_frame *make(size_t w, size_t h)
{
	align_frame *f = NULL;
	AOK(align_frame_create(&f, w, h));
	return f;
}

/* A frame of arbitrary finite float bit patterns (signs, subnormals). */
static inline align_frame *random_frame(size_t w, size_t h, uint64_t seed)
{
	align_frame *f = make(w, h);
	for (size_t i = 0; i < w * h * 4; i++) {
		float v;
		do {
			uint32_t u = (uint32_t)(tu_rand(&seed) >> 32);
			memcpy(&v, &u, sizeof v);
		} while (!isfinite(v));
		f->rgba[i] = v;
	}
	return f;
}


/* Run exrheader on p (it must exist and accept the file); its output. */
static inline const char *exrheader(const char *p)
{
	static char out[8192];
	char cmd[512];
	snprintf(cmd, sizeof cmd, "exrheader '%s' 2>&1", p);
	FILE *fp = popen(cmd, "r");
	assert_non_null(fp);
	size_t n = fread(out, 1, sizeof out - 1, fp);
	out[n] = '\0';
	int st = pclose(fp);
	if (!WIFEXITED(st) || WEXITSTATUS(st) == 127)
		fail_msg("exrheader not found (install the package openexr)");
	if (WEXITSTATUS(st) != 0)
		fail_msg("exrheader rejected %s:\n%s", p, out);
	return out;
}

static inline void expect_in(const char *text, const char *needle)
{
	if (!strstr(text, needle))
		fail_msg("expected '%s' in:\n%s", needle, text);
}


static inline unsigned char *slurp(const char *p, size_t *len)
{
	FILE *fp = fopen(p, "rb");
	assert_non_null(fp);
	unsigned char *b = malloc(1 << 20);
	assert_non_null(b);
	*len = fread(b, 1, 1 << 20, fp);
	fclose(fp);
	return b;
}

static inline void spill(const char *p, const unsigned char *b, size_t len)
{
	FILE *fp = fopen(p, "wb");
	assert_non_null(fp);
	assert_int_equal(fwrite(b, 1, len, fp), len);
	fclose(fp);
}

#endif
