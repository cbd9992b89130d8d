/*
 * OpenEXR frame files through OpenEXRCore, the OpenEXR 3 C API
 * (align/frame.h).
 *
 * We hand OpenEXR our own read and write functions on a file descriptor
 * we opened: then every byte of I/O, and every errno, passes through here,
 * so failures can be reported with the system's reason; the temporary file
 * is ours to name, rename and remove; and OpenEXR's user_data is
 * unambiguously ours (its default file layer keeps its own handle there in
 * some 3.x versions).  The library must never print, so every context gets
 * an error handler: OpenEXR's default one writes to stderr.
 */
#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <openexr.h>

#include "internal.h"

/* The largest finite half; larger floats would be written as inf. */
#define HALF_MAX 65504.0f

struct io {
	int fd;
	int err_no;       /* errno of the first failed system call, or 0 */
	int64_t size;     /* read: file size */
	char msg[160];    /* read: first message OpenEXR reported */
};

/* ---- writing */

/*
 * Messages of a write context are dropped: in write mode OpenEXR may call
 * the handler with the context locked, so we must not call back into it
 * (exr_get_user_data) from there.  Write failures are ours to describe
 * anyway: the errno we saw, or OpenEXR's text for its code.
 */
static void quiet_handler(exr_const_context_t ctxt, exr_result_t code,
                          const char *msg)
{
	(void)ctxt;
	(void)code;
	(void)msg;
}

static int64_t fd_write(exr_const_context_t ctxt, void *ud, const void *buf,
                        uint64_t sz, uint64_t offset,
                        exr_stream_error_func_ptr_t error_cb)
{
	struct io *io = ud;
	const unsigned char *p = buf;
	uint64_t done = 0;
	(void)ctxt;
	(void)error_cb;
	while (done < sz) {
		off_t at = (off_t)(offset + done);
		if (at < 0 || (uint64_t)at != offset + done) {
			io->err_no = EFBIG;
			return -1;
		}
		size_t n = sz - done > (1u << 30) ? (1u << 30) : (size_t)(sz - done);
		ssize_t w = pwrite(io->fd, p + done, n, at);
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0) {
			if (!io->err_no)
				io->err_no = w < 0 ? errno : ENOSPC;
			return -1;
		}
		done += (uint64_t)w;
	}
	return (int64_t)done;
}

/*
 * Create "<path>.tmp-XXXXXX" exclusively.  mkstemp() would do, but it
 * creates mode 0600 and fixing that needs the umask, which cannot be read
 * without changing it (process-wide state); open() with 0666 applies it.
 * The name needs only to be unlikely to collide: O_EXCL makes it safe.
 */
static int open_temp(const char *path, char **name, int *fd, int *err_no)
{
	static const char abc[] = "abcdefghijklmnopqrstuvwxyz012345";
	size_t n = strlen(path);
	char *t = malloc(n + sizeof ".tmp-XXXXXX");
	if (!t)
		return ALIGN_ENOMEM;
	struct timespec ts;
	clock_gettime(CLOCK_REALTIME, &ts);
	uint64_t s = (uint64_t)getpid() * 0x9E3779B97F4A7C15u ^
	             (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 32) ^
	             (uint64_t)(uintptr_t)t;
	memcpy(t, path, n);
	memcpy(t + n, ".tmp-", 5);
	for (int attempt = 0; attempt < 100; attempt++) {
		/* splitmix64 step */
		uint64_t z = (s += 0x9E3779B97F4A7C15u);
		z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
		z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
		z ^= z >> 31;
		for (int k = 0; k < 6; k++)
			t[n + 5 + k] = abc[(z >> (5 * k)) & 31];
		t[n + 11] = '\0';
		int f = open(t, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
		if (f >= 0) {
			*name = t;
			*fd = f;
			return 0;
		}
		if (errno != EEXIST && errno != EINTR)
			break;
	}
	*err_no = errno;
	free(t);
	return ALIGN_EIO;
}

/* Define the part and write the header (the context's pixel setup);
 * *bad gets the index of a string attribute OpenEXR refused, else -1. */
static exr_result_t write_header(exr_context_t c, const align_frame *f,
                                 int half, exr_compression_t comp,
                                 const char *const *attrs, int *bad)
{
	static const char *const chan[4] = {"R", "G", "B", "A"};
	exr_pixel_type_t pt = half ? EXR_PIXEL_HALF : EXR_PIXEL_FLOAT;
	int part;
	exr_result_t rv = exr_add_part(c, NULL, EXR_STORAGE_SCANLINE, &part);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_initialize_required_attr_simple(
			c, part, (int32_t)f->w, (int32_t)f->h, comp);
	for (int k = 0; k < 4 && rv == EXR_ERR_SUCCESS; k++)
		rv = exr_add_channel(c, part, chan[k], pt,
		                     k == 3 ? EXR_PERCEPTUALLY_LINEAR :
		                     EXR_PERCEPTUALLY_LOGARITHMIC, 1, 1);
	*bad = -1;
	for (int i = 0; attrs && attrs[i] && rv == EXR_ERR_SUCCESS; i += 2)
		if ((rv = exr_attr_set_string(c, part, attrs[i], attrs[i + 1])) != EXR_ERR_SUCCESS)
			*bad = i;
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_write_header(c);
	return rv;
}

/* Channel name to our interleaved component: R, G, B, A -> 0..3. */
static int component(const char *name)
{
	if (!name || !name[0] || name[1])
		return -1;
	switch (name[0]) {
	case 'R': return 0;
	case 'G': return 1;
	case 'B': return 2;
	case 'A': return 3;
	default: return -1;
	}
}

/* Point the pipeline's channels at the frame rows of chunk ci. */
static void bind_channels(exr_coding_channel_info_t *ch, int n,
                          const align_frame *f, int64_t y0, int decode)
{
	for (int c = 0; c < n; c++) {
		int k = component(ch[c].channel_name);
		uint8_t *p = NULL;
		if (k >= 0)
			p = (uint8_t *)(f->rgba + ((size_t)y0 * f->w) * 4 + k);
		if (decode)
			ch[c].decode_to_ptr = p;
		else
			ch[c].encode_from_ptr = p;
		ch[c].user_pixel_stride = 4 * sizeof(float);
		ch[c].user_line_stride = (int32_t)(f->w * 4 * sizeof(float));
		ch[c].user_bytes_per_element = sizeof(float);
		ch[c].user_data_type = EXR_PIXEL_FLOAT;
	}
}

static exr_result_t write_pixels(exr_context_t c, const align_frame *f)
{
	exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
	exr_result_t rv = EXR_ERR_SUCCESS;
	int started = 0;
	/* Increasing-Y files must receive their chunks in order. */
	for (size_t y = 0; y < f->h && rv == EXR_ERR_SUCCESS;) {
		exr_chunk_info_t ci;
		rv = exr_write_scanline_chunk_info(c, 0, (int)y, &ci);
		if (rv != EXR_ERR_SUCCESS)
			break;
		rv = started ? exr_encoding_update(c, 0, &ci, &enc) :
		               exr_encoding_initialize(c, 0, &ci, &enc);
		if (rv != EXR_ERR_SUCCESS)
			break;
		bind_channels(enc.channels, enc.channel_count, f, ci.start_y, 0);
		if (!started)
			rv = exr_encoding_choose_default_routines(c, 0, &enc);
		started = 1;
		if (rv == EXR_ERR_SUCCESS)
			rv = exr_encoding_run(c, 0, &enc);
		y += (size_t)ci.height;
		if (ci.height <= 0)
			rv = EXR_ERR_INCORRECT_CHUNK;
	}
	if (started)
		exr_encoding_destroy(c, &enc);
	return rv;
}

int align_frame_write_exr(const align_frame *f, const char *path, int half,
                          align_error *err)
{
	return align_frame_write_exr_as(f, path, half, ALIGN_EXR_ZIP, err);
}

int align_frame_write_exr_as(const align_frame *f, const char *path, int half,
                             int compression, align_error *err)
{
	return align_frame_write_exr_attrs(f, path, half, compression, NULL, err);
}

int align_frame_write_exr_attrs(const align_frame *f, const char *path, int half,
                                int compression, const char *const *attrs,
                                align_error *err)
{
	static const exr_compression_t comps[] = {
		EXR_COMPRESSION_NONE, EXR_COMPRESSION_RLE, EXR_COMPRESSION_ZIPS,
		EXR_COMPRESSION_ZIP, EXR_COMPRESSION_PIZ,
	};
	if (compression < 0 || compression > ALIGN_EXR_PIZ)
		return align__fail(err, ALIGN_EINVAL, "unknown EXR compression %d",
		                   compression);
	if (!path || !path[0])
		return align__fail(err, ALIGN_EINVAL, "NULL or empty path");
	if (half != 0 && half != 1)
		return align__fail(err, ALIGN_EINVAL, "half must be 0 or 1, not %d",
		                   half);
	for (int i = 0; attrs && attrs[i]; i += 2) {
		size_t n = strlen(attrs[i]);
		if (!n || n > 31 || !attrs[i + 1])
			return align__fail(err, ALIGN_EINVAL, "EXR attribute %d: want a "
			                   "name of 1 to 31 bytes and a value", i / 2);
	}
	/* The renderer promises finite pixels; a file must never carry NaN or
	 * infinity (FLT_MAX: the largest finite float passes, inf does not). */
	int rc = align__frame_check(f, half ? HALF_MAX : FLT_MAX, err);
	if (rc < 0)
		return rc;

	/* Halves are rounded here, by the library's one rounding (the one a
	 * ring's half frames had), so OpenEXR gets floats it narrows exactly. */
	align_frame *hf = NULL;
	if (half && align_frame_create(&hf, f->w, f->h) != 0)
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	for (size_t k = 0; hf && k < f->w * f->h * 4; k++)
		hf->rgba[k] = align__half_to_float(align__half_from_float(f->rgba[k]));

	struct io io = {.fd = -1};
	char *tmp = NULL;
	char eb[128];
	rc = open_temp(path, &tmp, &io.fd, &io.err_no);
	if (rc == ALIGN_ENOMEM || rc < 0)
		align_frame_destroy(hf);
	if (rc == ALIGN_ENOMEM)
		return align__fail(err, rc, "out of memory");
	if (rc < 0)
		return align__fail(err, rc, "%s: cannot create a temporary file "
		                   "beside it: %s", path,
		                   align__syserr(io.err_no, eb, sizeof eb));

	exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
	init.error_handler_fn = quiet_handler;
	init.user_data = &io;
	init.write_fn = fd_write;
	exr_context_t c = NULL;
	int bad = -1;
	exr_result_t rv = exr_start_write(&c, tmp, EXR_WRITE_FILE_DIRECTLY,
	                                  &init);
	if (rv == EXR_ERR_SUCCESS)
		rv = write_header(c, f, half, comps[compression], attrs, &bad);
	if (rv == EXR_ERR_SUCCESS)
		rv = write_pixels(c, hf ? hf : f);
	/* exr_finish() writes the chunk offset table: it can fail too. */
	exr_result_t fin = exr_finish(&c);
	align_frame_destroy(hf);
	if (rv == EXR_ERR_SUCCESS)
		rv = fin;
	if (close(io.fd) != 0 && rv == EXR_ERR_SUCCESS) {
		io.err_no = errno;
		rv = EXR_ERR_WRITE_IO;
	}

	if (rv == EXR_ERR_SUCCESS) {
		if (rename(tmp, path) == 0) {
			free(tmp);
			return 0;
		}
		io.err_no = errno;
		rc = align__fail(err, ALIGN_EIO, "%s: cannot rename the finished "
		                 "frame onto it: %s", path,
		                 align__syserr(io.err_no, eb, sizeof eb));
	} else if (rv == EXR_ERR_OUT_OF_MEMORY) {
		rc = align__fail(err, ALIGN_ENOMEM, "out of memory");
	} else if (bad >= 0) { /* a standard attribute's name, of another type */
		rc = align__fail(err, ALIGN_EINVAL, "EXR attribute '%s': %s", attrs[bad],
		                 exr_get_default_error_message(rv));
	} else if (io.err_no) {
		rc = align__fail(err, ALIGN_EIO, "%s: writing %s: %s", path, tmp,
		                 align__syserr(io.err_no, eb, sizeof eb));
	} else {
		rc = align__fail(err, ALIGN_EIO, "%s: OpenEXR: %s", path,
		                 exr_get_default_error_message(rv));
	}
	unlink(tmp);
	free(tmp);
	return rc;
}

/* ---- reading */

/* Read contexts are not locked by OpenEXR, so asking for user_data here is
 * safe; the first message is kept (later ones tend to be consequences). */
static void keep_handler(exr_const_context_t ctxt, exr_result_t code,
                         const char *msg)
{
	void *ud = NULL;
	(void)code;
	if (!ctxt || exr_get_user_data(ctxt, &ud) != EXR_ERR_SUCCESS || !ud)
		return;
	struct io *io = ud;
	if (!io->msg[0] && msg)
		snprintf(io->msg, sizeof io->msg, "%s", msg);
}

static int64_t fd_read(exr_const_context_t ctxt, void *ud, void *buf,
                       uint64_t sz, uint64_t offset,
                       exr_stream_error_func_ptr_t error_cb)
{
	struct io *io = ud;
	unsigned char *p = buf;
	uint64_t done = 0;
	(void)ctxt;
	(void)error_cb;
	while (done < sz) {
		off_t at = (off_t)(offset + done);
		if (at < 0 || (uint64_t)at != offset + done)
			break;  /* beyond any file we can hold: a short read */
		size_t n = sz - done > (1u << 30) ? (1u << 30) : (size_t)(sz - done);
		ssize_t r = pread(io->fd, p + done, n, at);
		if (r < 0 && errno == EINTR)
			continue;
		if (r < 0) {
			if (!io->err_no)
				io->err_no = errno;
			return -1;
		}
		if (r == 0)
			break;
		done += (uint64_t)r;
	}
	return (int64_t)done;
}

static int64_t fd_size(exr_const_context_t ctxt, void *ud)
{
	(void)ctxt;
	return ((struct io *)ud)->size;
}

/* Our code and message for an OpenEXR failure while reading path. */
static int read_fail(align_error *err, const char *path, exr_result_t rv,
                     const struct io *io)
{
	char eb[128];
	const char *why = io->msg[0] ? io->msg : exr_get_default_error_message(rv);
	switch (rv) {
	case EXR_ERR_OUT_OF_MEMORY:
		return align__fail(err, ALIGN_ENOMEM, "%s: out of memory", path);
	case EXR_ERR_READ_IO:
		if (io->err_no)
			return align__fail(err, ALIGN_EIO, "%s: %s", path,
			                   align__syserr(io->err_no, eb, sizeof eb));
		return align__fail(err, ALIGN_ETRUNCATED, "%s: file ends early (%s)",
		                   path, why);
	case EXR_ERR_FEATURE_NOT_IMPLEMENTED:
		return align__fail(err, ALIGN_EUNSUPPORTED, "%s: %s", path, why);
	default:
		/* OpenEXR met the end where it needed more, or finds a chunk's
		 * data past the file's size: the file ends early.  (Its reads
		 * ahead pass the end of any small file, so a short read alone
		 * says nothing.) */
		if (strstr(why, "End of file") ||
		    (rv == EXR_ERR_BAD_CHUNK_LEADER && strstr(why, "file size")))
			return align__fail(err, ALIGN_ETRUNCATED, "%s: file ends early (%s)", path,
			                   why);
		return align__fail(err, ALIGN_EFORMAT, "%s: not a readable OpenEXR "
		                   "file: %s", path, why);
	}
}

/* Check the part's layout; fill the R, G, B, A presence flags. */
static int check_layout(exr_context_t c, const char *path,
                        const exr_attr_box2i_t *dw, int have[4],
                        align_error *err)
{
	exr_storage_t st;
	const exr_attr_chlist_t *cl = NULL;
	if (exr_get_storage(c, 0, &st) != EXR_ERR_SUCCESS ||
	    exr_get_channels(c, 0, &cl) != EXR_ERR_SUCCESS || !cl)
		return align__fail(err, ALIGN_EFORMAT, "%s: no image part", path);
	if (st != EXR_STORAGE_SCANLINE)
		return align__fail(err, ALIGN_EUNSUPPORTED, "%s: not a scanline "
		                   "image (tiled or deep)", path);
	int64_t w = (int64_t)dw->max.x - dw->min.x + 1;
	int64_t h = (int64_t)dw->max.y - dw->min.y + 1;
	if (w < 1 || h < 1 || w > (int64_t)ALIGN_FRAME_MAX_SIDE ||
	    h > (int64_t)ALIGN_FRAME_MAX_SIDE)
		return align__fail(err, ALIGN_EDIMS, "%s: data window %lld x %lld "
		                   "is outside 1..%zu", path, (long long)w,
		                   (long long)h, ALIGN_FRAME_MAX_SIDE);
	for (int i = 0; i < cl->num_channels; i++) {
		const exr_attr_chlist_entry_t *e = &cl->entries[i];
		int k = component(e->name.str);
		if (k < 0)
			continue;
		if (e->pixel_type != EXR_PIXEL_HALF &&
		    e->pixel_type != EXR_PIXEL_FLOAT)
			return align__fail(err, ALIGN_EUNSUPPORTED, "%s: channel %s "
			                   "is not HALF or FLOAT", path, e->name.str);
		if (e->x_sampling != 1 || e->y_sampling != 1)
			return align__fail(err, ALIGN_EUNSUPPORTED, "%s: channel %s "
			                   "is subsampled", path, e->name.str);
		have[k] = 1;
	}
	for (int k = 0; k < 3; k++)
		if (!have[k])
			return align__fail(err, ALIGN_EUNSUPPORTED, "%s: no %c channel",
			                   path, "RGB"[k]);
	return 0;
}

/* Where a chunk's rows go: frame f from row row0 on. */
struct sink {
	align_frame *f;
	size_t row0;
};

/*
 * Our unpack stage: decompressed chunk bytes (for each line, each channel
 * that has samples on it, width little-endian values) into the frame.
 *
 * OpenEXRCore picks a specialised unpacker from the output layout; with
 * 3.1.5, four HALF channels (A, B, G, R in the file) decoded into our
 * interleaved float R, G, B, A came back with R and A, G and B exchanged
 * (the file itself was right), while FLOAT was fine.  Unpacking ourselves
 * is a few lines, is exact, checks every length against the chunk, and
 * does not depend on which version's special cases are right.
 */
static exr_result_t unpack_rgba(exr_decode_pipeline_t *d)
{
	const struct sink *s = d->decoding_user_data;
	const uint8_t *src = d->unpacked_buffer;
	uint64_t left = d->chunk.unpacked_size;
	if (!src || !s)
		return EXR_ERR_CORRUPT_CHUNK;
	for (int32_t y = 0; y < d->chunk.height; y++) {
		int64_t cury = (int64_t)d->chunk.start_y + y;
		float *row = s->f->rgba + (s->row0 + (size_t)y) * s->f->w * 4;
		for (int c = 0; c < d->channel_count; c++) {
			const exr_coding_channel_info_t *ch = &d->channels[c];
			int32_t ys = ch->y_samples;
			if (ch->height == 0 ||
			    (ys > 1 && ((cury % ys) + ys) % ys != 0))
				continue;
			if (ch->width < 0 || ch->bytes_per_element < 1)
				return EXR_ERR_CORRUPT_CHUNK;
			uint64_t n = (uint64_t)ch->width * (uint64_t)ch->bytes_per_element;
			if (n > left)
				return EXR_ERR_CORRUPT_CHUNK;
			int k = component(ch->channel_name);
			/* check_layout and read_pixels made sure that a colour
			 * channel is HALF or FLOAT and exactly f->w wide. */
			if (k >= 0 && ch->data_type == EXR_PIXEL_HALF)
				for (int32_t x = 0; x < ch->width; x++)
					row[4 * x + k] = align__half_to_float(
						src[2 * x] | (unsigned)src[2 * x + 1] << 8);
			else if (k >= 0)
				for (int32_t x = 0; x < ch->width; x++) {
					uint32_t u = src[4 * x] |
					             (uint32_t)src[4 * x + 1] << 8 |
					             (uint32_t)src[4 * x + 2] << 16 |
					             (uint32_t)src[4 * x + 3] << 24;
					memcpy(&row[4 * x + k], &u, sizeof u);
				}
			src += n;
			left -= n;
		}
	}
	return EXR_ERR_SUCCESS;
}

static exr_result_t read_pixels(exr_context_t c, const exr_attr_box2i_t *dw,
                                align_frame *f)
{
	exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
	exr_result_t rv = EXR_ERR_SUCCESS;
	struct sink sink = {f, 0};
	int started = 0;
	for (int64_t y = dw->min.y; y <= dw->max.y && rv == EXR_ERR_SUCCESS;) {
		exr_chunk_info_t ci;
		rv = exr_read_scanline_chunk_info(c, 0, (int)y, &ci);
		if (rv != EXR_ERR_SUCCESS)
			break;
		/* Never trust a chunk to stay inside the frame. */
		if (ci.start_y != y || ci.height < 1 ||
		    (int64_t)ci.start_y + ci.height - 1 > dw->max.y ||
		    (size_t)ci.width != f->w) {
			rv = EXR_ERR_CORRUPT_CHUNK;
			break;
		}
		rv = started ? exr_decoding_update(c, 0, &ci, &dec) :
		               exr_decoding_initialize(c, 0, &ci, &dec);
		if (rv != EXR_ERR_SUCCESS)
			break;
		started = 1;
		for (int k = 0; k < dec.channel_count; k++)
			if (component(dec.channels[k].channel_name) >= 0 &&
			    (dec.channels[k].height != ci.height ||
			     (size_t)dec.channels[k].width != f->w))
				rv = EXR_ERR_CORRUPT_CHUNK;
		if (rv != EXR_ERR_SUCCESS)
			break;
		/* The pointers only let OpenEXR choose its read and decompress
		 * stages (it reads nothing straight into them: our stride is
		 * not the file's); unpack_rgba does the unpacking. */
		sink.row0 = (size_t)(y - dw->min.y);
		bind_channels(dec.channels, dec.channel_count, f,
		              (int64_t)sink.row0, 1);
		rv = exr_decoding_choose_default_routines(c, 0, &dec);
		dec.decoding_user_data = &sink;
		dec.unpack_and_convert_fn = unpack_rgba;
		if (rv == EXR_ERR_SUCCESS)
			rv = exr_decoding_run(c, 0, &dec);
		y += ci.height;
	}
	if (started)
		exr_decoding_destroy(c, &dec);
	return rv;
}

int align_frame_read_exr(const char *path, align_frame **out,
                         align_error *err)
{
	if (!path || !out)
		return align__fail(err, ALIGN_EINVAL, "NULL path or output");

	char eb[128];
	struct io io = {.fd = open(path, O_RDONLY | O_CLOEXEC)};
	struct stat sb;
	if (io.fd < 0)
		return align__fail(err, ALIGN_EIO, "%s: %s", path,
		                   align__syserr(errno, eb, sizeof eb));
	int e = fstat(io.fd, &sb) != 0 ? errno :
	        S_ISDIR(sb.st_mode) ? EISDIR : S_ISREG(sb.st_mode) ? 0 : EINVAL;
	if (e) {
		close(io.fd);
		return align__fail(err, ALIGN_EIO, "%s: %s", path,
		                   align__syserr(e, eb, sizeof eb));
	}
	io.size = (int64_t)sb.st_size;

	exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
	init.error_handler_fn = keep_handler;
	init.user_data = &io;
	init.read_fn = fd_read;
	init.size_fn = fd_size;
	/* Refuse absurd headers before OpenEXR allocates for them, and fail
	 * on a damaged offset table instead of guessing chunks. */
	init.max_image_width = (int)ALIGN_FRAME_MAX_SIDE;
	init.max_image_height = (int)ALIGN_FRAME_MAX_SIDE;
	init.flags = EXR_CONTEXT_FLAG_DISABLE_CHUNK_RECONSTRUCTION;

	exr_context_t c = NULL;
	align_frame *f = NULL;
	exr_attr_box2i_t dw;
	int have[4] = {0, 0, 0, 0};
	int rc;
	exr_result_t rv = exr_start_read(&c, path, &init);
	if (rv == EXR_ERR_SUCCESS)
		rv = exr_get_data_window(c, 0, &dw);
	if (rv != EXR_ERR_SUCCESS) {
		rc = read_fail(err, path, rv, &io);
		goto out;
	}
	rc = check_layout(c, path, &dw, have, err);
	if (rc < 0)
		goto out;
	rc = align_frame_create(&f, (size_t)((int64_t)dw.max.x - dw.min.x + 1),
	                        (size_t)((int64_t)dw.max.y - dw.min.y + 1));
	if (rc < 0) {
		rc = align__fail(err, rc, "%s: %s", path, align_strerror(rc));
		goto out;
	}
	if (!have[3])
		for (size_t i = 0; i < f->w * f->h; i++)
			f->rgba[4 * i + 3] = 1;
	rv = read_pixels(c, &dw, f);
	if (rv != EXR_ERR_SUCCESS) {
		rc = read_fail(err, path, rv, &io);
		goto out;
	}
	*out = f;
	f = NULL;
	rc = 0;
out:
	align_frame_destroy(f);
	exr_finish(&c);
	close(io.fd);
	return rc;
}
