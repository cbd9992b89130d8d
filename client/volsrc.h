/*
 * Volumes for alignctl's ring commands, in pieces of x-slices: NRRD files
 * (streamed when they can be; bzip2 too) and the library's phantoms
 * (align/volume.h), NIfTI files (volfmt.h), raw files (streamed, never
 * read whole), and the "ramp" used to check alignment bit for bit.
 */
#ifndef ALIGNCTL_VOLSRC_H
#define ALIGNCTL_VOLSRC_H

#include <getopt.h>
#include <stddef.h>
#include "align.h"

/* Voxel types, as the wire's SUBMIT_BEGIN vtype: the library's types, and
 * u32, which can be aligned but not rendered. */
enum { VT_U8 = ALIGN_U8, VT_U16 = ALIGN_U16, VT_I16 = ALIGN_I16, VT_F32 = ALIGN_F32,
       VT_U32 = 5 };

typedef struct volsrc {
	size_t nx, ny, nz, vb;
	int vtype;
	int ramp;                 /* u32 voxel index + 1: every voxel distinct */
	int fd;                   /* a raw file, read a window at a time; -1: none */
	align_nrrd_stream *nrrd;  /* a NRRD file streamed plane by plane */
	const char *name;         /* the file, for messages */
	const align_volume *vol;  /* a volume in memory (NIfTI, phantom, a NRRD
	                             file that does not stream) */
	align_volume *own;        /* vol, when it is ours to free */
	double spacing[3];        /* the volume's own (1 for raw and phantoms) */
} volsrc;

/* The shared options (--volume, --raw, --phantom, --size,
 * --ignore-orientation: ALIGN_IGNORE_ORIENTATION into *flags,
 * --max-volume), getopt_long's, their vals from VOLSRC_OPT up. */
#define VOLSRC_OPT 512
extern const struct option volsrc_options[];
/* Take option c (cli_opt_next's) of value v: 1 if it was one of these, 0
 * if not, -1 on a bad value (usage error printed). */
int volsrc_option(int c, const char *v, const char **volume, const char **raw,
                  const char **phantom, size_t *size, unsigned *flags);
/* What to say when the options name no volume: every form --volume and
 * --phantom take (a usage error: check before volsrc_open). */
extern const char volsrc_missing[];
/* Open what the options name: --phantom KIND (any of align_phantom_kinds(),
 * or ramp) of --size N (default 64); --volume FILE with --raw
 * NX,NY,NZ,TYPE; --volume FILE.nrrd, FILE.nii[.gz] or phantom:KIND:N
 * (read with flags, as volsrc_read()).  Raw files and the NRRD files
 * align_nrrd_stream_open() takes are streamed: volsrc_pieces() reads
 * them once, a window at a time, and they need not fit --max-volume.  0
 * or -1 (message printed). */
int volsrc_open(volsrc *v, const char *volume, const char *raw, const char *phantom,
                size_t size, unsigned flags);
/* The most bytes a volume read into memory may take (--max-volume,
 * default VOLSRC_MAX_VOLUME): refused before anything is allocated. */
#define VOLSRC_MAX_VOLUME ((size_t)1 << 30)
void volsrc_set_limit(size_t max_bytes);
/* 0 if nx*ny*nz voxels of vb bytes fit the limit; else -1 after printing
 * why, naming what. */
int volsrc_check_size(const char *what, size_t nx, size_t ny, size_t nz, size_t vb);
/* 0 if the square torus a volume nx*ny*nz of vb-byte voxels is stored as
 * on nodes PUs of partition (its side at least max(nx, nz), align.h) fits
 * the limit too; else -1 after printing why, naming what. */
int volsrc_check_torus(const char *what, size_t nx, size_t ny, size_t nz, size_t vb,
                       unsigned nodes, int partition);
/* A source over a volume the caller keeps alive. */
void volsrc_borrow(volsrc *v, const align_volume *vol);
void volsrc_close(volsrc *v);
/* The volume in pieces of slices: windows of z-planes of at most window
 * bytes (one plane at least), and of each window every x's rows in turn,
 * x ascending, each piece at most piece bytes (one row at least): fn(ctx,
 * x, z0, rows, data, bytes) gets rows z0 .. z0+rows-1 of slice x, ny
 * voxels each, y fastest.  A streamed source is read once: call it once.
 * 0; fn's nonzero return, which stops it; or -1 after printing why a read
 * failed. */
typedef int volsrc_piece_fn(void *ctx, size_t x, size_t z0, size_t rows, const void *data,
                            size_t bytes);
int volsrc_pieces(volsrc *v, size_t window, size_t piece, volsrc_piece_fn *fn, void *ctx);
/* What volsrc_pieces() holds at most for a window of window bytes. */
#define VOLSRC_WINDOW ((size_t)16 << 20)
#define VOLSRC_PIECE ((size_t)1 << 20)
const char *volsrc_type_name(int vtype);
/* A NRRD file, a NIfTI file (.nii, .nii.gz) or "phantom:KIND:N" into
 * memory, files read with flags (ALIGN_IGNORE_ORIENTATION); NULL after
 * printing why.  What the reader converted or dropped is printed as a
 * note.  The one loader of all of them for every command. */
align_volume *volsrc_read(const char *spec, unsigned flags);

#endif
