/*
 * Volume formats alignctl reads beyond what libalign links: bzip2 NRRD
 * data (libbz2) and NIfTI-1/2 files (niftilib), so that a program that
 * only aligns and renders links neither.
 */
#ifndef ALIGNCTL_VOLFMT_H
#define ALIGNCTL_VOLFMT_H

#include "align.h"

/* An align_nrrd_decoder for encoding bzip2 (ctx unused). */
int volfmt_bunzip(void *ctx, const void *in, size_t in_len, uint64_t skip, void *out,
                  size_t out_len, align_error *err);

/* Is path a NIfTI file by its name (.nii, .nii.gz)? */
int volfmt_is_nifti(const char *path);
/*
 * A NIfTI-1 or NIfTI-2 file (.nii, .nii.gz) as align_nrrd_read_opts()
 * reads a NRRD: the datatypes a volume holds as they are, int8 to i16,
 * int32, uint32 and float64 to f32; scl_slope and scl_inter applied (then
 * f32) unless the slope is 0 or 1 with inter 0; the sform (sform_code > 0),
 * else the qform (qform_code > 0), honoured as align_volume_orient() does
 * with flags; neither: the pixdim spacings, origin 0.  Dimensions beyond
 * the third must be 1.  Refused before the voxels are read: more than
 * max_bytes (> 0; 0: no limit) of samples or of volume (ALIGN_ELIMIT), a
 * vox_offset inside the header or not whole, a transform in use (code
 * > 0) with a field NaN or infinite (ALIGN_EFORMAT, naming the field):
 * what niftilib would otherwise mend without a word.  Errors and notes in
 * err as the library gives them.
 */
int volfmt_read_nifti(const char *path, unsigned flags, size_t max_bytes,
                      align_volume **out, align_error *err);
/* v as a NIfTI-1 file (.nii, or .nii.gz deflated), its datatype the
 * volume's, spacings in pixdim and, with the origin, in a qform and an
 * sform (codes 1, scanner): read back, the same volume.  0, or an error
 * with its message in err. */
int volfmt_write_nifti(const align_volume *v, const char *path, align_error *err);

#endif
