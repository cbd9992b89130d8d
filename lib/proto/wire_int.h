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

/* ------------------------------------------------------------------------
 * Fixed fields.  A payload's (or a record's) fields are listed once, in
 * wire order, as pointers into the message: encoding and decoding walk
 * the same list, so no offset is written twice.  Each field is big-endian
 * and as wide as its C type (int32_t and unsigned travel as 32 bits).
 */
enum { ALIGN__W_U32, ALIGN__W_I32, ALIGN__W_U64, ALIGN__W_F64, ALIGN__W_AUTH };
typedef struct align__field {
	int kind;
	void *p;
} align__field;
#define ALIGN__FIELDS_MAX 128
typedef struct align__fields {
	align__field f[ALIGN__FIELDS_MAX];
	size_t n;
} align__fields;

static inline void align__field_add(align__fields *l, int kind, void *p)
{
	l->f[l->n].kind = kind;
	l->f[l->n++].p = p;
}
/* Field x of l, its width from its type. */
#define FIELD(l, x) align__field_add((l), _Generic((x), uint32_t: ALIGN__W_U32, \
	int32_t: ALIGN__W_I32, uint64_t: ALIGN__W_U64, double: ALIGN__W_F64), &(x))
/* n consecutive fields (an array, from element 0). */
#define FIELDS(l, a, n) do { for (size_t i_ = 0; i_ < (size_t)(n); i_++) FIELD((l), (a)[i_]); } \
	while (0)
/* An ALIGN_AUTH_BYTES block. */
#define FIELD_AUTH(l, a) align__field_add((l), ALIGN__W_AUTH, (a))

/* wire_msg.c: the bytes l's fields take; write them at p, or read them
 * from p (which holds at least that many); both return the byte count. */
size_t align__fields_len(const align__fields *l);
size_t align__fields_put(unsigned char *p, const align__fields *l);
size_t align__fields_get(const unsigned char *p, const align__fields *l);

/* wire_msg.c: the fixed part of m's payload into f (up to FIXED_MAX bytes),
 * and where its bulk (cells, text, records) is. */
int align__wire_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                      const void **bulk, size_t *blen);
/* wire_render.c: the same for RENDER, TILE and FRAME (m as an encoder
 * sees it: unused lights and cut fields are sent as zeros), and their
 * decoding. */
int align__wire_render_fixed(const align_msg *m, unsigned char *f, size_t *flen,
                             const void **bulk, size_t *blen);
int align__wire_render_decode(const align_wire_frame *f, align_msg *m, align_error *err);

#endif
