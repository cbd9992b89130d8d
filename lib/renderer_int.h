/* Rendering between the renderer and the rest of the library: view
 * geometry, the warp in rows, slab columns, the ray caster over a range
 * of slots, its per-frame tables.  align__ names, never installed.  (The
 * ray caster's own internals are render_int.h.) */
#ifndef ALIGN_RENDERER_INT_H
#define ALIGN_RENDERER_INT_H

#include <stdatomic.h>
#include <stddef.h>
#include "core_int.h"

/* ---- rendering (view.c, render.c) */
/* sin and cos of deg degrees, exact at multiples of 90. */
void align__sincosd(double deg, double *s, double *c);
/* The slot axis ua and marching axis ma (0 = x, 2 = z) of a sector. */
int align__axes(int sector, int *ua, int *ma);
/* The length of (x, y, z) without overflow or underflow on the way (scaled
 * by the largest component where the squares would leave the double
 * range; sqrt(x^2 + y^2 + z^2) itself, bit for bit, inside it).  Infinite
 * only when the length itself exceeds DBL_MAX; NaN if a component is. */
double align__norm3(double x, double y, double z);
/* v / |v| into u, robust as align__norm3() (v / its length itself, bit for
 * bit, where that length is a normal double); 0, or ALIGN_ERANGE for a
 * zero or non-finite v (u untouched). */
int align__unit3(const double v[3], double u[3]);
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
/* pool.c: up to ALIGN__POOL_MAX worker threads kept between runs (fewer
 * if some do not start); run() calls fn(arg) on each and on the caller,
 * and returns when all have returned.  A NULL pool runs fn on the caller. */
#define ALIGN__POOL_MAX 63
typedef struct align__pool align__pool;
int align__pool_create(align__pool **out, unsigned workers);
void align__pool_run(align__pool *p, void *(*fn)(void *), void *arg);
void align__pool_destroy(align__pool *p);
/* slab.c: bytes between planes of a column, and a held slot's column
 * (its cell at plane 0), or NULL (also during a shift step). */
size_t align__slab_rowstride(const align_slab *s);
const unsigned char *align__slab_column(const align_slab *s, size_t slot);

/* render.c: align_render_slab() for owned slots h0 <= h < h1 only (the
 * order align_slab_held_slot() gives), so threads can share a slab.
 * *pays, -1 before the pass's first call, keeps whether skip tables pay
 * for the slab's pass, which its threads' calls then share. */
typedef struct align__tflut align__tflut;
typedef struct align__vsum align__vsum;
int align__render_slots(const align_slab *sl, const align_volume *vol, const align_tf *tf,
                        const align__tflut *lut, const align__vsum *vs,
                        const align_render_opts *o, align_base *b, size_t h0, size_t h1,
                        atomic_int *pays, align_render_stats *st);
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
/* The same table for the step of another geometry: the function's part
 * is kept, only what a step adds is computed again (and nothing when its
 * length is the same): a renderer's frames share one table. */
int align__tflut_retime(align__tflut *L, const align_render_opts *o, const align_base_geom *g);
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

#endif
