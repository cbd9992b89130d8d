/* Internals shared between libalign's files: align__ names, never installed. */
#ifndef ALIGN_INTERNAL_H
#define ALIGN_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "align.h"

#if defined(__GNUC__)
#define ALIGN__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ALIGN__PRINTF(a, b)
#endif

/* Fill *err (when not NULL) with code and a formatted message; return code. */
int align__fail(align_error *err, int code, const char *fmt, ...) ALIGN__PRINTF(3, 4);

/* a*b into *out; 0 or ALIGN_EOVERFLOW. */
static inline int align__mul(size_t a, size_t b, size_t *out)
{
	if (a != 0 && b > SIZE_MAX / a)
		return ALIGN_EOVERFLOW;
	*out = a * b;
	return 0;
}

/* pattern.c: frames of the four sectors. */
size_t align__side_max(void);
size_t align__plane_extent(int sector, size_t nx, size_t nz);
size_t align__intercept(int sector, size_t i, size_t n, size_t nx, size_t nz);
int align__sigma(int sector);

/* plan.c: state j of a plan (sector returned, pattern out), volume extents. */
int align__plan_state(const align_plan *p, size_t j, const int32_t **pattern);
void align__plan_dims(const align_plan *p, size_t *nx, size_t *nz);
/* The yaw a plan ends at, and whether in the x-major frame (ALIGN_TO_ALT). */
void align__plan_end(const align_plan *p, double *yaw, int *alt);

/* layout.c: the groups of consecutive slots PU q holds, and where each starts
 * (mod n).  Group g's column c holds slot start + c. */
void align__layout_groups(const align_layout *l, unsigned q, size_t *groups,
                          size_t *len);
size_t align__layout_group_start(const align_layout *l, unsigned q, size_t g);

/* slab.c: cells moved inside a PU per plane unit shift; columns held. */
size_t align__slab_local_cells(const align_slab *s);
size_t align__slab_columns(const align_slab *s);
/* slab.c: round r of step st on a ring of one, whose messages are its own
 * cells: align_slab_round_pack() and _apply() without the buffers. */
int align__slab_round_self(align_slab *s, const align_plan *p, size_t st, unsigned r);

/* account.c: planes of d still moving toward dir in round r. */
size_t align__moving(const int32_t *d, size_t n, unsigned r, int dir);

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

/* ---- byte sources, gzip, raw data (rawio.c) ---- */

/*
 * fopen(path, "rb") of a regular file only: a FIFO, a device or a
 * directory is refused (ALIGN_EUNSUPPORTED, naming what it is) without
 * blocking or reading from it, so that /dev/zero cannot fill memory and a
 * FIFO without a writer cannot hang the caller.  NULL with *rc and *err
 * set on failure; what names the file in messages.
 */
FILE *align__fopen_regular(const char *path, const char *what, int *rc,
                           align_error *err);

/* Where voxel data come from: a memory buffer or an open file. */
typedef struct align__src {
	FILE *f;                  /* file source, or NULL for memory */
	const unsigned char *mem; /* memory source: mem[pos..len) is left */
	size_t len, pos;
	uint64_t left;            /* bytes left, when known */
	int known;                /* left is exact (memory, regular file) */
	const char *what;         /* names the data in messages: "data" */
} align__src;

void align__src_mem(align__src *s, const void *buf, size_t len,
                    const char *what);
/* File source from f's current position (f stays the caller's). */
void align__src_file(align__src *s, FILE *f, const char *what);
/* Up to n bytes into dst; *got says how many (fewer only at the end). */
int align__src_read(align__src *s, void *dst, size_t n, size_t *got,
                    align_error *err);
/* Skip n bytes / n lines; ETRUNCATED if the data end first. */
int align__src_skip(align__src *s, uint64_t n, align_error *err);
int align__src_skip_lines(align__src *s, uint64_t n, align_error *err);
/* Move to where exactly n bytes are left (NRRD byte skip -1). */
int align__src_tail(align__src *s, size_t n, align_error *err);
/* The rest of s: in place for memory, else read into a buffer returned in
 * *owned (free it; NULL for memory). */
int align__src_all(align__src *s, const unsigned char **data, size_t *len,
                   void **owned, align_error *err);
/*
 * Inflate a gzip or zlib stream (members may follow each other) from s:
 * skip decompressed bytes are dropped, the next need fill dst.  Never
 * produces more than one byte past skip + need; more data is EFORMAT.
 */
int align__inflate(align__src *s, void *dst, size_t need, uint64_t skip,
                   align_error *err);
/* Whether s can hold a stream of skip + need bytes at deflate's largest
 * ratio: 0, or ETRUNCATED / EOVERFLOW.  Call it before allocating need. */
int align__inflate_fits(const align__src *s, size_t need, uint64_t skip,
                        align_error *err);
/* v's voxels, little-endian, raw or gzip, to f (named path in messages). */
int align__write_data(FILE *f, const align_volume *v, int gzip,
                      const char *path, align_error *err);


/* The system's text for errno value e, thread-safely, in buf (returned). */
const char *align__syserr(int e, char *buf, size_t n);

/* ---- numbers in text (lib/parse.c): every format the library reads or
 * writes (NRRD, transfer functions, angles) and every message it forms
 * means "0.5" by 0.5 whatever LC_NUMERIC the program set. */

/* Blank for the text formats: space, tab, CR, LF, VT, FF (locale-free). */
static inline int align__blank(int c)
{
	return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' ||
	       c == '\f';
}

/*
 * Read one decimal number starting exactly at s (blanks are not skipped),
 * as strtod() does in the C locale whatever the program's locale; *end is
 * set past it.  The value may be inf or NaN ("inf", "nan", "1e999"): the
 * caller decides.  Hexadecimal is refused.  0, ALIGN_EFORMAT (no number at
 * s) or ALIGN_ENOMEM (no C locale object).
 */
int align__parse_number(const char *s, const char **end, double *out);
/* vsnprintf() and snprintf() in the C locale: a decimal point, always. */
int align__vsnprintf(char *buf, size_t n, const char *fmt, va_list ap) ALIGN__PRINTF(3, 0);
int align__snprintf(char *buf, size_t n, const char *fmt, ...) ALIGN__PRINTF(3, 4);

/* ---- frames (lib/frame.c), shared with lib/exr.c */

/*
 * Check that f is a usable frame whose every value v has |v| <= limit
 * (HUGE_VALF: finite only; NaN always fails).  0, ALIGN_EINVAL,
 * ALIGN_EDIMS, or ALIGN_ERANGE naming the first bad pixel and channel.
 */
int align__frame_check(const align_frame *f, float limit, align_error *err);

/* ---- rendering (view.c, render.c) */
/* sin and cos of deg degrees, exact at multiples of 90. */
void align__sincosd(double deg, double *s, double *c);
/* The slot axis ua and marching axis ma (0 = x, 2 = z) of a sector. */
int align__axes(int sector, int *ua, int *ma);
/* view.c: align_warp() in two parts, so threads can share a frame: the
 * affine map from pixel (i, j) to base-plane coordinates (a0 + i ai +
 * j aj, b0 + i bi + j bj), checked as align_warp() checks it, then rows
 * j0 <= j < j1 of f (each the same whatever the rows of the call). */
typedef struct align__warp_map {
	double a0, b0, ai, bi, aj, bj;
} align__warp_map;
int align__warp_setup(const align_base *b, const align_view_angles *view, double zoom,
                      const align_frame *f, align__warp_map *m);
void align__warp_rows(const align__warp_map *m, const align_base *b, align_frame *f,
                      size_t j0, size_t j1);
/* slab.c: bytes between planes of a column, and a held slot's column
 * (its cell at plane 0), or NULL (also during a shift step). */
size_t align__slab_rowstride(const align_slab *s);
const unsigned char *align__slab_column(const align_slab *s, size_t slot);

/* render.c: align_render_slab() for owned slots h0 <= h < h1 only (the
 * order align_slab_held_slot() gives), so threads can share a slab. */
typedef struct align__tflut align__tflut;
typedef struct align__vsum align__vsum;
int align__render_slots(const align_slab *sl, const align_volume *vol, const align_tf *tf,
                        const align__tflut *lut, const align__vsum *vs,
                        const align_render_opts *o, align_base *b, size_t h0, size_t h1,
                        align_render_stats *st);
/* render_sum.c: the value ranges of every voxel row (x, z) of v by the
 * skip tables' row blocks, taken once so that frames only look them up
 * (vs may be NULL: ranges from the slab).  A quarter of v's size for u8. */
int align__vsum_create(align__vsum **out, const align_volume *v);
void align__vsum_destroy(align__vsum *s);
/* Make s's skip quads current for the emptiness of lut and the axes of
 * sector (render_sum.c): rebuilt when the transfer function's emptiness
 * changes, not per frame.  Before the render threads start. */
int align__vsum_prepare(align__vsum *s, const align__tflut *lut, int sector);
/* Add b's counts into a (a may be NULL). */
void align__render_stats_add(align_render_stats *a, const align_render_stats *b);
/* The per-frame tables of the ray loop (render.c): the transfer function
 * for the step length align__render_lut_dt() gives, its emptiness, and the
 * specular power of o. */
int align__tflut_create(align__tflut **out, const align_tf *tf, const align_render_opts *o,
                        const align_base_geom *g);
double align__tflut_dt(const align__tflut *L);
double align__render_lut_dt(const align_render_opts *o, const align_base_geom *g);
/* One step's length in opacity units: the world length between samples
 * over o->opacity_unit. */
double align__render_dt(const align_render_opts *o, const align_base_geom *g);
/* The extinction (per opacity unit) of opacity a: -ln(1 - a), so that a step
 * of length dt composites with 1 - exp(-sigma dt) = 1 - (1 - a)^dt; for a = 1
 * a value large enough that every step is opaque, yet finite. */
double align__extinction(double a);
/* The gradient length (value per world unit) from which shading is whole:
 * a 64th of the transfer function's value span per voxel of the finest
 * spacing; 0 (always whole) for a transfer function of one value. */
double align__shade_full(const align_tf *tf, const align_base_geom *g);
void align__tflut_destroy(align__tflut *L);

/* slab.c, for slab files: the cells as one block; whether a shift step is
 * under way; replacing every cell and resetting to the initial state. */
const unsigned char *align__slab_data(const align_slab *s, size_t *len);
int align__slab_busy(const align_slab *s);
int align__slab_set_data(align_slab *s, const unsigned char *data, size_t len);

#endif
