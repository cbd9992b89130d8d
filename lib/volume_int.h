/* Volumes between their files: creation with a message, voxel types,
 * orientation.  align__ names, never installed. */
#ifndef ALIGN_VOLUME_INT_H
#define ALIGN_VOLUME_INT_H

#include <stddef.h>
#include <stdint.h>
#include "core_int.h"

/* ---- volumes (volume.c) ---- */

/* align_volume_create() that also explains a failure in *err. */
int align__volume_new(align_volume **out, size_t nx, size_t ny, size_t nz,
                      int type, align_error *err);
/* Bytes of one sample of a volume type or a file sample type (ALIGN_I8
 * ...); 0 if unknown.  The volume type it becomes (itself for volume
 * types); 0 if unknown. */
size_t align__sample_size(int type);
int align__held_type(int type);
/* align_type_parse() that also returns the file sample types. */
int align__type_parse_file(const char *name, int *type);
/* Sample i of the samples of type at p. */
double align__sample_get(int type, const void *p, size_t i);
/* Store value as voxel i of v, as align_volume_set() does; 1 when what is
 * stored differs from value (rounded or clamped), 0 when exact. */
int align__store(align_volume *v, size_t i, double value);
/* Fill v with v's voxel count of samples of type at src, each slope*x +
 * inter; the number of values not stored exactly. */
size_t align__convert(align_volume *v, int type, const void *src, double slope,
                      double inter);
/* Append to a note ("; " between parts), as printf would. */
void align__note(char *note, size_t len, const char *fmt, ...) ALIGN__PRINTF(3, 4);
/* The note of a conversion of n values from what to type to. */
void align__convert_note(char *note, size_t len, const char *what, int to,
                         size_t changed, size_t n);
/* Success with a note: err (when not NULL) gets code 0 and note; 0. */
int align__done(align_error *err, const char *note);
/* ---- orientation (orient.c) ---- */

/* How index axis a of a file maps to the world: along world axis perm[a],
 * reversed when flip[a], with spacing sp[a] (len[a]: the vector's length). */
typedef struct align__orient {
	int perm[3], flip[3];
	double sp[3], len[3];
	int lengths; /* ALIGN_IGNORE_ORIENTATION: stored order, sp = len */
	int dropped; /* ... and that dropped a reorder or an oblique direction */
} align__orient;
/* What the refusals of an orientation suggest. */
#define ALIGN__IGNORE_HINT \
	"(ALIGN_IGNORE_ORIENTATION, alignctl --ignore-orientation: lengths only)"
/* Decide from the directions alone (before any data are read), with
 * align_volume_orient()'s errors and messages. */
int align__orient_plan(const double dir[9], unsigned flags, align__orient *o,
                       align_error *err);
/* The dimensions N, spacings S and origin O of an n[0]*n[1]*n[2] volume
 * once reordered as planned; 1 if its voxels move. */
int align__orient_geometry(const align__orient *o, const double dir[9],
                           const double origin[3], const size_t n[3], size_t N[3],
                           double S[3], double O[3]);
/* Reorder v as planned; its origin (NULL: 0) moves to the new voxel 0.
 * v is unchanged on failure (ALIGN_ENOMEM). */
int align__orient_apply(align_volume *v, const align__orient *o, const double dir[9],
                        const double origin[3], align_error *err);

/* 1 on a big-endian host, 0 on a little-endian one. */
int align__host_big_endian(void);
/* Reverse the bytes of each of count items of size bytes (size 1: no-op). */
void align__swap_bytes(void *data, size_t count, size_t size);

/*
 * Bytes of an nx*ny*nz volume of type, checked as align_volume_create()
 * checks it (EINVAL, EDIMS, EOVERFLOW), with a message in *err.
 */
int align__volume_size(size_t nx, size_t ny, size_t nz, int type,
                       size_t *bytes, align_error *err);

#endif
