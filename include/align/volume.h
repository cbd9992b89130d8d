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
/*
 * Sample types of files that the readers convert from; never a volume's
 * type.  Each becomes the nearest type a volume holds: i8 -> i16 (exact);
 * i32, u32 -> f32 (exact only for magnitudes up to 2^24); f64 -> f32 (the
 * nearest float; beyond the float range, infinity).
 */
enum { ALIGN_I8 = 16, ALIGN_I32 = 17, ALIGN_U32 = 18, ALIGN_F64 = 19 };

/* Bytes of one voxel of type (1, 2, 2, 4); 0 for an unknown type (and for
 * the file sample types above). */
ALIGN_EXTERN size_t align_type_size(int type);
/* Static short name: "u8", "u16", "i16", "f32" (and "i8", "i32", "u32",
 * "f64"); NULL for an unknown type. */
ALIGN_EXTERN const char *align_type_name(int type);
/*
 * Type from its name, case-insensitive, runs of blanks counting as one:
 * the short names above and the NRRD spellings (uchar, unsigned char, uint8,
 * uint8_t; ushort, unsigned short [int], uint16[_t]; short [int], signed
 * short [int], int16[_t]; float).  ALIGN_EUNSUPPORTED for a NRRD type a
 * volume does not hold (signed char, int, uint, long long, double, block
 * and their aliases: the NRRD reader converts some of them), ALIGN_EINVAL
 * for NULL or any other name.  *type is written only on success.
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
	/* World position of voxel (0, 0, 0), finite, default 0: voxel (x, y, z)
	 * is at (ox + x*sx, oy + y*sy, oz + z*sz).  Rendering does not use it
	 * (the camera looks at the volume's centre); files keep it.  Last, so
	 * that the fields above keep their places. */
	double ox, oy, oz;
} align_volume;

/*
 * A new volume of zeros with spacing 1 and origin 0.  *out is written only on success;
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
/*
 * A new volume from n = nx*ny*nz samples of type (a volume type or a file
 * sample type above) at samples, native byte order, x fastest, each stored
 * as slope*sample + inter.  With slope 1 and inter 0 the volume has the
 * nearest type a volume holds (see the file sample types); otherwise f32,
 * computed in double and rounded once.  On success err (when not NULL) has
 * code 0 and a note of what was converted ("i32 -> f32: 3 of 64 values
 * rounded"), or an empty msg when the samples were copied as they are.
 * Errors: ALIGN_EINVAL (NULL, unknown type, slope or inter not finite),
 * ALIGN_EDIMS, ALIGN_EOVERFLOW, ALIGN_ENOMEM.  *out is written only on
 * success.
 */
ALIGN_EXTERN int align_volume_from_samples(align_volume **out, size_t nx,
                                           size_t ny, size_t nz, int type,
                                           const void *samples, double slope,
                                           double inter, align_error *err);

/* ------------------------------------------------------------------------
 * Orientation: volumes in world-axis order
 *
 * A file places its voxels in the world by a direction vector per index
 * axis (NRRD space directions, NIfTI qform/sform columns) and an origin.
 * The library honours an orientation only where it is axis-aligned: then
 * the volume is stored in world-axis order with positive spacings, so a
 * flipped or permuted file gives the same volume, bit for bit, as the same
 * data stored plainly.  World coordinates are the file's own space
 * (RAS, LPS, scanner, ...) as given: the library does not convert between
 * spaces, so the same anatomy from an LPS and a RAS file differs by the
 * flip of x and y.
 */

/* Take every direction as its length only: voxels stay in stored order,
 * spacings are the vectors' lengths, the origin is kept (the behaviour
 * before orientation was read).  Oblique directions need it. */
enum { ALIGN_IGNORE_ORIENTATION = 1 };

/*
 * Put v, whose voxels are in a file's index order, in world-axis order.
 * dir[3*a .. 3*a+2] is the world vector of one step along index axis a
 * (a = 0 the fastest, x), origin the world position of voxel (0, 0, 0)
 * (NULL: 0).  Each vector must be axis-aligned: one component nonzero, the others at
 * most 1e-6 of its length, and the three along different world axes.  The
 * voxels are then permuted and flipped so that index axis w runs along
 * world axis +w, with spacing the absolute value of that component; the
 * origin becomes the world position of the new voxel (0, 0, 0).  Without
 * a permutation or flip the voxels are not touched; otherwise the call
 * allocates a second buffer of the volume's size.
 * With flags ALIGN_IGNORE_ORIENTATION the voxels stay as they are,
 * spacings are the vectors' lengths and the origin is taken as given.
 * On success err (when not NULL) has code 0 and a note when the flag
 * dropped an orientation (otherwise an empty msg).
 * Errors (v unchanged): ALIGN_EINVAL (NULL v or dir, v without data or of
 * a bad type, a vector zero or not finite, an origin not finite),
 * ALIGN_EUNSUPPORTED (oblique directions, or two along one world axis:
 * the message names the axis and its vector), ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_volume_orient(align_volume *v, const double dir[9],
                                     const double origin[3], unsigned flags,
                                     align_error *err);

/* ------------------------------------------------------------------------
 * NRRD files (magics NRRD0001 .. NRRD0005)
 *
 * Read: dimension 3 (or 4 whose first size is 1, e.g. a one-component
 * axis); endian little or big, required (as teem requires it) for samples
 * of more than one byte in a binary encoding; attached data after the
 * first blank line, or a detached "data file:" relative to the header's
 * directory (absolute paths as they are); line skip; byte skip (-1: the
 * data are the file's last bytes, raw only; with gzip or bzip2 the skip
 * counts decoded bytes).
 *
 * Types: those a volume holds as they are; signed char (int8), int
 * (int32), unsigned int (uint32) and double are converted as the file
 * sample types above say (int8 -> i16; int, uint, double -> f32), with a
 * note (below).  long long, unsigned long long and block are refused.
 *
 * Encodings: raw; gzip (gz; gzip or zlib streams, concatenated members
 * allowed; a stream that holds more than sizes say is rejected, after
 * inflating at most one byte past the need, and so is one whose further
 * member adds data; bytes after the stream that are no member are
 * ignored); ascii (text, txt): numbers separated by
 * blanks or commas, whole numbers in range for integer types, the first
 * sizes' worth taken; bzip2 (bz2) only through align_nrrd_opts.bzip2,
 * which alignctl provides (libalign links no bzip2).  hex and zrl are
 * refused.  Raw data past what sizes need are rejected (use byte skip -1
 * for data at the end of a longer file); in ascii files they are ignored.
 * The header file and a data file must be regular files: a FIFO or a
 * device is refused without being opened for reading.
 *
 * Spacing and orientation (see "Orientation" above): "spacings" give the
 * spacing ("nan" means 1), voxels in stored order; a negative one is a
 * flipped axis (teem's unu flip writes one), honoured as the space
 * directions (s,0,0) (0,s,0) (0,0,s) would be (lengths only with
 * ALIGN_IGNORE_ORIENTATION).
 * "space directions" (one vector per axis, "none" for the non-spatial
 * first axis of dimension 4) are honoured as align_volume_orient() does:
 * axis-aligned ones in any permutation and sign put the volume in world
 * order; oblique ones, vectors of other than 3 components, or "none" on a
 * spatial axis are ALIGN_EUNSUPPORTED unless the flags say
 * ALIGN_IGNORE_ORIENTATION (lengths only, stored order).  A vector of NaN
 * components counts as "none" (one with NaN in only some is
 * ALIGN_EFORMAT, naming it); all three "none" means spacing 1.
 * "space origin" gives the origin (NaN components: 0), moved with the
 * reorder.  "space" (right-anterior-superior, left-posterior-superior,
 * 3D-right-handed, ...) and "space dimension" are not interpreted: the
 * world is the file's space as given.  Comments, key:=value pairs and the
 * other descriptive fields (content, kinds, centers, labels, units,
 * measurement frame, ...) are ignored.
 *
 * Notes: on success err (when not NULL) has code 0 and msg empty, or a
 * note of what the reader changed and did not refuse, e.g. "line 4: type
 * 'double' -> f32: 3 of 512 values rounded" or "line 7: space directions
 * taken as lengths only (orientation ignored)".
 *
 * Errors, each with a message naming the problem (and its header line):
 *   ALIGN_EINVAL       NULL path, buf or out
 *   ALIGN_EFORMAT      bad magic, malformed or duplicate field, unknown
 *                      field or type, missing dimension/type/sizes/encoding,
 *                      per-axis count not matching dimension, endian
 *                      missing for multi-byte binary samples, spacings and
 *                      space directions both given, a zero or infinite
 *                      direction, corrupt gzip, gzip holding more data than
 *                      sizes say, an ascii value that is not a number of
 *                      the type
 *   ALIGN_EUNSUPPORTED other dimensions, a NRRD type or encoding (hex,
 *                      bzip2 without a decoder, ...) the library does not
 *                      handle, an orientation it cannot honour (above),
 *                      multi-file data ("LIST" or a %d pattern), a detached
 *                      header read from memory without a directory, a file
 *                      that is no regular file (a device, a FIFO)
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
/*
 * The same from a buffer of len bytes holding a header (and attached
 * data).  dir_for_detached is the directory a "data file:" is relative to;
 * NULL rejects detached data with ALIGN_EUNSUPPORTED.
 */
ALIGN_EXTERN int align_nrrd_read_mem(const void *buf, size_t len,
                                     const char *dir_for_detached,
                                     align_volume **out, align_error *err);

/*
 * A decoder for an encoding the library does not link (bzip2), given by
 * the caller: decode the stream in[0, in_len) (members may follow each
 * other), drop its first skip bytes and fill out[0, out_len) with the
 * next ones, then check that the member ends there.  0 on success;
 * ALIGN_ETRUNCATED when the stream ends early, ALIGN_EFORMAT when it is
 * corrupt or its member holds more (decode at most one byte past the
 * need), ALIGN_ENOMEM; a message in err.  ctx is align_nrrd_opts.ctx.
 */
typedef int align_nrrd_decoder(void *ctx, const void *in, size_t in_len,
                               uint64_t skip, void *out, size_t out_len,
                               align_error *err);

typedef struct align_nrrd_opts {
	unsigned flags;            /* 0 or ALIGN_IGNORE_ORIENTATION */
	align_nrrd_decoder *bzip2; /* NULL: bzip2 is ALIGN_EUNSUPPORTED */
	void *ctx;
	size_t max_bytes;          /* > 0: refuse, before allocating, a volume
	                              (or its file's samples) past this many
	                              bytes: ALIGN_ELIMIT; 0: no limit */
} align_nrrd_opts;

/* align_nrrd_read() and align_nrrd_read_mem() with options (NULL: all 0,
 * as those two read). */
/* align_nrrd_read_opts() with only max_bytes set. */
ALIGN_EXTERN int align_nrrd_read_max(const char *path, size_t max_bytes,
                                     align_volume **out, align_error *err);
ALIGN_EXTERN int align_nrrd_read_opts(const char *path,
                                      const align_nrrd_opts *opts,
                                      align_volume **out, align_error *err);
ALIGN_EXTERN int align_nrrd_read_mem_opts(const void *buf, size_t len,
                                          const char *dir_for_detached,
                                          const align_nrrd_opts *opts,
                                          align_volume **out,
                                          align_error *err);

/*
 * An NRRD file read a few z-planes at a time, never whole: what
 * align_nrrd_read_opts() reads, plane by plane.  Open fills *info (data
 * NULL: dimensions, type, spacing and origin of the volume it yields; a
 * note in err as the reader gives one); read gives the next `planes`
 * planes (nx*ny*planes voxels, x fastest, the volume's type, host order)
 * into dst, and after the last one checks that the data end there (with
 * the conversion's note in err).  Raw and gzip encodings stream, and
 * space directions that flip or swap x and y; ALIGN_EUNSUPPORTED, naming
 * why, for ascii, bzip2 and directions that reverse or move z: read such
 * a file whole.  opts.max_bytes does not apply.  Errors otherwise as
 * align_nrrd_read(); after one, only close.
 */
typedef struct align_nrrd_stream align_nrrd_stream;
ALIGN_EXTERN int align_nrrd_stream_open(align_nrrd_stream **out, const char *path,
                                        const align_nrrd_opts *opts, align_volume *info,
                                        align_error *err);
ALIGN_EXTERN int align_nrrd_stream_read(align_nrrd_stream *s, void *dst, size_t planes,
                                        align_error *err);
ALIGN_EXTERN void align_nrrd_stream_close(align_nrrd_stream *s);

enum { ALIGN_NRRD_RAW = 0, ALIGN_NRRD_GZIP = 1 };

/*
 * Write v as NRRD0004: type uint8/uint16/int16/float, dimension 3, sizes,
 * space 3D-right-handed, space directions (the spacings on the diagonal)
 * and space origin (printed exactly, %.17g), endian little, encoding raw
 * or gzip.  Reading it back gives the same volume bit for bit.  With detached != 0
 * the header goes to path and the data to a file beside it named after
 * path without its .nhdr/.nrrd suffix plus ".raw" or ".raw.gz" (named in
 * the header relative to it); otherwise the data follow the header in path.
 * Existing files are replaced; on failure the files written are removed.
 * Errors: ALIGN_EINVAL (NULL, unknown encoding, v with a bad type, zero
 * dimension, no data, spacing not > 0 and finite or origin not finite;
 * a path with a newline), ALIGN_EOVERFLOW, ALIGN_EIO (message has strerror's text),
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
 * ALIGN_EIO, ALIGN_ENOMEM.  *out is written only on success.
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
