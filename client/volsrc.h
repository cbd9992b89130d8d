/*
 * Volumes for alignctl's ring commands, one x-slice at a time: NRRD files
 * (bzip2 too) and the library's phantoms (align/volume.h), NIfTI files
 * (volfmt.h), raw files (mapped, never read whole), and the "ramp" used to
 * check alignment bit for bit.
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
	const unsigned char *map; /* a mapped raw file */
	size_t map_len;
	const align_volume *vol;  /* a volume in memory (NRRD, phantom) */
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
/* Open what the options name: --phantom KIND (any of align_phantom_kinds(),
 * or ramp) of --size N (default 64); --volume FILE with --raw
 * NX,NY,NZ,TYPE; --volume FILE.nrrd, FILE.nii[.gz] or phantom:KIND:N
 * (read with flags, as volsrc_read()).  0 or -1 (message printed). */
int volsrc_open(volsrc *v, const char *volume, const char *raw, const char *phantom,
                size_t size, unsigned flags);
/* The most bytes a volume read into memory may take (--max-volume,
 * default VOLSRC_MAX_VOLUME): refused before anything is allocated. */
#define VOLSRC_MAX_VOLUME ((size_t)1 << 30)
void volsrc_set_limit(size_t max_bytes);
/* 0 if nx*ny*nz voxels of vb bytes fit the limit; else -1 after printing
 * why, naming what. */
int volsrc_check_size(const char *what, size_t nx, size_t ny, size_t nz, size_t vb);
/* A source over a volume the caller keeps alive. */
void volsrc_borrow(volsrc *v, const align_volume *vol);
void volsrc_close(volsrc *v);
/* Slice x: ny*nz voxels, y fastest then z, into out (ny*nz*vb bytes). */
void volsrc_slice(const volsrc *v, size_t x, unsigned char *out);
const char *volsrc_type_name(int vtype);
/* A NRRD file, a NIfTI file (.nii, .nii.gz) or "phantom:KIND:N" into
 * memory, files read with flags (ALIGN_IGNORE_ORIENTATION); NULL after
 * printing why.  What the reader converted or dropped is printed as a
 * note.  The one loader of all of them for every command. */
align_volume *volsrc_read(const char *spec, unsigned flags);

#endif
