/* Writing NRRD files (align/volume.h, align_nrrd_write). */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "internal.h"

/* NRRD spellings of our types, the ones teem writes. */
static const char *nrrd_type(int type)
{
	switch (type) {
	case ALIGN_U8: return "uint8";
	case ALIGN_U16: return "uint16";
	case ALIGN_I16: return "int16";
	case ALIGN_F32: return "float";
	default: return NULL;
	}
}

static int good_spacing(double s)
{
	return isfinite(s) && s > 0;
}

static int open_failed(const char *path, align_error *err)
{
	char b[128];
	return align__fail(err, ALIGN_EIO, "cannot create '%.160s': %s", path,
	                   align__syserr(errno, b, sizeof b));
}

/* Close f, turning a failed flush (a full disk) into EIO unless rc is set. */
static int close_file(FILE *f, const char *path, int rc, align_error *err)
{
	char b[128];
	if (fclose(f) != 0 && rc == 0)
		rc = align__fail(err, ALIGN_EIO, "cannot write '%.160s': %s", path,
		                 align__syserr(errno, b, sizeof b));
	return rc;
}

/*
 * The data file beside path: its name without a .nhdr/.nrrd suffix plus
 * .raw or .raw.gz.  *base points at the file name part of the result.
 */
static char *data_path(const char *path, int gzip, const char **base)
{
	size_t n = strlen(path);
	const char *slash = strrchr(path, '/');
	const char *suffix = gzip ? ".raw.gz" : ".raw";
	char *p;

	if (n >= 5 && (strcmp(path + n - 5, ".nhdr") == 0 ||
	               strcmp(path + n - 5, ".nrrd") == 0))
		n -= 5;
	if (!(p = malloc(n + strlen(suffix) + 1)))
		return NULL;
	memcpy(p, path, n);
	strcpy(p + n, suffix);
	*base = p + (slash ? (size_t)(slash - path) + 1 : 0);
	return p;
}

int align_nrrd_write(const align_volume *v, const char *path, int encoding,
                     int detached, align_error *err)
{
	char *dpath = NULL, *header = NULL;
	const char *dname = NULL;
	size_t bytes, hcap;
	FILE *f = NULL, *df = NULL;
	int rc, n;

	if (!v || !path)
		return align__fail(err, ALIGN_EINVAL, "nrrd write: NULL %s",
		                   v ? "path" : "volume");
	if (encoding != ALIGN_NRRD_RAW && encoding != ALIGN_NRRD_GZIP)
		return align__fail(err, ALIGN_EINVAL,
		                   "nrrd write: unknown encoding %d", encoding);
	if (!v->data)
		return align__fail(err, ALIGN_EINVAL, "nrrd write: volume has no data");
	if ((rc = align__volume_size(v->nx, v->ny, v->nz, v->type, &bytes, err)))
		return rc == ALIGN_EOVERFLOW ? rc : align__fail(err, ALIGN_EINVAL,
		                   "nrrd write: volume %zu x %zu x %zu of type %d is invalid",
		                   v->nx, v->ny, v->nz, v->type);
	if (!good_spacing(v->sx) || !good_spacing(v->sy) || !good_spacing(v->sz))
		return align__fail(err, ALIGN_EINVAL,
		                   "nrrd write: spacing %g %g %g is not positive and finite",
		                   v->sx, v->sy, v->sz);
	if (!isfinite(v->ox) || !isfinite(v->oy) || !isfinite(v->oz))
		return align__fail(err, ALIGN_EINVAL,
		                   "nrrd write: origin %g %g %g is not finite",
		                   v->ox, v->oy, v->oz);
	if (strchr(path, '\n'))
		return align__fail(err, ALIGN_EINVAL, "nrrd write: path has a newline");
	if (detached && !(dpath = data_path(path, encoding == ALIGN_NRRD_GZIP, &dname)))
		return align__fail(err, ALIGN_ENOMEM, "nrrd write: out of memory");

	hcap = 1024 + (dname ? strlen(dname) : 0);
	if (!(header = malloc(hcap))) {
		free(dpath);
		return align__fail(err, ALIGN_ENOMEM, "nrrd write: out of memory");
	}
	/* %.17g: every double prints as a decimal that reads back exactly,
	 * with a point whatever the program's locale (align__snprintf).
	 * Space directions rather than spacings, so that the origin can be
	 * said (NRRD allows an origin only with a space); our world axes are
	 * right-handed (the design conventions, DESIGN.md, shared with the
	 * project: "View"). */
	n = align__snprintf(header, hcap,
	             "NRRD0004\n"
	             "# Complete NRRD file format specification at:\n"
	             "# http://teem.sourceforge.net/nrrd/format.html\n"
	             "type: %s\ndimension: 3\nspace: 3D-right-handed\n"
	             "sizes: %zu %zu %zu\n"
	             "space directions: (%.17g,0,0) (0,%.17g,0) (0,0,%.17g)\n"
	             "space origin: (%.17g,%.17g,%.17g)\n"
	             "endian: little\nencoding: %s\n"
	             "%s%s\n",
	             nrrd_type(v->type), v->nx, v->ny, v->nz, v->sx, v->sy, v->sz,
	             v->ox, v->oy, v->oz,
	             encoding == ALIGN_NRRD_GZIP ? "gzip" : "raw",
	             /* attached: a blank line; detached: the data file's line */
	             dname ? "data file: " : "", dname ? dname : "");
	if (n < 0 || (size_t)n >= hcap) {
		rc = align__fail(err, ALIGN_EINVAL, "nrrd write: header too long");
		goto out;
	}
	if (!(f = fopen(path, "wb"))) {
		rc = open_failed(path, err);
		goto out;
	}
	if (fwrite(header, 1, (size_t)n, f) != (size_t)n) {
		char b[128];
		rc = align__fail(err, ALIGN_EIO, "cannot write '%.160s': %s", path,
		                 align__syserr(errno, b, sizeof b));
	}
	if (!rc && dpath) {
		if (!(df = fopen(dpath, "wb")))
			rc = open_failed(dpath, err);
		else
			rc = close_file(df, dpath, align__write_data(df, v,
			                encoding == ALIGN_NRRD_GZIP, dpath, err), err);
	} else if (!rc) {
		rc = align__write_data(f, v, encoding == ALIGN_NRRD_GZIP, path, err);
	}
	rc = close_file(f, path, rc, err);
	if (rc) { /* leave no half-written files behind */
		unlink(path);
		if (df)
			unlink(dpath);
	}
out:
	free(header);
	free(dpath);
	return rc;
}
