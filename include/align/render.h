/*
 * libalign rendering: rays cast through aligned slabs, base-plane images,
 * the final warp, and a whole pipeline in one process.
 * Part of <align.h>; include that, not this file.
 *
 * Every PU renders the rays of its own slots from its own cells: after
 * alignment the ray of slot i meets, at plane k, the cell of slot i and --
 * for interpolation -- cells of slots i-pad .. i+pad, its pads.  Rays are
 * cast from a base plane: the centre plane of the major axis, or for steep
 * pitch (|dy| > |d_major| in voxel units) the centre y plane.  Base-plane
 * images of all PUs are joined and warped (affine, bilinear) onto the image
 * plane.  Samples outside the volume's box of voxel centres are empty, so a
 * slot that holds two rays (one wrapped round the torus) never interpolates
 * across the seam between them.
 */
#ifndef ALIGN_RENDER_H
#define ALIGN_RENDER_H

enum {
	ALIGN_SAMPLE_NEAREST = 0,   /* the discrete ray: the slot's own cells */
	ALIGN_SAMPLE_BILINEAR = 1,  /* on slice walls: linear across slots and y */
	ALIGN_SAMPLE_TRILINEAR = 2  /* anywhere along the ray */
};
enum { ALIGN_CLASSIFY_POST = 0, ALIGN_CLASSIFY_PRE = 1 };
enum { ALIGN_MODE_COMPOSITE = 0, ALIGN_MODE_MIP = 1 };
#define ALIGN_MAX_LIGHTS 8
#define ALIGN_MAX_SAMPLES 64
#define ALIGN_MAX_CLIPS 6
#define ALIGN_MAX_SHININESS 1e4 /* the specular power's limit (VTK's: 128) */

typedef struct align_render_opts {
	int sampling;      /* ALIGN_SAMPLE_* */
	unsigned samples;  /* samples per slice interval, 1..ALIGN_MAX_SAMPLES */
	int classify;      /* ALIGN_CLASSIFY_POST or _PRE */
	int mode;          /* ALIGN_MODE_COMPOSITE (emission-absorption) or _MIP */
	double ert;        /* stop a ray at this opacity, in (0, 1]; 0: never */
	double opacity_unit; /* world length over which a sample of opacity a
	                        blocks a (VTK's ScalarOpacityUnitDistance); > 0 */
	int skip_empty;    /* skip samples the transfer function makes empty */
	unsigned nlights;  /* 0: no shading, and no gradients are computed */
	double light[ALIGN_MAX_LIGHTS][3]; /* world directions toward each light:
	                                      finite, not zero, of any length */
	double ambient, diffuse, specular; /* Blinn-Phong, each in [0, 1] as
	                                      vtkVolumeProperty clamps them */
	double shininess;  /* specular power, 0..ALIGN_MAX_SHININESS */
	/* Cutting away (a cropping box and clip planes), in voxel
	 * coordinates: voxel (x, y, z) at (x, y, z), whatever the spacing and
	 * origin (align_crop_from_world() and align_clip_from_world() convert
	 * world ones).  See "Cutting away" below. */
	int crop;          /* 1: keep only crop_box */
	double crop_box[6]; /* x0, x1, y0, y1, z0, z1: x0 <= x <= x1, ... */
	unsigned nclips;   /* clip planes in use, 0..ALIGN_MAX_CLIPS */
	double clip[ALIGN_MAX_CLIPS][4]; /* a, b, c, d: keep a x + b y + c z <= d */
	int clip_view;     /* 1: keep only depth >= clip_depth (below) */
	double clip_depth; /* world length along the rays from the volume's centre */
	/* Rays on every stride-th base column only (see "Strided base
	 * images" below); 0 or 1: every column, 1..ALIGN_MAX_STRIDE. */
	unsigned stride;
} align_render_opts;
#define ALIGN_MAX_STRIDE 4
/*
 * Strided base images, a cheap preview.  With stride k > 1 only the base
 * columns whose ray U0 = g->u0 + a is a multiple of k are cast (k times
 * fewer rays); the others are written transparent, and
 * align_base_fill() then fills each linearly from the cast columns either
 * side, so the warp upscales the coarse image along u.  Rows are all
 * cast (the column march runs over rows at once).  Which columns are cast
 * depends on U0 alone, so the frame is the same for any node count.
 */
/*
 * Cutting away.  A sample is kept when its position is inside the crop box
 * (when crop is set), on the kept side of every clip plane, and (with
 * clip_view) at a depth of clip_depth or more: depth is the world distance
 * from the volume's centre along the rays, so the plane faces the camera
 * and turns with the view (as a camera's near plane does); 0 cuts through
 * the centre, negative values nearer the camera.  The position of a
 * bilinear or trilinear sample is the point on the ray where it is taken;
 * that of a nearest sample is the voxel it reads, so a crop box with
 * nearest sampling is the frame of the volume with every voxel outside the
 * box set to a transparent value, bit for bit (composite; a MIP ray that
 * keeps no sample is transparent, as one that misses the volume).
 * Boundaries are inside.
 * Box and planes meet in a convex region: each ray crosses it once, and
 * the march takes only the samples inside (rays and column positions
 * outside cost nothing).  Cutting is a render-stage change: it moves no
 * data.  With none of it, rendering is what it was without these fields.
 */
/*
 * Shading is two-sided Blinn-Phong on the normalized gradient of the
 * scalar.  Where the gradient is faint its direction is noise, so a sample
 * is shaded in proportion to the gradient's length up to a 64th of the
 * transfer function's value span (last point minus first) per voxel of the
 * finest spacing, and left unlit at zero: flat regions keep their colour
 * instead of sparkling.
 */

/* Defaults: nearest, 1 sample, post-classification, composite, ert 0.99,
 * opacity unit 1, empty-space skipping on, no lights, ka 0.3 kd 0.7 ks 0.3
 * shininess 20, no crop, no clip planes, stride 1. */
ALIGN_EXTERN void align_render_opts_default(align_render_opts *o);

/*
 * World coordinates (origin + index * spacing, align_volume) to the voxel
 * coordinates of the cutting fields, for vol (its spacing and origin; data
 * not read).  align_crop_from_world(): box x0, x1, y0, y1, z0, z1 in world
 * units into voxel; align_clip_from_world(): the half-space n . p <= d,
 * world[4] = (nx, ny, nz, d), into voxel (the same half-space).  in and
 * out may be the same array.  ALIGN_EINVAL (NULL), ALIGN_ERANGE (a number
 * not finite, a box with x0 > x1, ..., a normal of zero).
 */
ALIGN_EXTERN int align_crop_from_world(const align_volume *vol, const double world[6],
                                       double voxel[6]);
ALIGN_EXTERN int align_clip_from_world(const align_volume *vol, const double world[4],
                                       double voxel[4]);

/*
 * Pad slices the options need on each side of a slab: the sampling's
 * (nearest 0, bilinear 1, trilinear 2) plus 1 when lights ask for
 * gradients (central differences at the footprint's voxels).  A negative
 * ALIGN_E* code if o is invalid (ALIGN_EINVAL, e.g. nclips above
 * ALIGN_MAX_CLIPS; ALIGN_ERANGE: non-finite or out-of-range numbers, e.g.
 * ert outside [0, 1], with lights a coefficient ka, kd or ks outside
 * [0, 1] or a shininess outside [0, ALIGN_MAX_SHININESS], a crop box with
 * x0 > x1, a clip plane's normal zero, stride past ALIGN_MAX_STRIDE).
 */
ALIGN_EXTERN int align_render_pad(const align_render_opts *o);

/*
 * The build of the ray caster's inner loops this process runs, the best
 * its processor has: "avx512" (AVX-512 at 256-bit vectors), "avx2" or
 * "baseline".  Every build gives the same bits, so the nodes of one ring
 * may differ; only their speed does.  A static string.
 */
ALIGN_EXTERN const char *align_render_isa(void);

/*
 * Where rays start and how they run, for a volume of the given dims and
 * spacing seen from a view.  Fields are read by the renderer and the warp;
 * treat them as read-only.
 */
typedef struct align_base_geom {
	double yaw_index;  /* yaw in voxel space: the angle volumes are aligned to */
	int sector;        /* its sector and exact slope (align_yaw_sector) */
	double slope;
	int ymajor;        /* 1: rays step along y (steep pitch) */
	int32_t u0, v0;    /* base grid: rays (u0 + a, v0 + b), a < nu, b < nv */
	size_t nu, nv;
	/* voxel-space geometry of the rays */
	double dir[3];     /* ray direction in voxel units, (x, y, z) */
	double ty;         /* m-major: dy/dm;  y-major: dm/dy */
	double step;       /* world length of one unit of the marching axis */
	int front;         /* +1: front to back is increasing marching coordinate */
	size_t nx, ny, nz;
	double sx, sy, sz;
} align_base_geom;

/*
 * Geometry for volume vol (only its dims and spacing are read: data may be
 * NULL) seen from view.  Lengths are taken without overflow on the way, so
 * any spacing from the smallest normal double to near DBL_MAX works.
 * Errors: ALIGN_EINVAL (NULL), ALIGN_EANGLE (an angle not finite),
 * ALIGN_ERANGE (|pitch| > 90; a spacing not positive, not finite or without
 * a finite reciprocal; a step whose world length exceeds DBL_MAX),
 * ALIGN_EDIMS.
 */
ALIGN_EXTERN int align_base_geometry(const align_volume *vol,
                                     const align_view_angles *view,
                                     align_base_geom *g);

/* A base-plane image: nu * nv premultiplied RGBA rays, column-major
 * (ray (a, b) at rgba[4 * (a * nv + b)]). */
typedef struct align_base {
	align_base_geom g;
	float *rgba;
} align_base;

ALIGN_EXTERN int align_base_create(align_base **out, const align_base_geom *g);
ALIGN_EXTERN void align_base_destroy(align_base *b);
/* Transparent black everywhere. */
ALIGN_EXTERN void align_base_clear(align_base *b);
/*
 * After rendering b with o->stride k > 1: each column whose U0 is not a
 * multiple of k becomes the linear interpolation, along u, of the cast
 * columns either side (transparent past the image's edges).  Cast columns
 * are not changed, so filling again changes nothing.  With k 0 or 1 it
 * does nothing.  ALIGN_EINVAL (NULL), ALIGN_ERANGE (k past
 * ALIGN_MAX_STRIDE).
 */
ALIGN_EXTERN int align_base_fill(align_base *b, const align_render_opts *o);

/* What one render call did. */
typedef struct align_render_stats {
	uint64_t rays;          /* rays cast */
	uint64_t samples;       /* samples taken */
	uint64_t skipped;       /* samples skipped as empty space */
	uint64_t terminated;    /* rays stopped early */
} align_render_stats;

/*
 * Render the rays of slab s's owned slots into b (columns of other slots
 * are left untouched), reading only cells s holds.  vol gives the voxel
 * type and spacing (data not read).  s must be aligned to b->g (its sector
 * and pattern; ALIGN_ESTATE otherwise) with at least align_render_pad(o)
 * pad slices (ALIGN_ESTATE).  tf maps values to colour and opacity a, the
 * opacity of o->opacity_unit of material: a step of world length ds
 * composites with 1 - (1 - a)^(ds / opacity_unit).  st may be NULL;
 * counts are added to it.
 */
ALIGN_EXTERN int align_render_slab(const align_slab *s, const align_volume *vol,
                                   const align_tf *tf,
                                   const align_render_opts *o, align_base *b,
                                   align_render_stats *st);

/*
 * Tiles: the columns of a base image that one PU's rays fall on, for
 * rendering on a ring where every PU sends only its own part to the node
 * that assembles the frame.  Column a (ray U0 = g->u0 + a) belongs to the
 * PU owning the slot whose intercept is U0 mod n; every column belongs to
 * exactly one PU.
 *
 * align_base_runs() gives PU q's columns as runs: runs[2j] is the first
 * column of run j and runs[2j+1] its length, in increasing order, never
 * adjacent.  At most cap runs are written; *nruns gets the number of runs
 * and *ncols the number of columns (either may be NULL), also when cap is
 * too small (then ALIGN_ERANGE; cap = g->nu is always enough).
 * ALIGN_EINVAL, ALIGN_EMISMATCH (g is not for l's volume).
 */
ALIGN_EXTERN int align_base_runs(const align_layout *l, unsigned q,
                                 const align_base_geom *g, uint32_t *runs,
                                 size_t cap, size_t *nruns, size_t *ncols);
/*
 * align_render_slab() into a tile instead of a whole base image: the
 * columns align_base_runs() gives for s's PU, in order, each g->nv RGBA
 * rays (so ncols * g->nv * 4 floats, ncols as align_base_runs() said;
 * ALIGN_EINVAL if it differs).  Every value is bit for bit what
 * align_render_slab() writes into the same column.  Errors as
 * align_render_slab().
 */
ALIGN_EXTERN int align_render_tile(const align_slab *s, const align_volume *vol,
                                   const align_tf *tf,
                                   const align_render_opts *o,
                                   const align_base_geom *g, float *tile,
                                   size_t ncols, align_render_stats *st);

/* Default frame size: ceil of the world-space diagonal of the volume's box
 * (n * spacing per axis), the same for W and H, so every view fits. */
ALIGN_EXTERN int align_frame_default_size(const align_volume *vol, size_t *w,
                                          size_t *h);

/*
 * Warp base image b onto frame f (its w x h are used) for view (the roll is
 * applied here) at zoom pixels per world unit; pixel (i, j) looks at the
 * ray through c + ((i - (W-1)/2) r + ((H-1)/2 - j) u) / zoom, sampled
 * bilinearly from b (transparent outside it).  ALIGN_EINVAL, ALIGN_ERANGE
 * (zoom not finite and > 0, or pixels that lie beyond the double range in
 * voxel coordinates), ALIGN_EMISMATCH (view not b's).
 */
ALIGN_EXTERN int align_warp(const align_base *b, const align_view_angles *view,
                            double zoom, align_frame *f);

/* ------------------------------------------------------------------------
 * Stages: which parts of a frame must run again.  The alignment depends on
 * the yaw alone (as aligned: g->yaw_index), the base image on yaw, pitch,
 * the options and the transfer function, the frame on all of those plus
 * roll, zoom and size.  align_renderer follows these rules, and so can any
 * other pipeline (alignd's entry node does), so that both do the same work
 * for the same stream of views.
 */
#define ALIGN_STAGE_ALIGN 1u
#define ALIGN_STAGE_RENDER 2u
#define ALIGN_STAGE_WARP 4u

typedef struct align_stages {
	int aligned, have_base, have_frame;
	int dirty;                    /* options or transfer function changed */
	double yaw_index;             /* what the volume is aligned to */
	align_view_angles bview;      /* what the base image shows */
	align_view_angles fview;      /* and the frame */
	double fzoom;
	size_t fw, fh;
} align_stages;

/* Nothing done yet: the next frame runs every stage. */
ALIGN_EXTERN void align_stages_reset(align_stages *s);
/*
 * The stages (ALIGN_STAGE_* bits) a frame of view at zoom and size w x h
 * needs, with g its geometry (align_base_geometry).  A frame that needs
 * none is the previous one again.  RENDER implies WARP.
 */
ALIGN_EXTERN unsigned align_stages_need(const align_stages *s,
                                        const align_base_geom *g,
                                        const align_view_angles *view,
                                        double zoom, size_t w, size_t h);
/* Record that stage (one ALIGN_STAGE_* bit) ran for this frame. */
ALIGN_EXTERN void align_stages_done(align_stages *s, unsigned stage,
                                    const align_base_geom *g,
                                    const align_view_angles *view,
                                    double zoom, size_t w, size_t h);

/* ------------------------------------------------------------------------
 * The whole pipeline in one process: p simulated PUs, aligned
 * incrementally from frame to frame, doing only what each frame needs.
 */
typedef struct align_renderer align_renderer;

typedef struct align_frame_stats {
	double align_s, render_s, warp_s; /* seconds spent, 0 when skipped */
	int aligned, rendered, warped;    /* which stages ran */
	align_stats shift;                /* what the alignment moved */
	align_render_stats render;
} align_frame_stats;

/*
 * A renderer over volume vol (referenced: keep it alive), split over
 * `nodes` PUs with `partition`, pads chosen for o.  tf is referenced.
 * Errors as align_layout_create() and align_render_pad(), ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_renderer_create(align_renderer **out,
                                       const align_volume *vol, unsigned nodes,
                                       int partition, const align_tf *tf,
                                       const align_render_opts *o);
ALIGN_EXTERN void align_renderer_destroy(align_renderer *r);
/* Change options or transfer function (NULL keeps the one in use): the
 * next frame re-renders (and ALIGN_ESTATE if the options need more pads
 * than the renderer was made with). */
ALIGN_EXTERN int align_renderer_set(align_renderer *r, const align_tf *tf,
                                    const align_render_opts *o);
/*
 * One frame of size f->w x f->h at zoom.  Aligns only when the yaw
 * changed, renders only when yaw, pitch, options or tf changed, warps only
 * when anything changed; st (may be NULL) says what ran.  Scale
 * invariant: spacing s, opacity unit s and zoom 1/s give the frame of
 * s = 1 for any s the numbers hold.  ALIGN_ERANGE where they do not, as
 * align_base_geometry() and align_warp() say, or (composite) when a step
 * is no length, or an infinite one, in opacity units (step / samples /
 * opacity_unit); never a frame with NaN or infinity.
 */
ALIGN_EXTERN int align_renderer_frame(align_renderer *r,
                                      const align_view_angles *view,
                                      double zoom, align_frame *f,
                                      align_frame_stats *st);
/*
 * Threads that cast rays (1..64; 0, the default: one per online
 * processor).  Frames do not depend on it.  ALIGN_EINVAL past 64.
 */
ALIGN_EXTERN int align_renderer_threads(align_renderer *r, unsigned threads);
/* The simulated ring, for inspection. */
ALIGN_EXTERN const align_dvol *align_renderer_dvol(const align_renderer *r);

#endif
