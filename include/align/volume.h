/*
 * libalign volumes: in-memory volumes, NRRD and raw files, phantoms.
 * Part of <align.h>; include that, not this file.
 */
#ifndef ALIGN_VOLUME_H
#define ALIGN_VOLUME_H

/* ------------------------------------------------------------------------
 * Voxel types
 */
enum { ALIGN_U8 = 1, ALIGN_U16 = 2, ALIGN_I16 = 3, ALIGN_F32 = 4 };

/* Bytes of one voxel of type (1, 2, 2, 4); 0 for an unknown type. */
ALIGN_EXTERN size_t align_type_size(int type);
/* Static short name: "u8", "u16", "i16", "f32"; NULL for an unknown type. */
ALIGN_EXTERN const char *align_type_name(int type);
/*
 * Type from its name, case-insensitive, runs of blanks counting as one:
 * the short names above and the NRRD spellings (uchar, unsigned char, uint8,
 * uint8_t; ushort, unsigned short [int], uint16[_t]; short [int], signed
 * short [int], int16[_t]; float).  ALIGN_EUNSUPPORTED for a NRRD type the
 * library does not hold (signed char, int, uint, long long, double, block
 * and their aliases), ALIGN_EINVAL for NULL or any other name.  *type is
 * written only on success.
 */
ALIGN_EXTERN int align_type_parse(const char *name, int *type);

/* ------------------------------------------------------------------------
 * Volumes in memory
 *
 * The layout is public so that code can read and write voxels directly;
 * the struct and its data are made and freed by the library.  Voxel
 * (x, y, z) is at offset x + nx*(y + ny*z), in native byte order.
 */
typedef struct align_volume {
	size_t nx, ny, nz;
	int type;          /* ALIGN_U8 .. ALIGN_F32 */
	double sx, sy, sz; /* spacing in world units: > 0 and finite, default 1 */
	void *data;        /* nx*ny*nz voxels, x fastest; owned by the volume */
} align_volume;

/*
 * A new volume of zeros with spacing 1.  *out is written only on success;
 * free it with align_volume_destroy().  Errors: ALIGN_EINVAL (NULL out,
 * unknown type), ALIGN_EDIMS (a dimension is 0, or above 2^30 while the
 * size still fits), ALIGN_EOVERFLOW (nx*ny*nz*size does not fit in size_t),
 * ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_volume_create(align_volume **out, size_t nx, size_t ny,
                                     size_t nz, int type);
/* Free v and its data; NULL does nothing. */
ALIGN_EXTERN void align_volume_destroy(align_volume *v);
/* Bytes of v's data (nx*ny*nz*size); 0 for NULL. */
ALIGN_EXTERN size_t align_volume_bytes(const align_volume *v);
/* Voxel (x, y, z) as a double; NaN for NULL or coordinates out of range. */
ALIGN_EXTERN double align_volume_get(const align_volume *v, size_t x, size_t y,
                                     size_t z);
/*
 * Store value at (x, y, z).  Integer types round to nearest (halves away
 * from zero) and clamp to the type's range; NaN stores 0.  f32 stores the
 * nearest float.  Does nothing for NULL or coordinates out of range.
 */
ALIGN_EXTERN void align_volume_set(align_volume *v, size_t x, size_t y,
                                   size_t z, double value);
/*
 * Smallest and largest finite voxel value (NaN and infinities are skipped).
 * Either output may be NULL.  ALIGN_EINVAL for NULL v or v with no data,
 * ALIGN_ERANGE when no voxel is finite (outputs untouched).
 */
ALIGN_EXTERN int align_volume_range(const align_volume *v, double *min,
                                    double *max);

/* ------------------------------------------------------------------------
 * NRRD files (magics NRRD0001 .. NRRD0005)
 *
 * Read: dimension 3 (or 4 whose first size is 1, e.g. a one-component
 * axis); types the library holds; encodings raw and gzip (gz; gzip or zlib
 * streams, concatenated members allowed); endian little or big (little if
 * missing); spacings ("nan" means 1; the sign is dropped) or else the
 * lengths of the space directions vectors; attached data after the first
 * blank line, or a detached "data file:" relative to the header's
 * directory (absolute paths as they are); line skip; byte skip (-1: the
 * data are the file's last bytes, raw only; with gzip the skip counts
 * decompressed bytes).  Comments, key:=value pairs and the descriptive
 * fields (content, space, space origin, kinds, centers, labels, units,
 * ...) are ignored.  Raw data past what sizes need are rejected (use byte
 * skip -1 for data at the end of a longer file), as is a gzip stream that
 * holds more, after inflating at most one byte past the need.  The header
 * file and a data file must be regular files: a FIFO or a device is
 * refused without being opened for reading.
 *
 * Errors, each with a message naming the problem (and its header line):
 *   ALIGN_EINVAL       NULL path, buf or out
 *   ALIGN_EFORMAT      bad magic, malformed or duplicate field, unknown
 *                      field or type, missing dimension/type/sizes/encoding,
 *                      per-axis count not matching dimension, corrupt gzip,
 *                      raw or gzip data holding more than sizes say
 *   ALIGN_EUNSUPPORTED other dimensions, a NRRD type or encoding (ascii,
 *                      hex, bzip2, ...) the library does not handle,
 *                      multi-file data ("LIST" or a %d pattern), a detached
 *                      header read from memory without a directory, a
 *                      file that is not a regular file
 *   ALIGN_EDIMS        a size is 0 or above 2^30
 *   ALIGN_EOVERFLOW    the sizes overflow size_t
 *   ALIGN_ETRUNCATED   data (or the gzip stream) ends early
 *   ALIGN_ECHECKSUM    the gzip stream's check value is wrong
 *   ALIGN_EIO          a file cannot be opened or read (message has
 *                      strerror's text)
 *   ALIGN_ENOMEM
 * *out is written only on success; free it with align_volume_destroy().
 */
ALIGN_EXTERN int align_nrrd_read(const char *path, align_volume **out,
                                 align_error *err);
/* The same, refusing with ALIGN_ELIMIT, before allocating or reading any
 * data, a volume whose voxels would take more than max_bytes: what a
 * header claims must not decide how much memory a reader takes. */
ALIGN_EXTERN int align_nrrd_read_max(const char *path, size_t max_bytes,
                                     align_volume **out, align_error *err);
/*
 * The same from a buffer of len bytes holding a header (and attached
 * data).  dir_for_detached is the directory a "data file:" is relative to;
 * NULL rejects detached data with ALIGN_EUNSUPPORTED.
 */
ALIGN_EXTERN int align_nrrd_read_mem(const void *buf, size_t len,
                                     const char *dir_for_detached,
                                     align_volume **out, align_error *err);

enum { ALIGN_NRRD_RAW = 0, ALIGN_NRRD_GZIP = 1 };

/*
 * Write v as NRRD0004: type uint8/uint16/int16/float, dimension 3, sizes,
 * spacings (printed exactly, %.17g), endian little, encoding raw or gzip.
 * Reading it back gives the same volume bit for bit.  With detached != 0
 * the header goes to path and the data to a file beside it named after
 * path without its .nhdr/.nrrd suffix plus ".raw" or ".raw.gz" (named in
 * the header relative to it); otherwise the data follow the header in path.
 * Existing files are replaced; on failure the files written are removed.
 * Errors: ALIGN_EINVAL (NULL, unknown encoding, v with a bad type, zero
 * dimension, no data or spacing not > 0 and finite; a path with a
 * newline), ALIGN_EOVERFLOW, ALIGN_EIO (message has strerror's text),
 * ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_nrrd_write(const align_volume *v, const char *path,
                                  int encoding, int detached,
                                  align_error *err);

/* ------------------------------------------------------------------------
 * Raw files
 *
 * Exactly nx*ny*nz voxels of type, x fastest, little-endian unless
 * big_endian != 0, no header.  Spacing is set to 1: the caller sets
 * sx, sy, sz afterwards.  Errors: ALIGN_EINVAL (NULL, unknown type),
 * ALIGN_EDIMS, ALIGN_EOVERFLOW (as align_volume_create), ALIGN_ETRUNCATED
 * (file shorter than the dimensions need), ALIGN_EFORMAT (file longer),
 * ALIGN_EUNSUPPORTED (not a regular file: a FIFO, a device), ALIGN_EIO,
 * ALIGN_ENOMEM.  *out is written only on success.
 */
ALIGN_EXTERN int align_raw_read(const char *path, size_t nx, size_t ny,
                                size_t nz, int type, int big_endian,
                                align_volume **out, align_error *err);

/* ------------------------------------------------------------------------
 * Phantoms: synthetic n x n x n test volumes, spacing 1.
 *
 *   "marschner-lobb"  f32: align_marschner_lobb() at voxel i mapped to
 *                     -1 + 2*i/(n-1) on each axis (0 when n = 1); values
 *                     in [0, 1].
 *   "sphere"          u8: ball of radius R = 0.4*n about c = (n-1)/2 with a
 *                     one-voxel linear edge: 255*clamp(R + 1/2 - |p - c|,
 *                     0, 1), rounded; 255 inside, 0 outside.
 *   "seam"            u8: 255 on the slices x = 0 and x = n-1, 0 elsewhere
 *                     (the voxels that wrap-around shears bring together).
 *   "checker"         u8: blocks of b = max(1, n/8) voxels, 255 where
 *                     x/b + y/b + z/b is odd, 0 where even.
 *   "dot"             u8: 255 at (n/2, n/2, n/2), 0 elsewhere.
 *   "chiral"          u8, in cells of b = max(1, n/8) voxels (cell k holds
 *                     indices k*b .. k*b + b - 1): a letter F of 255 in the
 *                     x-y plane at z cell 6, read from +z with +y up (stem
 *                     x cell 2, y cells 2..5; top bar y 5, x 2..5; middle
 *                     bar y 3, x 2..4), and behind it a block of 128 at
 *                     z cell 1, x cells 4..6, y cells 1..6: no symmetry,
 *                     so a mirrored or upside-down frame shows.
 *
 * Errors: ALIGN_EINVAL (NULL out, or an unknown or NULL kind: the message
 * lists the kinds), ALIGN_EDIMS (n = 0), ALIGN_EOVERFLOW (n^3 voxels do not
 * fit in size_t), ALIGN_ENOMEM.  *out is written only on success.
 */
ALIGN_EXTERN int align_phantom(align_volume **out, const char *kind, size_t n,
                               align_error *err);
/* The kinds above, a static NULL-terminated list. */
ALIGN_EXTERN const char *const *align_phantom_kinds(void);
/*
 * The Marschner-Lobb test signal (Marschner and Lobb 1994) on [-1, 1]^3
 * with fM = 6 and alpha = 0.25:
 *   rho(r) = cos(2 pi fM cos(pi r / 2))
 *   f = (1 - sin(pi z / 2) + alpha (1 + rho(sqrt(x^2 + y^2)))) / (2 (1 + alpha))
 * in [0, 1] (for arguments in [-1, 1]^3).
 */
ALIGN_EXTERN double align_marschner_lobb(double x, double y, double z);

#endif
