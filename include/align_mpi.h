/*
 * libalign_mpi -- the ring of alignd nodes inside an MPI program: the same
 * node core (submit, align, render, the ring lock) over MPI point-to-point
 * messages between ranks r-1 and r+1 of a communicator the caller passes
 * in, so that ranks that already hold a volume render it where it lies.
 * Frames are bit-identical to `alignctl render --local --nodes P` with the
 * same settings, P the communicator's size.  man libalign_mpi(3).
 *
 * Every function is collective over the communicator: all ranks call it,
 * in the same order, and all get the same return code (the root's
 * outcome).  Arguments marked "root" are read on the root rank only.  The
 * library never prints, never exits and never calls MPI_Abort; it uses
 * tags 0x414c and 0x414d on a duplicate of the communicator.
 *
 * Link with $(pkg-config --cflags --libs libalign_mpi), built with mpicc.
 */
#ifndef ALIGN_MPI_H
#define ALIGN_MPI_H

#include <mpi.h>
#include <align.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct align_mpi align_mpi;

/* A ring over comm (duplicated; comm may be freed after), whose entry --
 * where volumes come in and frames come out -- is rank root.  Errors:
 * ALIGN_EINVAL (root out of range), ALIGN_ENOMEM, ALIGN_ECONN (MPI). */
ALIGN_EXTERN int align_mpi_create(align_mpi **out, MPI_Comm comm, int root);
/* Collective; NULL does nothing (on every rank). */
ALIGN_EXTERN void align_mpi_destroy(align_mpi *m);

/*
 * The root's volume v (root) is spread over the ranks, slice by slice
 * round the ring, as alignd's submit: partition ALIGN_PART_SLAB or
 * ALIGN_PART_CYCLIC, pad slices per side (align_render_pad() of the
 * options to render with).  Only u8, u16, i16 and f32 volumes.
 */
ALIGN_EXTERN int align_mpi_distribute(align_mpi *m, const align_volume *v, int partition,
                                      unsigned pad);

/*
 * Each rank registers the x-slices it owns in the layout of (nx, ny, nz,
 * type, partition, pad) over the communicator's size -- those slots s <
 * nx with align_layout_owner(l, s) == rank, in increasing x -- from its own
 * array local: count x ny x nz voxels of type, x fastest (count = those
 * slices).  Nothing goes through the root: each rank copies its slices
 * into its slab and exchanges only its pad slices with the ranks that hold
 * them.  spacing may be NULL (1, 1, 1).  ALIGN_EINVAL for a wrong
 * local_bytes (count * ny * nz * voxel size).
 */
ALIGN_EXTERN int align_mpi_register(align_mpi *m, size_t nx, size_t ny, size_t nz, int type,
                                    const double spacing[3], int partition, unsigned pad,
                                    const void *local, size_t local_bytes);

/* Render settings for the frames that follow (root): transfer function,
 * options, frame size w x h (0 x 0: the volume's default) and zoom. */
ALIGN_EXTERN int align_mpi_settings(align_mpi *m, const align_tf *tf,
                                    const align_render_opts *o, size_t w, size_t h,
                                    double zoom);
/*
 * Align to the view, render every rank's rays and gather the frame on the
 * root: f (root) must be the settings' size.  ALIGN_ESTATE without a
 * volume or settings; ring failures as alignd's (ALIGN_ETIMEDOUT, ...).
 */
ALIGN_EXTERN int align_mpi_render(align_mpi *m, const align_view_angles *view, align_frame *f);

/* What the last align_mpi_render() cost, as align_renderer_frame() says
 * it: shifts and samples summed over the ranks, align and render times of
 * the slowest rank.  On the root; zeros elsewhere and after a failure. */
ALIGN_EXTERN void align_mpi_stats(const align_mpi *m, align_frame_stats *st);

/* What the last failure was, naming the rank ("node 2: ..."), on the root;
 * "" if nothing failed. */
ALIGN_EXTERN const char *align_mpi_error(const align_mpi *m);
/* Ring bytes this rank sent since creation: [0] right, [1] left. */
ALIGN_EXTERN void align_mpi_bytes(const align_mpi *m, uint64_t bytes[2]);

#ifdef __cplusplus
}
#endif

#endif /* ALIGN_MPI_H */
