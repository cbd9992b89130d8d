/*
 * Volume formats beyond libalign's (volfmt.h): bzip2 NRRD data through
 * libbz2, NIfTI-1/2 files through niftilib.
 */
#include <bzlib.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <nifti2_io.h>
#include "cli.h"
#include "volfmt.h"

/* Deflate's largest ratio: a .nii.gz cannot hold more (see lib/rawio.c). */
#define GZ_MAX_RATIO 1032

static int fail(align_error *err, int code, const char *fmt, ...) CLI_PRINTF(3, 4);
static int fail(align_error *err, int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof err->msg, fmt, ap);
	va_end(ap);
	err->code = code;
	return code;
}

/* ---- bzip2 */

/* As the library inflates gzip: fill skip + need bytes, then ask the
 * member for one more (any is too many); members may follow each other. */
int volfmt_bunzip(void *ctx, const void *in, size_t in_len, uint64_t skip, void *out,
                  size_t out_len, align_error *err)
{
	unsigned char scratch[4096];
	const char *next = in;
	size_t left = in_len;
	uint64_t total = skip + out_len, made = 0;
	bz_stream bz;
	int open = 0, rc = 0;

	(void)ctx;
	memset(&bz, 0, sizeof bz);
	while (!rc) {
		unsigned room;
		if (!open) {
			if (left == 0)
				return fail(err, ALIGN_ETRUNCATED,
				            "bzip2 stream ends after %llu of %zu bytes",
				            (unsigned long long)(made > skip ? made - skip : 0),
				            out_len);
			int r = BZ2_bzDecompressInit(&bz, 0, 0);
			if (r != BZ_OK)
				return fail(err, r == BZ_MEM_ERROR ? ALIGN_ENOMEM : ALIGN_EFORMAT,
				            "bzip2: cannot start a stream (libbz2 error %d)", r);
			open = 1;
		}
		if (bz.avail_in == 0 && left > 0) {
			bz.next_in = (char *)(uintptr_t)next;
			bz.avail_in = left > UINT_MAX ? UINT_MAX : (unsigned)left;
			next += bz.avail_in;
			left -= bz.avail_in;
		}
		if (made < skip) {
			bz.next_out = (char *)scratch;
			room = (unsigned)(skip - made < sizeof scratch ? skip - made : sizeof scratch);
		} else if (made < total) {
			bz.next_out = (char *)out + (size_t)(made - skip);
			room = total - made > UINT_MAX ? UINT_MAX : (unsigned)(total - made);
		} else {
			bz.next_out = (char *)scratch;
			room = 1;
		}
		bz.avail_out = room;
		unsigned had = bz.avail_in;
		int r = BZ2_bzDecompress(&bz);
		made += room - bz.avail_out;
		if (made > total)
			rc = fail(err, ALIGN_EFORMAT,
			          "bzip2 stream holds more data than sizes say (%zu bytes)",
			          out_len);
		else if (r == BZ_STREAM_END) {
			BZ2_bzDecompressEnd(&bz);
			open = 0;
			if (made == total)
				return 0; /* what follows the member that completes is not read */
			left += bz.avail_in; /* the next member starts here */
			next -= bz.avail_in;
			bz.avail_in = 0;
		} else if (r == BZ_MEM_ERROR)
			rc = fail(err, ALIGN_ENOMEM, "bzip2: out of memory");
		else if (r != BZ_OK)
			rc = fail(err, ALIGN_EFORMAT, "corrupt bzip2 stream (libbz2 error %d)", r);
		else if (bz.avail_in == 0 && left == 0 && had == 0 && bz.avail_out == room)
			rc = fail(err, ALIGN_ETRUNCATED,
			          "bzip2 stream is truncated after %llu of %zu bytes",
			          (unsigned long long)(made > skip ? made - skip : 0), out_len);
	}
	if (open)
		BZ2_bzDecompressEnd(&bz);
	return rc;
}

/* ---- NIfTI */

int volfmt_is_nifti(const char *path)
{
	size_t n = strlen(path);
	return (n > 4 && strcmp(path + n - 4, ".nii") == 0) ||
	       (n > 7 && strcmp(path + n - 7, ".nii.gz") == 0);
}

/* The library's sample type of a NIfTI datatype; 0 when it has none. */
static int sample_type(int dt)
{
	switch (dt) {
	case DT_UINT8: return ALIGN_U8;
	case DT_INT16: return ALIGN_I16;
	case DT_UINT16: return ALIGN_U16;
	case DT_FLOAT32: return ALIGN_F32;
	case DT_INT8: return ALIGN_I8;
	case DT_INT32: return ALIGN_I32;
	case DT_UINT32: return ALIGN_U32;
	case DT_FLOAT64: return ALIGN_F64;
	default: return 0;
	}
}

/* Bytes per voxel of the volume a datatype becomes (volfmt.h). */
static size_t held_size(int dt)
{
	return dt == DT_UINT8 ? 1 : dt == DT_INT8 || dt == DT_INT16 || dt == DT_UINT16 ? 2 : 4;
}

/* The first of n values that is not finite, its index; -1 if none. */
static int not_finite(const double *f, int n)
{
	for (int i = 0; i < n; i++)
		if (!isfinite(f[i]))
			return i;
	return -1;
}

/* The fields of either header version that niftilib mends, in doubles. */
typedef struct raw_fields {
	double off, q[6], pix[4], srow[3][4];
	long long least; /* the smallest vox_offset: the header and its extender */
	long long ndim;  /* dim[0] */
	int qcode, scode;
} raw_fields;

#define RAW_FIELDS(h, r)                                                              \
	do {                                                                          \
		(r)->off = (double)(h)->vox_offset;                                    \
		(r)->least = (long long)sizeof *(h) + 4;                               \
		(r)->ndim = (long long)(h)->dim[0];                                    \
		(r)->qcode = (h)->qform_code, (r)->scode = (h)->sform_code;            \
		const double q_[6] = {(h)->quatern_b, (h)->quatern_c, (h)->quatern_d,  \
		                      (h)->qoffset_x, (h)->qoffset_y, (h)->qoffset_z}; \
		memcpy((r)->q, q_, sizeof q_);                                        \
		for (int i_ = 0; i_ < 4; i_++) {                                      \
			(r)->pix[i_] = (h)->pixdim[i_];                               \
			(r)->srow[0][i_] = (h)->srow_x[i_];                           \
			(r)->srow[1][i_] = (h)->srow_y[i_];                           \
			(r)->srow[2][i_] = (h)->srow_z[i_];                           \
		}                                                                     \
	} while (0)

/*
 * What niftilib quietly mends, from the header as the file has it: a
 * vox_offset inside the header (it reads the voxels from the header's end
 * instead) or not whole (it truncates), and NaN or infinite transform
 * fields (it takes them as 0: a NaN quaternion becomes the identity).
 * Refused, naming the field: what the file means is not known.
 */
static int check_raw_header(const char *path, align_error *err)
{
	static const char *const qname[6] = {"quatern_b", "quatern_c", "quatern_d",
	                                     "qoffset_x", "qoffset_y", "qoffset_z"};
	static const char srow_name[3] = {'x', 'y', 'z'};
	int ver = 0, rc = 0, k;
	void *raw = nifti_read_header(path, &ver, 0);
	raw_fields r;

	if (!raw || (ver != 1 && ver != 2)) {
		free(raw);
		return fail(err, ALIGN_EFORMAT, "cannot read its header (niftilib)");
	}
	if (ver == 1)
		RAW_FIELDS((const nifti_1_header *)raw, &r);
	else
		RAW_FIELDS((const nifti_2_header *)raw, &r);
	free(raw);
	/* niftilib takes a dim[0] of 0 as one voxel. */
	if (r.ndim < 1 || r.ndim > 7)
		return fail(err, ALIGN_EFORMAT, "dim[0] is %lld: a NIfTI file's number of dimensions "
		            "is 1..7", r.ndim);
	/* Past 2^53 niftilib's conversion to an offset is no longer the number. */
	if (!isfinite(r.off) || r.off < (double)r.least || r.off != floor(r.off) ||
	    r.off > 9007199254740992.0)
		return fail(err, ALIGN_EFORMAT,
		            "vox_offset %g: the voxels of a .nii start at a whole byte offset of %lld "
		            "or more, below 2^53 (niftilib would quietly read them from elsewhere)", r.off,
		            r.least);
	if (r.qcode > 0 && (k = not_finite(r.q, 6)) >= 0)
		return fail(err, ALIGN_EFORMAT, "qform (qform_code %d): %s is %g", r.qcode, qname[k],
		            r.q[k]);
	if (r.qcode > 0 && (k = not_finite(r.pix, 4)) >= 0)
		return fail(err, ALIGN_EFORMAT, "qform (qform_code %d): pixdim[%d] is %g", r.qcode,
		            k, r.pix[k]);
	for (int w = 0; r.scode > 0 && w < 3; w++)
		if ((k = not_finite(r.srow[w], 4)) >= 0)
			rc = rc ? rc : fail(err, ALIGN_EFORMAT, "sform (sform_code %d): srow_%c[%d] is %g",
			                    r.scode, srow_name[w], k, r.srow[w][k]);
	return rc;
}

/* What the header says, checked before the voxels are read: a header
 * must not make us allocate more than the file can hold, nor more than
 * max_bytes (> 0) for the file's samples or the volume they become. */
static int check_header(const nifti_image *nim, size_t max_bytes, align_error *err)
{
	struct stat st;
	size_t bytes;

	for (int k = 4; k <= nim->dim[0] && k < 8; k++)
		if (nim->dim[k] != 1)
			return fail(err, ALIGN_EUNSUPPORTED,
			            "dim[%d] is %lld: only 3-D volumes are read (dimensions "
			            "beyond the third of size 1)", k, (long long)nim->dim[k]);
	if (nim->nx < 1 || nim->ny < 1 || nim->nz < 1 || nim->nx > (1 << 30) ||
	    nim->ny > (1 << 30) || nim->nz > (1 << 30))
		return fail(err, ALIGN_EDIMS, "dimensions %lld x %lld x %lld: each must be 1..2^30",
		            (long long)nim->nx, (long long)nim->ny, (long long)nim->nz);
	if (!sample_type(nim->datatype))
		return fail(err, ALIGN_EUNSUPPORTED,
		            "datatype %s (%d) is not supported (8- to 32-bit integers, "
		            "float32, float64)", nifti_datatype_string(nim->datatype),
		            nim->datatype);
	if ((uint64_t)nim->nvox > SIZE_MAX / (size_t)nim->nbyper)
		return fail(err, ALIGN_EOVERFLOW, "%lld voxels overflow size_t",
		            (long long)nim->nvox);
	bytes = (size_t)nim->nvox * (size_t)nim->nbyper;
	size_t held = (size_t)nim->nvox * held_size(nim->datatype), need = bytes > held ? bytes : held;
	if (max_bytes && need > max_bytes)
		return fail(err, ALIGN_ELIMIT, "%lldx%lldx%lld of %s need %zu bytes, more than the %zu "
		            "allowed", (long long)nim->nx, (long long)nim->ny, (long long)nim->nz,
		            nifti_datatype_string(nim->datatype), need, max_bytes);
	if (stat(nim->iname, &st) != 0)
		return fail(err, ALIGN_EIO, "'%.160s': %s", nim->iname, strerror(errno));
	uint64_t room = (uint64_t)st.st_size > (uint64_t)nim->iname_offset
	              ? (uint64_t)st.st_size - (uint64_t)nim->iname_offset : 0;
	if (nifti_is_gzfile(nim->iname))
		room = (uint64_t)st.st_size * GZ_MAX_RATIO;
	if (bytes > room)
		return fail(err, ALIGN_ETRUNCATED,
		            "%zu bytes of voxels, but the file cannot hold more than %llu",
		            bytes, (unsigned long long)room);
	return 0;
}

/* The transform the file's world is given by: the sform, else the qform,
 * as niftilib computed them; NULL (and *which "pixdim") for neither. */
static const nifti_dmat44 *transform(const nifti_image *nim, const char **which)
{
	if (nim->sform_code > 0) {
		*which = "sform";
		return &nim->sto_xyz;
	}
	if (nim->qform_code > 0) {
		*which = "qform";
		return &nim->qto_xyz;
	}
	*which = "pixdim";
	return NULL;
}

int volfmt_read_nifti(const char *path, unsigned flags, size_t max_bytes,
                      align_volume **out, align_error *err)
{
	char note[sizeof err->msg] = "";
	const char *which;
	align_volume *v = NULL;
	align_error e = {0, ""};
	FILE *f = fopen(path, "rb");
	int rc;

	/* niftilib says only "failed to open" (and prints it): ask first. */
	if (!f)
		return fail(err, ALIGN_EIO, "cannot open: %s", strerror(errno));
	fclose(f);
	nifti_image *nim = nifti_image_read(path, 0);
	if (!nim)
		return fail(err, ALIGN_EFORMAT, "not a NIfTI-1 or NIfTI-2 file niftilib reads");
	if ((rc = check_raw_header(path, err)) ||
	    (rc = check_header(nim, max_bytes, err)))
		goto out;
	if (nifti_image_load(nim) != 0 || !nim->data) {
		rc = fail(err, ALIGN_ETRUNCATED, "cannot read its %lld voxels (niftilib)",
		          (long long)nim->nvox);
		goto out;
	}
	/* NIfTI: a slope of 0 (or not finite) means no scaling. */
	double slope = nim->scl_slope, inter = nim->scl_inter;
	if (slope == 0 || !isfinite(slope) || !isfinite(inter))
		slope = 1, inter = 0;
	rc = align_volume_from_samples(&v, (size_t)nim->nx, (size_t)nim->ny, (size_t)nim->nz,
	                               sample_type(nim->datatype), nim->data, slope, inter,
	                               &e);
	if (rc) {
		rc = fail(err, rc, "%s", e.msg);
		goto out;
	}
	if (e.msg[0] && (slope != 1 || inter != 0))
		snprintf(note, sizeof note, "datatype %s, scl_slope %g, scl_inter %g: %.160s",
		         nifti_datatype_string(nim->datatype), slope, inter, e.msg);
	else if (e.msg[0])
		snprintf(note, sizeof note, "datatype %s: %.200s",
		         nifti_datatype_string(nim->datatype), e.msg);
	const nifti_dmat44 *m = transform(nim, &which);
	double dir[9] = {0}, origin[3] = {0, 0, 0};
	for (int a = 0; a < 3; a++) {
		for (int w = 0; m && w < 3; w++)
			dir[3 * a + w] = m->m[w][a];
		if (!m) /* ANALYZE's way: spacings only; 0 means unknown */
			dir[4 * a] = nim->pixdim[a + 1] != 0 && isfinite(nim->pixdim[a + 1])
			             ? fabs(nim->pixdim[a + 1]) : 1;
		origin[a] = m ? m->m[a][3] : 0;
	}
	if ((rc = align_volume_orient(v, dir, origin, flags, &e)) != 0) {
		rc = fail(err, rc, "%s: %.240s", which, e.msg);
		goto out;
	}
	if (e.msg[0]) {
		size_t n = strlen(note);
		snprintf(note + n, sizeof note - n, "%s%s: %.200s", n ? "; " : "", which, e.msg);
	}
	*out = v;
	v = NULL;
	snprintf(err->msg, sizeof err->msg, "%s", note);
	err->code = 0;
out:
	align_volume_destroy(v);
	nifti_image_free(nim);
	return rc;
}

int volfmt_write_nifti(const align_volume *v, const char *path, align_error *err)
{
	static const int dts[] = {[ALIGN_U8] = DT_UINT8, [ALIGN_U16] = DT_UINT16,
	                          [ALIGN_I16] = DT_INT16, [ALIGN_F32] = DT_FLOAT32};
	const int64_t dims[8] = {3, (int64_t)v->nx, (int64_t)v->ny, (int64_t)v->nz, 1, 1, 1, 1};
	struct stat st;

	if (v->type < 0 || (size_t)v->type >= sizeof dts / sizeof dts[0] || !dts[v->type])
		return fail(err, ALIGN_EINVAL, "NIfTI: no datatype for volume type %d", v->type);
	nifti_image *nim = nifti_make_new_nim(dims, dts[v->type], 0);
	if (!nim)
		return fail(err, ALIGN_ENOMEM, "NIfTI: out of memory");
	/* Our world, said by both transforms: index axes along +x, +y, +z
	 * with the volume's spacings, from its origin. */
	nim->dx = nim->pixdim[1] = v->sx;
	nim->dy = nim->pixdim[2] = v->sy;
	nim->dz = nim->pixdim[3] = v->sz;
	nim->qform_code = nim->sform_code = NIFTI_XFORM_SCANNER_ANAT;
	nim->quatern_b = nim->quatern_c = nim->quatern_d = 0;
	nim->qfac = 1;
	nim->qoffset_x = v->ox, nim->qoffset_y = v->oy, nim->qoffset_z = v->oz;
	nim->qto_xyz = nifti_quatern_to_dmat44(0, 0, 0, v->ox, v->oy, v->oz, v->sx, v->sy, v->sz, 1);
	nim->sto_xyz = nim->qto_xyz;
	nim->nifti_type = NIFTI_FTYPE_NIFTI1_1;
	int rc = 0;
	if (nifti_set_filenames(nim, path, 0, 1) != 0) {
		rc = fail(err, ALIGN_EINVAL, "NIfTI: niftilib takes no file name '%.160s'", path);
	} else {
		nim->data = v->data;
		nifti_image_write(nim); /* says nothing of failure: the file does */
		nim->data = NULL;
		/* A .nii.gz may be smaller than its header: only a plain file's size says. */
		if (stat(path, &st) != 0 || st.st_size == 0 ||
		    (!nifti_is_gzfile(path) && (size_t)st.st_size < 352 + align_volume_bytes(v)))
			rc = fail(err, ALIGN_EIO, "NIfTI: '%.160s' was not written whole", path);
	}
	nifti_image_free(nim);
	return rc;
}
