/*
 * NRRD files a few z-planes at a time (align/volume.h, "NRRD streams"):
 * what align_nrrd_read_opts() makes of a file, without ever holding more
 * than the planes asked for.  Raw and gzip data stream; an orientation
 * that keeps z where it is (x and y flipped or swapped) is applied plane
 * by plane; a reversed or moved z, ascii and bzip2 do not stream.
 */
#include <stdlib.h>
#include <string.h>
#include "nrrd_int.h"

struct align_nrrd_stream {
	align__nrrd_hdr h;
	char *text;           /* the header text h points into */
	FILE *f, *data;       /* the NRRD file; a detached data file or NULL */
	char *data_path;
	align__src s;
	align__gz gz;
	size_t n[3];          /* the file's dimensions */
	size_t z;             /* the next plane */
	size_t es;            /* bytes of a file sample */
	int moved;            /* the orientation moves voxels within planes */
	size_t changed;       /* samples not held exactly as the volume's type */
	unsigned char *buf;   /* a window of the file's samples, when they convert */
	size_t cap;
	align_volume info;
};

void align_nrrd_stream_close(align_nrrd_stream *s)
{
	if (!s)
		return;
	align__gz_close(&s->gz);
	if (s->data)
		fclose(s->data);
	if (s->f)
		fclose(s->f);
	free(s->data_path);
	free(s->text);
	free(s->buf);
	free(s);
}

/* What keeps a header from streaming: 0, or EUNSUPPORTED naming it. */
static int streams(const align__nrrd_hdr *h, align_error *err)
{
	if (h->enc == ENC_ASCII || h->enc == ENC_BZIP2)
		return align__fail(err, ALIGN_EUNSUPPORTED, "line %d: encoding '%s' does not stream "
		                   "(raw and gzip do)", h->line[F_ENCODING], h->val[F_ENCODING]);
	if (h->oriented && (h->orient.perm[2] != 2 || h->orient.flip[2]))
		return align__fail(err, ALIGN_EUNSUPPORTED, "line %d: space directions that %s the "
		                   "z axis do not stream", h->line[F_SPACEDIRS],
		                   h->orient.perm[2] != 2 ? "move" : "reverse");
	return 0;
}

static int open_data(align_nrrd_stream *s, const char *path, align_error *err)
{
	const char *name = s->h.val[F_DATAFILE];
	int rc = 0;
	if (!name) {
		align__src_file(&s->s, s->f, "data");
		return 0;
	}
	size_t dlen;
	const char *dir = align__nrrd_dir(path, &dlen);
	if (!(s->data_path = align__nrrd_join(dir, dlen, name)))
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	if (!(s->data = align__fopen_regular(s->data_path, "data file", &rc, err)))
		return rc;
	align__src_file(&s->s, s->data, "data file");
	return 0;
}

int align_nrrd_stream_open(align_nrrd_stream **out, const char *path,
                           const align_nrrd_opts *opts, align_volume *info,
                           align_error *err)
{
	static const align_nrrd_opts none = {0, NULL, NULL, 0};
	align_nrrd_stream *s;
	size_t hlen;
	int rc;

	if (!out || !path || !info)
		return align__fail(err, ALIGN_EINVAL, "nrrd stream: NULL argument");
	opts = opts ? opts : &none;
	if (!(s = calloc(1, sizeof *s)))
		return align__fail(err, ALIGN_ENOMEM, "out of memory");
	if ((rc = align__nrrd_head(path, &s->text, &hlen, &s->f, err)) != 0 ||
	    (rc = align__nrrd_parse(s->text, hlen, opts->flags, &s->h, err)) != 0 ||
	    (rc = streams(&s->h, err)) != 0 || (rc = open_data(s, path, err)) != 0 ||
	    (rc = align__nrrd_seek_data(&s->h, &s->s, err)) != 0 ||
	    (s->h.enc == ENC_GZIP &&
	     (rc = align__gz_open(&s->gz, &s->s, s->h.byte_skip, s->h.bytes, err)) != 0)) {
		align_nrrd_stream_close(s);
		return rc;
	}
	const size_t *d = s->h.size + (s->h.dim - 3);
	memcpy(s->n, d, sizeof s->n);
	s->es = align__sample_size(s->h.ftype);
	size_t N[3] = {s->n[0], s->n[1], s->n[2]};
	double S[3], O[3];
	memcpy(S, s->h.sp, sizeof S);
	memcpy(O, s->h.origin, sizeof O);
	if (s->h.oriented)
		s->moved = align__orient_geometry(&s->h.orient, s->h.dir, s->h.origin, s->n, N, S, O);
	memset(&s->info, 0, sizeof s->info);
	s->info.nx = N[0], s->info.ny = N[1], s->info.nz = N[2];
	s->info.type = s->h.type;
	s->info.sx = S[0], s->info.sy = S[1], s->info.sz = S[2];
	s->info.ox = O[0], s->info.oy = O[1], s->info.oz = O[2];
	*info = s->info;
	*out = s;
	return align__done(err, s->h.note);
}

/* bytes of the file's samples into dst. */
static int read_samples(align_nrrd_stream *s, void *dst, size_t bytes, align_error *err)
{
	size_t got;
	int rc;
	if (s->h.enc == ENC_GZIP)
		return align__gz_read(&s->gz, &s->s, dst, bytes, err);
	if ((rc = align__src_read(&s->s, dst, bytes, &got, err)) != 0)
		return rc;
	if (got < bytes)
		return align__fail(err, ALIGN_ETRUNCATED, "%s: expected %zu bytes, got %zu",
		                   s->s.what, s->h.bytes,
		                   s->z * s->n[0] * s->n[1] * s->es + got);
	return 0;
}

/* The window's samples are in p (the volume's type): reorder them into
 * dst as the orientation says.  p is taken (freed). */
static int orient_planes(align_nrrd_stream *s, void *p, size_t planes, void *dst,
                         align_error *err)
{
	align_volume w = {s->n[0], s->n[1], planes, s->h.type, 1, 1, 1, p, 0, 0, 0};
	int rc = align__orient_apply(&w, &s->h.orient, s->h.dir, NULL, err);
	if (rc == 0)
		memcpy(dst, w.data, align_volume_bytes(&w));
	free(w.data);
	return rc;
}

int align_nrrd_stream_read(align_nrrd_stream *s, void *dst, size_t planes,
                           align_error *err)
{
	if (!s || !dst || planes == 0 || planes > s->n[2] - s->z)
		return align__fail(err, ALIGN_EINVAL, "nrrd stream: %zu planes from plane %zu of %zu",
		                   planes, s ? s->z : 0, s ? s->n[2] : 0);
	size_t count = planes * s->n[0] * s->n[1], bytes = count * s->es;
	size_t held = count * align_type_size(s->h.type);
	int convert = s->h.ftype != s->h.type;
	/* Straight into dst when nothing changes; else through buffers. */
	unsigned char *raw = dst, *vox = dst;
	if (convert && s->cap < bytes) {
		free(s->buf);
		if (!(s->buf = malloc(bytes))) {
			s->cap = 0;
			return align__fail(err, ALIGN_ENOMEM, "out of memory for %zu bytes", bytes);
		}
		s->cap = bytes;
	}
	if (convert)
		raw = s->buf;
	if (s->moved && !(vox = malloc(held)))
		return align__fail(err, ALIGN_ENOMEM, "out of memory for %zu bytes", held);
	if (!convert && s->moved)
		raw = vox;
	int rc = read_samples(s, raw, bytes, err);
	if (!rc && s->es > 1 && s->h.big != align__host_big_endian())
		align__swap_bytes(raw, count, s->es);
	if (!rc && convert) {
		align_volume w = {s->n[0], s->n[1], planes, s->h.type, 1, 1, 1, vox, 0, 0, 0};
		s->changed += align__convert(&w, s->h.ftype, raw, 1, 0);
	}
	if (s->moved) {
		if (rc)
			free(vox);
		else
			rc = orient_planes(s, vox, planes, dst, err);
	}
	if (rc)
		return rc;
	if ((s->z += planes) < s->n[2])
		return 0;
	/* The last plane: the data must end here. */
	rc = s->h.enc == ENC_GZIP ? align__gz_finish(&s->gz, &s->s, err)
	                          : align__nrrd_raw_end(&s->h, &s->s, err);
	if (rc)
		return rc;
	s->h.note[0] = '\0';
	if (convert)
		align__nrrd_type_note(&s->h, s->changed);
	return align__done(err, s->h.note);
}
