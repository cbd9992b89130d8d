/*
 * libalign -- parallel volume rendering by incremental wrap-around-shear
 * alignment (Cohen-Or and Fleishman, "An Incremental Alignment Algorithm for
 * Parallel Volume Rendering").
 *
 * This header is the manual.  Every function returns 0 (ALIGN_OK) or a
 * negative ALIGN_E* code unless it says otherwise; align_strerror() turns a
 * code into text.  Functions that parse outside input also take an optional
 * align_error * that receives a message naming what was wrong.  On error an
 * object is left as it was before the call.
 *
 * Promises: the library never prints, never exits, installs no signal
 * handler, keeps no global mutable state (distinct objects may be used from
 * different threads at once; one object from one thread at a time), and
 * never crashes on corrupted input.  Memory is owned by the caller: each
 * _create has its _destroy, and _destroy(NULL) does nothing.  Numbers in
 * text it reads or writes (NRRD headers, transfer functions, angle lines,
 * messages) have a decimal point whatever LC_NUMERIC the program set.
 *
 * Conventions (the design conventions, DESIGN.md, shared with the project):
 * voxel (x, y, z) at offset x + nx*(y + ny*z); angles in degrees; VTK's and
 * ParaView's camera: at yaw 0 it sits on +z and rays travel along -z, +x to
 * the right and +y up; positive yaw moves it toward +x (about +y).
 */
#ifndef ALIGN_H
#define ALIGN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define ALIGN_EXTERN /* static linking only */
#elif defined(__GNUC__) && __GNUC__ >= 4
#define ALIGN_EXTERN __attribute__((visibility("default")))
#else
#define ALIGN_EXTERN
#endif

#define ALIGN_VERSION_MAJOR 0
#define ALIGN_VERSION_MINOR 1
#define ALIGN_VERSION_PATCH 0
#define ALIGN_VERSION_STRING "0.1.0"

/* The library's version at run time, e.g. "0.1.0". */
ALIGN_EXTERN const char *align_version(void);

/* ------------------------------------------------------------------------
 * Errors
 */
enum {
	ALIGN_OK = 0,
	ALIGN_EINVAL = -1,       /* invalid argument (NULL, zero, bad enum) */
	ALIGN_ENOMEM = -2,       /* out of memory */
	ALIGN_EANGLE = -3,       /* angle is NaN or infinite */
	ALIGN_EDIMS = -4,        /* a dimension is zero or too large */
	ALIGN_EOVERFLOW = -5,    /* a size overflows size_t */
	ALIGN_ENODES = -6,       /* node count is 0 or larger than nx */
	ALIGN_EMISMATCH = -7,    /* objects built for different geometry */
	ALIGN_ESTATE = -8,       /* object not in the state the call needs */
	ALIGN_EIO = -9,          /* the operating system refused I/O */
	ALIGN_EFORMAT = -10,     /* malformed input */
	ALIGN_EUNSUPPORTED = -11,/* valid input using a feature not supported */
	ALIGN_ETRUNCATED = -12,  /* input ends early */
	ALIGN_ECHECKSUM = -13,   /* checksum mismatch */
	ALIGN_EPROTO = -14,      /* protocol violation by a peer */
	ALIGN_ERANGE = -15,      /* a value is out of its range */
	ALIGN_ELIMIT = -16,      /* a configured limit is exceeded */
	ALIGN_ETIMEDOUT = -17,   /* an operation timed out */
	ALIGN_ECONN = -18,       /* a connection failed or was lost */
	ALIGN_EAUTH = -19,       /* authentication failed */
	/* The last (most negative) code: a new code goes above this line,
	 * and ALIGN_ELAST becomes it. */
	ALIGN_ELAST = ALIGN_EAUTH
};

/* Static text for an error code; "unknown error" for codes not listed. */
ALIGN_EXTERN const char *align_strerror(int code);
/* Static name of an error code ("ALIGN_EINVAL"); "ALIGN_E?" if unknown. */
ALIGN_EXTERN const char *align_err_name(int code);

/*
 * Details of a failure, filled by functions that take one (pass NULL when
 * the code is enough).  msg names what was wrong, e.g. "line 3: unknown
 * type 'u9'".  Functions that say so also fill it on success, with code 0
 * and a note of what they changed in what they read (a type converted),
 * or an empty msg.  Owned by the caller; never needs freeing.
 */
typedef struct align_error {
	int code;
	char msg[256];
} align_error;

/* ------------------------------------------------------------------------
 * Viewing sectors and patterns
 *
 * The x-z footprint of the volume is treated as a square torus of side n.
 * Yaw (reduced mod 360, exactly, with remainder()) falls in one of four
 * sectors.  In sectors 0 and 2 the rays' major axis is z: processing-unit
 * slots index x, planes are z, and the pattern is the x-offset per z-plane
 * for the slope tan(yaw).  In sectors 1 and 3 the major axis is x: slots
 * index z, planes are x, and the slope is cot(yaw).  The boundaries 45, 135,
 * 225 and 315 (= -45) belong to the z-major sectors 0 and 2; there both
 * frames hold the same voxels on every slot and the switch between them is
 * a local reorder (align_plan steps of kind ALIGN_STEP_SWITCH).
 *
 *   sector 0: [-45, 45]   major z    slot i holds x-intercept i
 *   sector 1: (45, 135)   major x    slot i holds z-intercept ax+az-i
 *   sector 2: [135, 225]  major z    slot i holds x-intercept ax+az+bx-bz-i
 *   sector 3: (225, 315)  major x    slot i holds z-intercept i+bz-bx
 *
 * (a = floor((N-1)/2), b = floor(N/2) of the axis' extent N; all mod n.)
 * The slot order therefore follows image right through a full turn, and a
 * rotation by 360 degrees returns every voxel to where it started.
 */
enum { ALIGN_MAJOR_Z = 0, ALIGN_MAJOR_X = 1 };

/*
 * Sector of a yaw angle and the exact slope of its rays within that sector:
 * dx/dz (= tan yaw) in sectors 0 and 2, dz/dx (= cot yaw) in 1 and 3.  The
 * slope is in [-1, 1]; it is exactly +1 or -1 at the boundaries and exactly
 * 0 at multiples of 90 degrees, whatever tan() returns.  ALIGN_EANGLE for NaN
 * or infinite yaw.  Either output pointer may be NULL.
 */
ALIGN_EXTERN int align_yaw_sector(double yaw_deg, int *sector, double *slope);

/* ALIGN_MAJOR_Z for sectors 0 and 2, ALIGN_MAJOR_X for 1 and 3. */
ALIGN_EXTERN int align_sector_major(int sector);

/*
 * The discrete line pattern: P[k] = floor((k - c) * slope + 1/2) for
 * k = 0..n-1, with c = (extent - 1) / 2 the centre of the volume along the
 * plane axis (extent <= n: planes past the volume extend the same line).
 * Ties (k - c) * slope = m + 1/2 round up, toward +inf; so at slope 1 the
 * pattern is exactly k - floor(c) and at slope -1 exactly floor(c + 1/2) - k.
 * Consecutive entries differ by 0 or +-1: the line is 8-connected, and in 3-D
 * each y row of a plane shares its plane's offset (26-connected rays whose y
 * is handled inside the slice).  |slope| > 1, NaN, n = 0, extent = 0 or
 * extent > n give ALIGN_EINVAL.
 */
ALIGN_EXTERN int align_pattern(size_t n, size_t extent, double slope,
                               int32_t *P);

/* ------------------------------------------------------------------------
 * Layouts: how a volume is spread over p processing units (PUs)
 */
enum { ALIGN_PART_SLAB = 0, ALIGN_PART_CYCLIC = 1 };

typedef struct align_layout_desc {
	size_t nx, ny, nz;    /* volume dimensions, each >= 1 */
	size_t voxel_bytes;   /* bytes per voxel: 1, 2, 4 or 8 */
	unsigned nodes;       /* PUs on the ring, 1..nx */
	int partition;        /* ALIGN_PART_SLAB or ALIGN_PART_CYCLIC */
	unsigned pad;         /* pad slices each side, 0..3 (align_render_pad) */
} align_layout_desc;

/*
 * Immutable geometry shared by all PUs.  The footprint is padded with empty
 * (zero) voxels to a square torus of side n = max(nx, nz) -- for the cyclic
 * partition rounded up to a multiple of nodes so that every slot's neighbour
 * lives on a ring neighbour.  Slab partition: PU q owns slots
 * [q*n/nodes, (q+1)*n/nodes).  Cyclic: slots i with i mod nodes == q.  Each
 * owned slot is held with `pad` neighbour slots on each side.
 * Errors: ALIGN_EINVAL (NULL, bad partition, voxel_bytes or pad > 3),
 * ALIGN_EDIMS (a zero dimension, or one above 2^30), ALIGN_ENODES (nodes 0
 * or > nx), ALIGN_EOVERFLOW (the padded volume does not fit in size_t),
 * ALIGN_ENOMEM.
 */
typedef struct align_layout align_layout;
ALIGN_EXTERN int align_layout_create(align_layout **out,
                                     const align_layout_desc *desc);
ALIGN_EXTERN void align_layout_destroy(align_layout *layout);
/* The description it was made from. */
ALIGN_EXTERN const align_layout_desc *align_layout_desc_of(const align_layout *l);
/* Side n of the square torus. */
ALIGN_EXTERN size_t align_layout_side(const align_layout *l);
/* Bytes of one cell: a column of ny voxels at one (slot, plane). */
ALIGN_EXTERN size_t align_layout_cell_bytes(const align_layout *l);
/* Number of slots PU q owns (0 if q is out of range). */
ALIGN_EXTERN size_t align_layout_owned(const align_layout *l, unsigned q);
/* The PU that owns slot i (i < n). */
ALIGN_EXTERN unsigned align_layout_owner(const align_layout *l, size_t slot);

/* ------------------------------------------------------------------------
 * Plans: what moves between two viewing angles
 *
 * A plan is a short list of steps.  A SHIFT step gives, for every plane k, a
 * signed slot displacement d[k]: the plane's cells move |d[k]| slots toward
 * higher slot numbers (the right ring neighbour) when d[k] > 0.  In the
 * paper's terms d[k] = -sigma * (P_beta[k] - P_alpha[k]), where sigma = +1 when
 * slots run along the axis (sectors 0, 3) and -1 when they run against it.
 * A SWITCH step changes the major axis at a boundary angle by reordering each
 * slot's planes locally; nothing crosses a link.  A plan between two angles
 * takes the shorter way round and crosses at most two boundaries.
 */
enum { ALIGN_STEP_SHIFT = 0, ALIGN_STEP_SWITCH = 1 };

/*
 * At a boundary angle (45, 135, 225, 315 mod 360) a state may be held in the
 * x-major frame instead of the canonical z-major one: these flags ask for it
 * at the start or the end of a plan.  They are ignored at other angles.
 */
#define ALIGN_FROM_ALT 1u
#define ALIGN_TO_ALT 2u

typedef struct align_plan align_plan;

/*
 * Plan from from_yaw to to_yaw for torus side n and volume extents nx, nz
 * (use align_plan_create_for() to take them from a layout).  The initial
 * state of a freshly loaded volume is the state at yaw 0.  Errors:
 * ALIGN_EANGLE, ALIGN_EINVAL (NULL out, n = 0, extents 0 or > n, unknown
 * flags), ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_plan_create(align_plan **out, size_t n, size_t nx,
                                   size_t nz, double from_yaw, double to_yaw,
                                   unsigned flags);
ALIGN_EXTERN int align_plan_create_for(align_plan **out, const align_layout *l,
                                       double from_yaw, double to_yaw,
                                       unsigned flags);
/* The plan that undoes p: start and end exchanged, steps reversed. */
ALIGN_EXTERN int align_plan_inverse(align_plan **out, const align_plan *p);
ALIGN_EXTERN void align_plan_destroy(align_plan *p);

ALIGN_EXTERN size_t align_plan_side(const align_plan *p);
ALIGN_EXTERN size_t align_plan_steps(const align_plan *p);
/* Kind of step s (ALIGN_STEP_*), or ALIGN_EINVAL if s is out of range
 * (any s >= align_plan_steps(p), SIZE_MAX included); every function taking
 * a step index refuses those the same way. */
ALIGN_EXTERN int align_plan_step_kind(const align_plan *p, size_t s);
/* The n displacements of SHIFT step s; NULL for a SWITCH step or bad s. */
ALIGN_EXTERN const int32_t *align_plan_shifts(const align_plan *p, size_t s);
/* Sector and pattern before the first step / after the last. */
ALIGN_EXTERN int align_plan_start_sector(const align_plan *p);
ALIGN_EXTERN int align_plan_end_sector(const align_plan *p);
ALIGN_EXTERN const int32_t *align_plan_start_pattern(const align_plan *p);
ALIGN_EXTERN const int32_t *align_plan_end_pattern(const align_plan *p);

/*
 * Communication a plan costs, counted as the paper counts it plus what a
 * ring of real machines pays.  All counts add over steps.
 */
typedef struct align_stats {
	uint64_t unit_shifts;  /* sum |d[k]|: planes moved one step */
	uint64_t long_shifts;  /* planes with d[k] != 0 (a long shift each) */
	uint32_t max_shift;    /* largest |d[k]| of any step */
	uint64_t ring_rounds;  /* rounds: per SHIFT step, max |d[k]| */
	uint64_t switches;     /* SWITCH steps (local reorders) */
	uint64_t messages;     /* non-empty messages over all links */
	uint64_t voxels_moved; /* voxels that crossed between PUs */
	uint64_t bytes_moved;  /* bytes that crossed between PUs */
	uint64_t link_bytes;   /* bytes on the busiest link (one direction) */
	uint64_t voxels_local; /* voxels moved inside PUs (shifts, reorders) */
} align_stats;

/* Add b into a (max_shift and link_bytes take the larger). */
ALIGN_EXTERN void align_stats_add(align_stats *a, const align_stats *b);

/*
 * The model's prediction of what executing p on layout l costs; equal, field
 * by field, to what align_dvol_execute() measures.  l may be NULL: then only
 * the first four fields and switches are filled (the layout-free counts).
 */
ALIGN_EXTERN int align_plan_count(const align_plan *p, const align_layout *l,
                                  align_stats *out);

/* ------------------------------------------------------------------------
 * Slabs: the state of one PU
 *
 * A slab holds the PU's owned slots and their pads for every plane, as cells
 * of ny voxels.  It knows nothing about transport: a ring node (alignd or
 * align_dvol) executes a SHIFT step as rounds r = 1..max|d|.  In each round
 * every PU packs one message for each neighbour (the cells of every plane
 * that still moves that way), sends both, receives both, and applies them.
 */
typedef struct align_slab align_slab;

/* Empty slab of PU q in the initial state (yaw 0), all voxels zero. */
ALIGN_EXTERN int align_slab_create(align_slab **out, const align_layout *l,
                                   unsigned q);
ALIGN_EXTERN void align_slab_destroy(align_slab *s);
ALIGN_EXTERN const align_layout *align_slab_layout(const align_slab *s);
ALIGN_EXTERN unsigned align_slab_node(const align_slab *s);

/*
 * Fill the slab from a whole volume (nx*ny*nz voxels of voxel_bytes, x
 * fastest) and reset it to the initial state.  ALIGN_EINVAL for NULL or a
 * wrong size.
 */
ALIGN_EXTERN int align_slab_load(align_slab *s, const void *vol, size_t bytes);
/*
 * Fill the cells of volume slice x (ny*nz voxels, y fastest then z) without
 * holding the whole volume, for every held slot that shows x in the initial
 * state.  Call align_slab_reset() first; slices never given stay zero.
 */
ALIGN_EXTERN int align_slab_reset(align_slab *s);
ALIGN_EXTERN int align_slab_load_slice(align_slab *s, size_t x,
                                       const void *slice, size_t bytes);
/* Part of slice x: its rows z0 .. z0+nz-1 (nz*ny voxels, y fastest), so a
 * slice may come in pieces as a volume is read plane by plane. */
ALIGN_EXTERN int align_slab_load_rows(align_slab *s, size_t x, size_t z0, size_t nz,
                                      const void *rows, size_t bytes);

/* Current sector and pattern (n entries, owned by the slab). */
ALIGN_EXTERN int align_slab_sector(const align_slab *s);
ALIGN_EXTERN const int32_t *align_slab_pattern(const align_slab *s);

/*
 * Slots held (owned first in increasing order, then pads) and their cells.
 * align_slab_cell() returns the cell of slot `slot` at plane k (ny voxels,
 * contiguous in y), or NULL if this PU does not hold that slot or k >= n.
 * The voxel a cell shows is given by align_slab_cell_voxel().
 */
ALIGN_EXTERN size_t align_slab_held(const align_slab *s);
ALIGN_EXTERN size_t align_slab_held_slot(const align_slab *s, size_t h);
ALIGN_EXTERN int align_slab_is_owned(const align_slab *s, size_t slot);
ALIGN_EXTERN const void *align_slab_cell(const align_slab *s, size_t slot,
                                         size_t k);
/* Voxel footprint coordinates (x, z), each < n, shown at (slot, plane k). */
ALIGN_EXTERN int align_slab_cell_voxel(const align_slab *s, size_t slot,
                                       size_t k, size_t *x, size_t *z);

/* Check that the slab is in the plan's start state (ALIGN_ESTATE if not). */
ALIGN_EXTERN int align_slab_check_start(const align_slab *s,
                                        const align_plan *p);
/* Rounds of step st: max |d[k]| for a SHIFT step, 0 for a SWITCH. */
ALIGN_EXTERN unsigned align_plan_step_rounds(const align_plan *p, size_t st);
/*
 * Bytes of the message this PU sends in round r (1-based) of SHIFT step st
 * toward dir (+1: right neighbour q+1, -1: left neighbour q-1).  0 means no
 * message.  With one PU the "neighbour" is the slab itself.
 */
ALIGN_EXTERN size_t align_slab_round_bytes(const align_slab *s,
                                           const align_plan *p, size_t st,
                                           unsigned r, int dir);
/* Pack that message into buf (exactly round_bytes long). */
ALIGN_EXTERN int align_slab_round_pack(const align_slab *s,
                                       const align_plan *p, size_t st,
                                       unsigned r, int dir, void *buf,
                                       size_t len);
/*
 * Apply round r of step st given the messages received from the left
 * neighbour (moving right) and from the right neighbour (moving left); each
 * must be exactly the size the sender's round_bytes gave (ALIGN_EPROTO
 * otherwise, slab unchanged).  Pack both outgoing messages before applying.
 */
ALIGN_EXTERN int align_slab_round_apply(align_slab *s, const align_plan *p,
                                        size_t st, unsigned r,
                                        const void *from_left, size_t left_len,
                                        const void *from_right,
                                        size_t right_len);
/* Finish SHIFT step st (after its last round) or carry out SWITCH step st. */
ALIGN_EXTERN int align_slab_step_end(align_slab *s, const align_plan *p,
                                     size_t st);

/*
 * Slab files, so a restarted node takes its slab back from disk.  Save
 * writes the slab, which must be in the initial state (ALIGN_ESTATE), to
 * path (via path.tmp, synced to disk, and a rename: a crash leaves the old
 * file or the new one) with a header naming the layout and the
 * node and CRC-32s of header and cells; ALIGN_EIO with the system's reason.
 * Restore reads such a file into a slab made for the same layout and node
 * and resets it to the initial state; on any error the slab is unchanged:
 * ALIGN_EIO, ALIGN_EFORMAT (not a slab file, or data past its end),
 * ALIGN_ETRUNCATED, ALIGN_ECHECKSUM, ALIGN_EUNSUPPORTED (another version),
 * ALIGN_EMISMATCH (another layout or node), ALIGN_ENOMEM.  err, if not
 * NULL, names the file and the problem.
 */
ALIGN_EXTERN int align_slab_save(const align_slab *s, const char *path,
                                 align_error *err);
ALIGN_EXTERN int align_slab_restore(align_slab *s, const char *path,
                                    align_error *err);
/*
 * The same file written as the slab fills, for a slab loaded a few planes
 * at a time (align_slab_load_rows with z0 rising): begin opens path.tmp;
 * save_planes writes planes 0 .. planes-1 (a plane k is the rows z = k of
 * every slice the slab holds; planes <= align_layout_side) that are not
 * written yet and starts their writeback (Linux: sync_file_range), so
 * they must not change any more; save_end writes the rest, then the
 * header, syncs and renames the file to path, as align_slab_save does.
 * s must stay, in the initial state, until save_end or save_cancel, which
 * removes path.tmp.  After an error (ALIGN_EIO with the system's reason,
 * ALIGN_ESTATE, ALIGN_EINVAL) the file is gone, path.tmp removed, f freed.
 */
typedef struct align_slab_file align_slab_file;
ALIGN_EXTERN int align_slab_save_begin(align_slab_file **f, const align_slab *s,
                                       const char *path, align_error *err);
ALIGN_EXTERN int align_slab_save_planes(align_slab_file *f, size_t planes,
                                        align_error *err);
ALIGN_EXTERN int align_slab_save_end(align_slab_file *f, align_error *err);
ALIGN_EXTERN void align_slab_save_cancel(align_slab_file *f);

/* ------------------------------------------------------------------------
 * Distributed volumes simulated in one process
 *
 * p slabs joined by an in-memory ring that moves exactly the messages a real
 * ring moves, so everything alignd does can be run and checked in-process.
 */
typedef struct align_dvol align_dvol;

/* Layout l is referenced, not copied: keep it alive while the dvol lives. */
ALIGN_EXTERN int align_dvol_create(align_dvol **out, const align_layout *l);
ALIGN_EXTERN void align_dvol_destroy(align_dvol *d);
/* Load every slab from a whole volume and reset to the initial state. */
ALIGN_EXTERN int align_dvol_load(align_dvol *d, const void *vol, size_t bytes);
ALIGN_EXTERN align_slab *align_dvol_slab(align_dvol *d, unsigned q);
ALIGN_EXTERN const align_slab *align_dvol_slab_c(const align_dvol *d,
                                                 unsigned q);
/*
 * Execute plan p (ALIGN_ESTATE if the volume is not in its start state);
 * st, if not NULL, receives the measured cost.  Afterwards the dvol is at
 * the yaw p ends at (align_dvol_yaw()), so align_dvol_align() goes on from
 * there.  All-or-nothing only up to argument checks: a failure later
 * (ENOMEM) leaves a consistent state.
 */
ALIGN_EXTERN int align_dvol_execute(align_dvol *d, const align_plan *p,
                                    align_stats *st);
/* Align incrementally from the current state to yaw (flags: ALIGN_TO_ALT). */
ALIGN_EXTERN int align_dvol_align(align_dvol *d, double yaw, unsigned flags,
                                  align_stats *st);
/* Current yaw of the volume (where the last plan executed ends, mod 360). */
ALIGN_EXTERN double align_dvol_yaw(const align_dvol *d);

/* ------------------------------------------------------------------------
 * More of the library, one header per concept.
 */
#include "align/volume.h" /* volumes: NRRD, raw, phantoms */
#include "align/frame.h"  /* frames: OpenEXR, sRGB, PPM */
#include "align/tf.h"     /* transfer functions */
#include "align/angles.h" /* angle streams */
#include "align/model.h"  /* the communication model */
#include "align/render.h" /* ray casting, warp, the in-process pipeline */

#ifdef __cplusplus
}
#endif

#endif /* ALIGN_H */
