/* Internals of the wire protocol shared by wire.c, wire_msg.c and wire_render.c. */
#ifndef ALIGN_WIRE_INT_H
#define ALIGN_WIRE_INT_H

#include <string.h>
#include "byteorder.h"
#include "internal.h"
#include "wire.h"

/* wire.c: the payload sum (see there), fed in pieces of any size. */
#define SUM_LANES 8
#define SUM_BLOCK (8 * SUM_LANES)
typedef struct align__sum {
	uint64_t h[SUM_LANES];
	uint64_t len;
	unsigned char tail[SUM_BLOCK];
	size_t nt;
} align__sum;
void align__sum_init(align__sum *s);
void align__sum_add(align__sum *s, const void *data, size_t n);
uint64_t align__sum_end(align__sum *s);

#define ALIGN__WIRE_FIXED_MAX ALIGN_WIRE_RENDER_SETTINGS

/* wire_msg.c: the fixed part of m's payload into f (up to FIXED_MAX bytes),
 * and where its bulk (cells, text, records) is. */
int align__wire_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                      const void **bulk, size_t *blen);
/* wire_render.c: the same for RENDER, TILE and FRAME, and their decoding. */
int align__wire_render_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                             const void **bulk, size_t *blen);
int align__wire_render_decode(const align_wire_frame *f, align_msg *m, align_error *err);

#endif
