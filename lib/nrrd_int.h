/* NRRD internals shared by nrrd.c (whole volumes) and nrrd_stream.c (a
 * plane at a time).  align__ names, never installed. */
#ifndef ALIGN_NRRD_INT_H
#define ALIGN_NRRD_INT_H

#include <stdio.h>
#include "internal.h"

#define AXES_MAX 16 /* NRRD_DIM_MAX of teem */

enum {
	F_DIMENSION, F_TYPE, F_SIZES, F_ENCODING, F_ENDIAN, F_SPACINGS,
	F_SPACEDIRS, F_SPACEORIGIN, F_DATAFILE, F_LINESKIP, F_BYTESKIP, F_COUNT,
	F_IGNORED = F_COUNT
};

enum { ENC_RAW, ENC_GZIP, ENC_BZIP2, ENC_ASCII, ENC_REFUSED };

/* What a header says, once parsed. */
typedef struct align__nrrd_hdr {
	const char *val[F_COUNT]; /* value text of each field, or NULL */
	int line[F_COUNT];
	int dim, enc, big;
	int ftype, type;          /* the file's sample type, the volume's */
	size_t size[AXES_MAX], count, bytes; /* voxels; bytes of the file's samples */
	double sp[3], origin[3];
	double dir[9];            /* space directions of the spatial axes */
	int oriented;             /* dir to be honoured as orient says */
	align__orient orient;
	uint64_t line_skip, byte_skip;
	int tail; /* byte skip -1 */
	unsigned flags;           /* ALIGN_IGNORE_ORIENTATION */
	char note[sizeof ((align_error *)0)->msg];
} align__nrrd_hdr;

/* Parse the header text (mutable, NUL-terminated, len bytes) into h. */
int align__nrrd_parse(char *text, size_t len, unsigned flags, align__nrrd_hdr *h,
                      align_error *err);
/* Open the NRRD file path and read its header: *text (NUL-terminated, hlen
 * bytes; free it), *f positioned where attached data begin (close it). */
int align__nrrd_head(const char *path, char **text, size_t *hlen, FILE **f,
                     align_error *err);
/* dir (dlen bytes) + "/" + name, or name itself when absolute; NULL
 * without memory. */
char *align__nrrd_join(const char *dir, size_t dlen, const char *name);
/* The directory of path for its detached data (length in *dlen). */
const char *align__nrrd_dir(const char *path, size_t *dlen);
/* Skip the line and byte skips and check, before anything is allocated,
 * that s can hold what h says. */
int align__nrrd_seek_data(const align__nrrd_hdr *h, align__src *s, align_error *err);
/* After raw data: more than the sizes say is EFORMAT (byte skip -1 aside). */
int align__nrrd_raw_end(const align__nrrd_hdr *h, const align__src *s, align_error *err);
/* Note in h that changed of its samples were not held exactly as its type. */
void align__nrrd_type_note(align__nrrd_hdr *h, size_t changed);

#endif
