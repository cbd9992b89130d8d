/*
 * Frames to files or to the PPM stream (frameout.h).  The 8-bit bytes come
 * from the library (align_frame_srgb8: one sRGB rule for PNG, PPM files and
 * the stream); PNG is libpng's, which libalign does not link.
 */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <png.h>
#include <pthread.h>
#include <setjmp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include "frameout.h"
#include "seterr.h"

int frameout_path(const char *pat, unsigned long i, char *buf, size_t len)
{
	/* Exactly one %[0]N d conversion and %% escapes: never a format string
	 * handed to printf as it came. */
	size_t o = 0;
	int convs = 0;
	for (const char *p = pat; *p; p++) {
		char tmp[32];
		size_t n;
		if (*p != '%') {
			tmp[0] = *p, tmp[1] = 0;
		} else if (p[1] == '%') {
			tmp[0] = '%', tmp[1] = 0;
			p++;
		} else {
			const char *q = p + 1;
			int zero = *q == '0', width = 0;
			while (isdigit((unsigned char)*q) && width < 100)
				width = width * 10 + (*q++ - '0');
			if (*q != 'd' || width > 20 || convs++)
				return -1;
			snprintf(tmp, sizeof tmp, zero ? "%0*lu" : "%*lu", width, i);
			p = q;
		}
		n = strlen(tmp);
		if (o + n >= len)
			return -1;
		memcpy(buf + o, tmp, n);
		o += n;
	}
	buf[o] = 0;
	return convs == 1 ? 0 : -1;
}

int frameout_kind(const char *out, char *msg, size_t len)
{
	static const char *const ext[] = {".exr", ".png", ".ppm"};
	char probe[1100];
	if (strcmp(out, "-") == 0)
		return FRAMEOUT_STREAM;
	const char *base = strrchr(out, '/'), *dot;
	dot = strrchr(base ? base + 1 : out, '.');
	if (frameout_path(out, 0, probe, sizeof probe) == 0 && dot)
		for (int k = 0; k < 3; k++)
			if (strcasecmp(dot, ext[k]) == 0)
				return FRAMEOUT_EXR + k;
	snprintf(msg, len, "out '%s': want '-' (a PPM stream on standard output) or a "
	         "path with one %%d ending in .exr, .png or .ppm (e.g. frames/%%04d.png)", out);
	return -1;
}

/* mkdir -p of the directory part of path; "" when there is none. */
static int make_dirs(frameout *o, const char *path, align_error *err)
{
	char dir[sizeof o->dir];
	const char *slash = strrchr(path, '/');
	size_t n = slash ? (size_t)(slash - path) : 0;
	if (n >= sizeof dir)
		return set_err(err, ALIGN_ELIMIT, "%s: path too long", path);
	memcpy(dir, path, n);
	dir[n] = 0;
	if (strcmp(dir, o->dir) == 0)
		return 0;
	for (size_t k = 1; k <= n; k++) {
		if (dir[k] != '/' && dir[k] != 0)
			continue;
		dir[k] = 0;
		struct stat sb;
		int bad = mkdir(dir, 0777) != 0, e = errno, there = bad && stat(dir, &sb) == 0;
		/* Already there (EEXIST, or EACCES from a parent we may not
		 * write) is fine when it is a directory; when it is something
		 * else, that is what to say, not EEXIST. */
		if (there && S_ISDIR(sb.st_mode))
			bad = 0;
		const char *is = !bad || !there ? NULL : S_ISREG(sb.st_mode) ? "a regular file"
		               : S_ISCHR(sb.st_mode) ? "a character device" : "something else";
		if (k < n)
			dir[k] = '/';
		if (bad && is)
			return set_err(err, ALIGN_EIO, "%.*s (for %s) is %s, not a directory", (int)k, dir,
			               path, is);
		if (bad)
			return set_err(err, ALIGN_EIO, "cannot create the directory %.*s for %s: %s",
			            (int)k, dir, path, strerror(e));
	}
	memcpy(o->dir, dir, n + 1);
	return 0;
}

const char *const frameout_compressions[] = {"none", "rle", "zips", "zip", "piz", NULL};

int frameout_compression(const char *name)
{
	for (int k = 0; frameout_compressions[k]; k++)
		if (strcmp(name, frameout_compressions[k]) == 0)
			return k;
	return -1;
}

int frameout_open(frameout *o, const char *out, int half, int compression,
                  const float background[3], align_error *err)
{
	char path[sizeof o->out + 32];
	memset(o, 0, sizeof *o);
	if ((o->kind = frameout_kind(out, err->msg, sizeof err->msg)) < 0)
		return err->code = ALIGN_EINVAL;
	if (compression < ALIGN_EXR_NONE || compression > ALIGN_EXR_PIZ)
		return set_err(err, ALIGN_EINVAL, "unknown EXR compression %d", compression);
	snprintf(o->out, sizeof o->out, "%s", out);
	o->half = half;
	o->compression = compression;
	memcpy(o->background, background, sizeof o->background);
	if (o->kind == FRAMEOUT_STREAM)
		return 0;
	if (frameout_path(out, 0, path, sizeof path))
		return set_err(err, ALIGN_EINVAL, "out '%s': path too long", out);
	return make_dirs(o, path, err);
}

/* ---- PNG through libpng: its errors longjmp back to put_png(). */

typedef struct png_io {
	FILE *fp;
	int err_no;         /* errno of a failed write, or 0 */
	char msg[128];      /* libpng's message */
	jmp_buf jb;
} png_io;

static void png_fail(png_structp png, png_const_charp msg)
{
	png_io *io = png_get_error_ptr(png);
	snprintf(io->msg, sizeof io->msg, "%s", msg);
	longjmp(io->jb, 1);
}

/* libpng's warnings concern its input, ours and well-formed: not shown. */
static void png_quiet(png_structp png, png_const_charp msg)
{
	(void)png;
	(void)msg;
}

static void png_put(png_structp png, png_bytep data, size_t n)
{
	png_io *io = png_get_io_ptr(png);
	if (fwrite(data, 1, n, io->fp) != n) {
		io->err_no = errno ? errno : EIO;
		png_error(png, "write failed");
	}
}

static void png_flush(png_structp png)
{
	(void)png;
}

/* Nothing here changes after setjmp(), so nothing needs to be volatile. */
static int put_png(png_structp png, png_infop info, png_io *io, size_t w, size_t h,
                   png_bytep *rows, const unsigned char bg[3])
{
	if (setjmp(io->jb))
		return -1;
	png_set_write_fn(png, io, png_put, png_flush);
	png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8,
	             PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
	             PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	/* sRGB, so that a colour-managed viewer takes the bytes as they are;
	 * the background as bKGD, what a viewer may show behind the alpha. */
	png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
	png_color_16 b = {0, bg[0], bg[1], bg[2], 0};
	png_set_bKGD(png, info, &b);
	/* Frames come as fast as they render: zlib's fastest level, which
	 * keeps most of the size a volume's empty surround saves. */
	png_set_compression_level(png, 1);
	png_set_rows(png, info, rows);
	png_write_png(png, info, PNG_TRANSFORM_IDENTITY, NULL);
	return 0;
}

/* What a frame file is written from: a float frame, or (px not NULL) its
 * 8-bit pixels already encoded as the format wants them (align_frame_srgb8
 * with 4 channels for PNG, 3 over the background for PPM). */
typedef struct pic {
	const align_frame *f;
	const unsigned char *px;
	size_t w, h;
} pic;

static int fill_png(FILE *fp, const frameout *o, const pic *pc, align_error *err)
{
	/* The background as the PPM shows it: a transparent pixel over it. */
	float clear[4] = {0, 0, 0, 0};
	align_frame one = {1, 1, clear};
	unsigned char bg[3];
	const align_frame *f = pc->f;
	unsigned char *own = pc->px ? NULL : malloc(pc->w * pc->h * 4);
	unsigned char *px = pc->px ? (unsigned char *)pc->px : own;
	png_bytep *rows = malloc(pc->h * sizeof *rows);
	int rc = !px || !rows ? set_err(err, ALIGN_ENOMEM, "out of memory") : 0;
	if (!rc && own)
		rc = align_frame_srgb8(f, 4, o->background, own, err);
	if (!rc)
		rc = align_frame_srgb8(&one, 3, o->background, bg, err);
	png_io io = {.fp = fp};
	png_structp png = NULL;
	png_infop info = NULL;
	if (!rc && (!(png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &io, png_fail,
	                                            png_quiet)) ||
	            !(info = png_create_info_struct(png))))
		rc = set_err(err, ALIGN_ENOMEM, "out of memory");
	if (!rc) {
		for (size_t j = 0; j < pc->h; j++)
			rows[j] = px + j * pc->w * 4;
		if (put_png(png, info, &io, pc->w, pc->h, rows, bg))
			rc = io.err_no ? set_err(err, ALIGN_EIO, "%s", strerror(io.err_no))
			               : set_err(err, ALIGN_EIO, "libpng: %s", io.msg);
	}
	png_destroy_write_struct(&png, &info);
	free(rows);
	free(own);
	return rc;
}

/* A PPM frame as align_frame_write_ppm() writes it, from its bytes. */
static int put_ppm8(FILE *fp, const pic *pc, align_error *err)
{
	size_t n = pc->w * pc->h * 3;
	if (fprintf(fp, "P6\n%zu %zu\n255\n", pc->w, pc->h) < 0 || fwrite(pc->px, 1, n, fp) != n ||
	    fflush(fp) != 0)
		return set_err(err, ALIGN_EIO, "writing the PPM frame: %s", strerror(errno));
	return 0;
}

static int fill_ppm(FILE *fp, const frameout *o, const pic *pc, align_error *err)
{
	return pc->px ? put_ppm8(fp, pc, err) : align_frame_write_ppm(pc->f, fp, o->background, err);
}

/*
 * fill() into "<path>.tmp-<pid>", renamed over path once complete, as
 * align_frame_write_exr() does it.  One process writes its frames one at a
 * time, so the pid makes the name unique; one left by a crashed process of
 * the same pid is replaced.  O_EXCL never follows a link planted there.
 */
static int write_file(const frameout *o, const pic *f, const char *path,
                      int (*fill)(FILE *, const frameout *, const pic *, align_error *),
                      align_error *err)
{
	char tmp[sizeof o->out + 64];
	snprintf(tmp, sizeof tmp, "%s.tmp-%ld", path, (long)getpid());
	int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
	if (fd < 0 && errno == EEXIST && unlink(tmp) == 0)
		fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
	FILE *fp = fd >= 0 ? fdopen(fd, "wb") : NULL;
	if (!fp) {
		int e = errno;
		if (fd >= 0) {
			close(fd);
			unlink(tmp);
		}
		return set_err(err, ALIGN_EIO, "%s: cannot create a temporary file beside it: %s",
		            path, strerror(e));
	}
	int rc = fill(fp, o, f, err);
	if (fclose(fp) != 0 && !rc)
		rc = set_err(err, ALIGN_EIO, "%s: %s", path, strerror(errno));
	else if (rc) {
		char why[sizeof err->msg];
		snprintf(why, sizeof why, "%s", err->msg);
		set_err(err, rc, "%s: %s", path, why);
	} else if (rename(tmp, path) != 0)
		rc = set_err(err, ALIGN_EIO, "%s: cannot rename the finished frame onto it: %s",
		          path, strerror(errno));
	if (rc)
		unlink(tmp);
	return rc;
}

/* Frame f as number i, now, in the calling thread. */
static int write_now(frameout *o, const pic *f, unsigned long i, const char *quality,
                     align_error *err)
{
	const char *attrs[] = {"alignQuality", quality, NULL};
	char path[sizeof o->out + 32];
	int rc;
	if (o->kind == FRAMEOUT_STREAM) {
		rc = fill_ppm(stdout, o, f, err);
		if (!rc && fflush(stdout) != 0)
			rc = set_err(err, ALIGN_EIO, "standard output: %s", strerror(errno));
	} else if (frameout_path(o->out, i, path, sizeof path)) {
		rc = set_err(err, ALIGN_EINVAL, "out '%s': path too long", o->out);
	} else if ((rc = make_dirs(o, path, err)) == 0) {
		switch (o->kind) {
		case FRAMEOUT_EXR:
			rc = f->f ? align_frame_write_exr_attrs(f->f, path, o->half, o->compression,
			                                        quality ? attrs : NULL, err)
			          : set_err(err, ALIGN_EINVAL, "an EXR file needs a float frame");
			break;
		case FRAMEOUT_PNG: rc = write_file(o, f, path, fill_png, err); break;
		default:           rc = write_file(o, f, path, fill_ppm, err); break;
		}
	}
	if (rc) {
		char why[sizeof err->msg];
		snprintf(why, sizeof why, "%s", err->msg[0] ? err->msg : align_strerror(rc));
		set_err(err, rc, "frame %lu: %s", i, why);
		if (o->report)
			o->report(err->msg);
	}
	return rc;
}

/* ---- The writer thread: two buffers, filled by frameout_write() and
 * emptied in order.  Two are enough: one being written while the next
 * frame renders into the other; a third would only hold memory. */

#define NSLOT 2

struct frameout_q {
	pthread_t th;
	pthread_mutex_t mu;
	pthread_cond_t cv;
	align_frame *slot[NSLOT];
	unsigned char *px[NSLOT];     /* or 8-bit pixels */
	size_t pxcap[NSLOT];
	pic pic[NSLOT];               /* what slot t holds: slot[t] or px[t] */
	unsigned long index[NSLOT];
	const char *quality[NSLOT];
	size_t head, count; /* the next to write; how many wait */
	int stop, rc, returned; /* returned: rc went to a frameout_write() */
	align_error err;    /* the first failure */
};

static void *writer(void *arg)
{
	frameout *o = arg;
	frameout_q *q = o->q;
	/* Stopping signals go to the thread that waits for input. */
	sigset_t s;
	sigemptyset(&s);
	sigaddset(&s, SIGINT);
	sigaddset(&s, SIGTERM);
	sigaddset(&s, SIGHUP);
	pthread_sigmask(SIG_BLOCK, &s, NULL);
	pthread_mutex_lock(&q->mu);
	for (;;) {
		while (q->count == 0 && !q->stop)
			pthread_cond_wait(&q->cv, &q->mu);
		if (q->count == 0)
			break;
		size_t h = q->head;
		pthread_mutex_unlock(&q->mu);
		align_error e = {0, ""};
		/* Once a frame failed the rest are dropped: the caller stops. */
		int rc = q->rc ? 0 : write_now(o, &q->pic[h], q->index[h], q->quality[h], &e);
		pthread_mutex_lock(&q->mu);
		if (rc && !q->rc)
			q->rc = rc, q->err = e;
		q->head = (h + 1) % NSLOT;
		q->count--;
		pthread_cond_broadcast(&q->cv);
	}
	pthread_mutex_unlock(&q->mu);
	return NULL;
}

int frameout_start(frameout *o, void (*report)(const char *msg), align_error *err)
{
	o->report = report;
	frameout_q *q = calloc(1, sizeof *q);
	if (!q)
		return set_err(err, ALIGN_ENOMEM, "out of memory");
	pthread_mutex_init(&q->mu, NULL);
	pthread_cond_init(&q->cv, NULL);
	o->q = q;
	if (pthread_create(&q->th, NULL, writer, o) != 0) {
		o->q = NULL;
		pthread_cond_destroy(&q->cv);
		pthread_mutex_destroy(&q->mu);
		free(q);
		return set_err(err, ALIGN_ENOMEM, "cannot start the frame writer thread");
	}
	return 0;
}

/* Wait for a free slot: its index, or -1 with err set by an earlier
 * frame's failure. */
static int free_slot(frameout_q *q, align_error *err)
{
	pthread_mutex_lock(&q->mu);
	while (q->count == NSLOT && !q->rc)
		pthread_cond_wait(&q->cv, &q->mu);
	int rc = q->rc;
	if (rc) {
		*err = q->err;
		q->returned = 1;
	}
	pthread_mutex_unlock(&q->mu);
	/* The slot past the waiting ones is the caller's until published. */
	return rc ? rc : (int)((q->head + q->count) % NSLOT);
}

static void publish(frameout_q *q, size_t t, unsigned long i, const char *quality)
{
	pthread_mutex_lock(&q->mu);
	q->index[t] = i;
	q->quality[t] = quality;
	q->count++;
	pthread_cond_broadcast(&q->cv);
	pthread_mutex_unlock(&q->mu);
}

int frameout_write(frameout *o, const align_frame *f, unsigned long i, align_error *err)
{
	return frameout_write_q(o, f, i, NULL, err);
}

int frameout_write_q(frameout *o, const align_frame *f, unsigned long i, const char *quality,
                     align_error *err)
{
	frameout_q *q = o->q;
	pic p = {f, NULL, f->w, f->h};
	if (!q)
		return write_now(o, &p, i, quality, err);
	int rc = free_slot(q, err);
	if (rc < 0)
		return rc;
	size_t t = (size_t)rc;
	align_frame *s = q->slot[t];
	if (!s || s->w != f->w || s->h != f->h) {
		align_frame_destroy(s);
		q->slot[t] = NULL;
		if ((rc = align_frame_create(&q->slot[t], f->w, f->h)) != 0)
			return set_err(err, rc, "frame %lu: out of memory", i);
		s = q->slot[t];
	}
	memcpy(s->rgba, f->rgba, f->w * f->h * 4 * sizeof *f->rgba);
	q->pic[t] = (pic){s, NULL, f->w, f->h};
	publish(q, t, i, quality);
	return 0;
}

int frameout_write8(frameout *o, const unsigned char *px, size_t w, size_t h, unsigned long i,
                    align_error *err)
{
	frameout_q *q = o->q;
	pic p = {NULL, px, w, h};
	if (o->kind == FRAMEOUT_EXR)
		return set_err(err, ALIGN_EINVAL, "frame %lu: an EXR file needs a float frame", i);
	if (!q)
		return write_now(o, &p, i, NULL, err);
	int rc = free_slot(q, err);
	if (rc < 0)
		return rc;
	size_t t = (size_t)rc, n = w * h * frameout_channels(o);
	if (q->pxcap[t] < n) {
		unsigned char *b = realloc(q->px[t], n);
		if (!b)
			return set_err(err, ALIGN_ENOMEM, "frame %lu: out of memory", i);
		q->px[t] = b;
		q->pxcap[t] = n;
	}
	memcpy(q->px[t], px, n);
	q->pic[t] = (pic){NULL, q->px[t], w, h};
	publish(q, t, i, NULL);
	return 0;
}

int frameout_channels(const frameout *o)
{
	return o->kind == FRAMEOUT_PNG ? 4 : o->kind == FRAMEOUT_EXR ? 0 : 3;
}

int frameout_close(frameout *o, align_error *err)
{
	frameout_q *q = o->q;
	if (!q)
		return 0;
	pthread_mutex_lock(&q->mu);
	q->stop = 1;
	pthread_cond_broadcast(&q->cv);
	pthread_mutex_unlock(&q->mu);
	pthread_join(q->th, NULL);
	int rc = q->returned ? 0 : q->rc;
	if (rc)
		*err = q->err;
	for (int k = 0; k < NSLOT; k++) {
		align_frame_destroy(q->slot[k]);
		free(q->px[k]);
	}
	pthread_cond_destroy(&q->cv);
	pthread_mutex_destroy(&q->mu);
	free(q);
	o->q = NULL;
	return rc;
}
