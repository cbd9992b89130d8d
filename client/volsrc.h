/*
 * Volumes for alignctl's ring commands, one x-slice at a time: raw files
 * (mapped, never read whole) and built-in phantoms computed per voxel.
 */
#ifndef ALIGNCTL_VOLSRC_H
#define ALIGNCTL_VOLSRC_H

#include <stddef.h>

/* Voxel types, as the wire's SUBMIT_BEGIN vtype. */
enum { VT_U8 = 1, VT_U16 = 2, VT_I16 = 3, VT_F32 = 4, VT_U32 = 5 };

typedef struct volsrc {
	size_t nx, ny, nz, vb;
	int vtype;
	int phantom;        /* 0: raw file */
	const unsigned char *map;
	size_t map_len;
} volsrc;

/* Parse the shared options at argv[*i] (--volume, --raw, --phantom,
 * --size); 1 if one was taken (and *i advanced), 0 if not ours, -1 on a
 * bad value (message printed). */
int volsrc_option(int argc, char **argv, int *i, const char **volume, const char **raw,
                  const char **phantom, size_t *size);
/* Open what the options name; 0 or -1 (message printed). */
int volsrc_open(volsrc *v, const char *volume, const char *raw, const char *phantom,
                size_t size);
void volsrc_close(volsrc *v);
/* Slice x: ny*nz voxels, y fastest then z, into out (ny*nz*vb bytes). */
void volsrc_slice(const volsrc *v, size_t x, unsigned char *out);
const char *volsrc_type_name(int vtype);

#endif
