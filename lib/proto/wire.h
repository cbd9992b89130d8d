/*
 * The wire protocol: the messages alignd nodes and their clients exchange,
 * and how they authenticate.  Internal: built into libalign_proto.a for
 * alignd, alignctl and the tests, never installed and no part of
 * libalign's ABI, so a protocol change is not a library change.  (Its
 * functions keep ALIGN_EXTERN; in a static archive linked into programs
 * that exports nothing.)
 *
 * Every message is a 20-byte header and a payload, all integers big-endian:
 *
 *   offset  size  field
 *   0       4     magic    ALIGN_WIRE_MAGIC ("ALN1")
 *   4       1     version  ALIGN_WIRE_VERSION
 *   5       1     type     ALIGN_MSG_*
 *   6       2     flags    ALIGN_WIRE_F_*
 *   8       4     id       request id: chosen by the requester, echoed in
 *                          the reply; the operation's sequence on the ring
 *   12      4     length   payload bytes that follow on the wire
 *   16      4     check    CRC-32 (zlib) of the header with this field
 *                          zero, then of the payload's 64-bit sum
 *                          (big-endian) as sent: see align_wire_seal
 *
 * With ALIGN_WIRE_F_DEFLATE the payload on the wire is a 4-byte length of
 * the real payload followed by a zlib stream of it.  Encoders compress only
 * payloads of at least `zmin` bytes and keep the result only when it is
 * smaller, so incompressible cells go as they are.  No payload, before or
 * after inflating, may exceed the receiver's limit (at most ALIGN_WIRE_MAX).
 *
 * The decoder is a pure function of the bytes fed to it: no I/O, no global
 * state, no allocation beyond one message.  It never crashes on garbage, and
 * every malformed stream gets one precise code: ALIGN_EPROTO (bad magic),
 * ALIGN_EUNSUPPORTED (other version, unknown flag), ALIGN_ELIMIT (length
 * above the limit), ALIGN_ECHECKSUM (check field), ALIGN_EFORMAT (a zlib stream that
 * does not inflate to its stated length), ALIGN_ETRUNCATED (the stream ends
 * inside a message).  After an error the decoder refuses further input: a
 * byte stream cannot be resynchronised, so the peer is dropped.
 */
#ifndef ALIGN_WIRE_H
#define ALIGN_WIRE_H

#include <stddef.h>
#include <stdint.h>
#include "align.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ALIGN_WIRE_MAGIC 0x414c4e31u /* "ALN1" */
#define ALIGN_WIRE_VERSION 7
#define ALIGN_WIRE_HEADER 20
/* Hard limit on any payload: no configuration can raise it. */
#define ALIGN_WIRE_MAX ((size_t)1 << 30)
/* Payloads from this size on are worth a deflate attempt by default. */
#define ALIGN_WIRE_ZMIN 4096
#define ALIGN_WIRE_F_DEFLATE 0x0001u
#define ALIGN_WIRE_TEXT_MAX 255 /* ERROR text, without the NUL */
#define ALIGN_WIRE_NAME_MAX 63  /* HELLO name, without the NUL */

/*
 * Message types.  C: client to entry node, R: between ring neighbours,
 * E: entry node to client.  Types 32..47 are reserved for rendering.
 */
enum {
	ALIGN_MSG_HELLO = 1,        /* C R E: who is speaking */
	ALIGN_MSG_BYE = 2,          /* C E: orderly goodbye, no payload */
	ALIGN_MSG_ERROR = 3,        /* R E: code, failing node, text */
	ALIGN_MSG_SUBMIT_BEGIN = 4, /* C R: geometry of the volume to come */
	ALIGN_MSG_SLICE = 5,        /* C R: rows z.. of an x-slice, ny voxels each */
	ALIGN_MSG_SUBMIT_END = 6,   /* C R: all slices sent (or abandoned) */
	ALIGN_MSG_ALIGN = 7,        /* C R: align the volume to a yaw */
	ALIGN_MSG_ROUND = 8,        /* R: one round's cells toward a neighbour */
	ALIGN_MSG_STATUS = 9,       /* C R: ask every node for its state */
	ALIGN_MSG_REPORT = 10,      /* R E: per-node records: the reply to
	                               SUBMIT_END, ALIGN and STATUS */
	ALIGN_MSG_LOCK = 11,        /* R: the ring's operation lock (node 0) */
	ALIGN_MSG_AUTH = 12,        /* C R E: challenge or response, before all */
	ALIGN_MSG_PING = 13,        /* R: heartbeat on an idle link, no payload */
	ALIGN_MSG_RENDER = 32,      /* C R: render settings, or a view to render */
	ALIGN_MSG_TILE = 33,        /* R: a node's columns of the base image */
	ALIGN_MSG_FRAME = 34        /* E: a composited frame, the reply to a view */
};

/* Name of a message type ("ALIGN"), "?" if unknown. */
ALIGN_EXTERN const char *align_msg_name(unsigned type);
/* SUBMIT_BEGIN's voxel types are the library's (ALIGN_U8 .. ALIGN_F32)
 * and u32, which rings align but do not render. */
#define ALIGN_WIRE_U32 5u
/* "u8" .. "f32", "u32"; NULL for any other code. */
ALIGN_EXTERN const char *align_wire_vtype_name(unsigned vtype);

/* HELLO roles. */
enum { ALIGN_ROLE_CLIENT = 0, ALIGN_ROLE_NODE = 1 };
/* ALIGN flags (ALIGN_TO_ALT from align.h may also be set). */
#define ALIGN_WIRE_WANT_CRC 0x100u /* records carry a CRC of owned cells */
/* SUBMIT_END flags: between nodes, drop the volume being received, or
 * switch to it (every node has it complete and saved), or save it now
 * (every slice has been sent); one at most. */
#define ALIGN_WIRE_ABORT 1u
#define ALIGN_WIRE_COMMIT 2u
#define ALIGN_WIRE_PREPARE 4u
/* LOCK operations. */
enum { ALIGN_LOCK_ACQUIRE = 1, ALIGN_LOCK_GRANT = 2, ALIGN_LOCK_RELEASE = 3 };
/* REPORT operations: what the report answers. */
enum { ALIGN_OP_SUBMIT = 1, ALIGN_OP_ALIGN = 2, ALIGN_OP_STATUS = 3,
       ALIGN_OP_RENDER = 4 /* accepts RENDER settings; no records */ };
/* RENDER operations. */
enum {
	ALIGN_RENDER_SETUP = 1, /* C: settings for the views that follow */
	ALIGN_RENDER_VIEW = 2,  /* C: one view; answered by FRAME or ERROR */
	ALIGN_RENDER_RING = 3   /* R: a view with the settings, round the ring */
};
/* AUTH operations and sizes: a nonce, or a MAC (crypto_auth) of one. */
enum { ALIGN_AUTH_CHALLENGE = 1, ALIGN_AUTH_RESPONSE = 2 };
#define ALIGN_AUTH_BYTES 32
/* "No node" in node fields. */
#define ALIGN_WIRE_NONE 0xffffffffu

/* One node's line of a REPORT; 144 bytes on the wire. */
#define ALIGN_WIRE_RECORD 144
#define ALIGN_NODE_VOLUME 1u /* holds a complete volume */
#define ALIGN_NODE_BUSY 2u   /* an operation is running */
#define ALIGN_NODE_CYCLIC 4u /* cyclic partition: owned slots owned_first + k nodes */
typedef struct align_node_report {
	uint32_t index, nodes, flags;
	int32_t code;           /* this node's result for the operation */
	int32_t sector;
	uint32_t crc;           /* CRC-32 of owned cells (when asked) */
	double yaw;
	uint64_t uptime_ms;
	uint32_t nx, ny, nz;
	uint32_t owned_first;   /* first owned slot */
	uint32_t owned;         /* slots owned */
	uint32_t held;          /* slots held, pads included */
	uint64_t sent[2];       /* cell bytes sent since start: [0] right, [1] left */
	uint64_t op_sent[2];    /* the same for the last operation */
	uint64_t op_rounds;     /* rounds of the last operation */
	uint64_t op_messages;   /* non-empty ROUND messages it sent */
	uint64_t wire[2];       /* wire bytes sent on the links, framing included */
	uint64_t volume;        /* id of the volume held (or saved), 0: none */
	int32_t store;          /* 0, or why the saved volume cannot be used:
	                           ALIGN_EIO (missing), ALIGN_ECHECKSUM (corrupt),
	                           ALIGN_ETRUNCATED, ALIGN_EMISMATCH (another
	                           volume or layout), ALIGN_EFORMAT,
	                           ALIGN_EUNSUPPORTED (no regular file) */
} align_node_report;

/*
 * What rendering one view cost one node; ALIGN_WIRE_RREC bytes on the wire,
 * in TILE (the node's own) and FRAME (every node's) messages.
 */
#define ALIGN_WIRE_RREC 104
typedef struct align_render_report {
	uint32_t index;         /* the node */
	uint32_t flags;         /* ALIGN_STAGE_ALIGN: its plan moved cells;
	                           ALIGN_STAGE_RENDER: it cast rays */
	uint64_t rounds, messages; /* of the alignment: rounds, ROUNDs sent */
	uint64_t sent[2];       /* cell bytes sent for the alignment: right, left */
	uint64_t tile[2];       /* TILE wire bytes on the links from this node:
	                           right, left (filled by the entry) */
	uint64_t rays, samples, skipped, terminated;
	uint64_t align_us, render_us; /* plan start to aligned; ray casting */
} align_render_report;

/* One transfer-function point on the wire: value (double), r g b a (floats). */
#define ALIGN_WIRE_TF_POINT 24
/* RENDER: the fixed payload of a view alone, and of a view with settings. */
#define ALIGN_WIRE_RENDER_VIEW 44
#define ALIGN_WIRE_RENDER_SETTINGS 620

/*
 * How a FRAME's pixels travel: in the precision the client's output needs,
 * computed at the entry by the code the client would run on the float
 * frame, so the file is the same byte for byte.
 */
enum {
	ALIGN_WIRE_PX_FLOAT = 0, /* RGBA floats, premultiplied: 16 bytes a pixel */
	ALIGN_WIRE_PX_HALF = 1,  /* RGBA halves (big-endian bits), premultiplied: 8 */
	ALIGN_WIRE_PX_SRGB8A = 2, /* align_frame_srgb8 with 4 channels (PNG): 4 */
	ALIGN_WIRE_PX_SRGB8 = 3  /* align_frame_srgb8 with 3, over the background (PPM): 3 */
};
#define ALIGN_WIRE_PX_MAX ALIGN_WIRE_PX_SRGB8

/* A message, decoded.  Pointers point into the frame it came from. */
typedef struct align_msg {
	unsigned type;
	uint32_t id;
	size_t wire_len;        /* bytes it took on the wire (set by decode) */
	union {
		struct { uint32_t role, index, nodes, ring; char name[ALIGN_WIRE_NAME_MAX + 1]; } hello;
		struct {
			int32_t code;
			uint32_t node, origin;
			uint64_t volume; /* the volume node holds after failing, 0: none */
			char text[ALIGN_WIRE_TEXT_MAX + 1];
		} error;
		struct {
			uint32_t nx, ny, nz, voxel_bytes, vtype, partition, pad, origin;
			double spacing[3];
			uint64_t volume; /* the volume's id: 0 from a client */
		} submit;
		/* rows z .. z + len/(ny*voxel bytes) - 1 of x-slice x, y fastest */
		struct { uint32_t x; const void *data; size_t len; uint32_t z; } slice;
		struct { uint32_t slices, flags, origin; } end;
		/* volume: the id the ring must hold, 0 from a client */
		struct { double yaw; uint32_t flags, origin; uint64_t volume; } align;
		struct { uint32_t step, round; int32_t dir; const void *data; size_t len; } round;
		struct { uint32_t flags, origin; } status;
		struct {
			uint32_t op, origin, count;
			int32_t code;
			const unsigned char *records; /* count * ALIGN_WIRE_RECORD */
		} report;
		struct { uint32_t op, origin; } lock;
		struct { uint32_t op; unsigned char data[ALIGN_AUTH_BYTES]; } auth;
		struct {
			uint32_t op, origin, flags;  /* ALIGN_RENDER_*, flags 0 */
			uint64_t volume;             /* as for ALIGN */
			align_view_angles view;
			/* Settings (SETUP and RING only): */
			uint32_t w, h;               /* 0 x 0: the volume's default */
			double zoom;
			align_render_opts opts;
			uint32_t points;             /* transfer-function points */
			const unsigned char *tf;     /* points * ALIGN_WIRE_TF_POINT */
			uint32_t pixels;             /* ALIGN_WIRE_PX_* the client wants */
			double background[3];        /* ALIGN_WIRE_PX_SRGB8's, in [0, 1];
			                                zero for the others */
		} render;
		struct {
			uint32_t origin, node, nu, nv, nruns;
			size_t ncols;                /* set by decode */
			/* a record, nruns runs (first column, count: u32 each), then
			 * each column's nv RGBA floats */
			const unsigned char *bulk;
			size_t len;
		} tile;
		struct {
			uint32_t w, h, stages, count; /* ALIGN_STAGE_* that ran */
			uint64_t warp_us;
			uint32_t pixels;             /* ALIGN_WIRE_PX_* */
			/* count records, then w*h pixels, row by row */
			const unsigned char *bulk;
			size_t len;
		} frame;
	} u;
} align_msg;

/*
 * Encode m as one whole message (header and payload) into a new buffer that
 * the caller frees with free().  Payloads of at least zmin bytes are
 * deflated when that makes them smaller; zmin = 0 never compresses.
 * Errors: ALIGN_EINVAL (NULL, unknown type, a string too long, a report
 * whose records are missing), ALIGN_ELIMIT (payload above ALIGN_WIRE_MAX),
 * ALIGN_ENOMEM.
 */
ALIGN_EXTERN int align_msg_encode(const align_msg *m, size_t zmin,
                                  unsigned char **out, size_t *len);

/*
 * For senders that write a ROUND's or SLICE's bulk in place: m encoded
 * into a new buffer (len bytes, freed with free()) with the bulk left for
 * the caller to write at *bulk (m's bulk pointer is not read, its length
 * is); then align_wire_seal.  Never deflated.  Errors as align_msg_encode,
 * and ALIGN_EINVAL for other types.
 */
ALIGN_EXTERN int align_msg_encode_open(const align_msg *m, unsigned char **out,
                                       size_t *len, unsigned char **bulk);
/*
 * Write the check field of a whole message (header and payload, len bytes):
 * CRC-32 of the header with the field zero and of the payload's sum, eight
 * lanes h = (h ^ w) * 0x9e3779b97f4a7c15, h ^= h >> 29 over its 8-byte
 * little-endian words (the last zero-padded to 64 bytes), folded with the
 * length (man alignd-protocol(7) has the details).
 */
ALIGN_EXTERN void align_wire_seal(unsigned char *msg, size_t len);

/* One message as the decoder delivers it. */
typedef struct align_wire_frame {
	unsigned type, flags;
	uint32_t id;
	const unsigned char *payload; /* inflated; valid until the next feed */
	size_t len;
	size_t wire_len;              /* bytes it took on the wire */
} align_wire_frame;

/*
 * Parse a frame's payload as its type says, checking its length exactly and
 * every field's range.  Errors (err, when not NULL, names the field):
 * ALIGN_EUNSUPPORTED (unknown or reserved type), ALIGN_EFORMAT (wrong
 * length, a bad field).
 */
ALIGN_EXTERN int align_msg_decode(const align_wire_frame *f, align_msg *m,
                                  align_error *err);

/* Records of REPORT messages: put writes exactly ALIGN_WIRE_RECORD bytes. */
ALIGN_EXTERN void align_wire_record_put(unsigned char *p, const align_node_report *r);
ALIGN_EXTERN void align_wire_record_get(const unsigned char *p, align_node_report *r);

/* Render records: put writes exactly ALIGN_WIRE_RREC bytes. */
ALIGN_EXTERN void align_wire_rrecord_put(unsigned char *p, const align_render_report *r);
ALIGN_EXTERN void align_wire_rrecord_get(const unsigned char *p, align_render_report *r);
/* n floats as big-endian IEEE 754 bit patterns (4 bytes each), and back:
 * exact, NaN payloads included. */
ALIGN_EXTERN void align_wire_floats_put(unsigned char *p, const float *v, size_t n);
ALIGN_EXTERN void align_wire_floats_get(const unsigned char *p, float *v, size_t n);

/* The points of tf into p (align_tf_points(tf) * ALIGN_WIRE_TF_POINT
 * bytes), and a transfer function from a decoded RENDER's points, the same
 * bit for bit (errors as align_tf_from_points()). */
ALIGN_EXTERN void align_wire_tf_put(unsigned char *p, const align_tf *tf);
ALIGN_EXTERN int align_wire_tf_get(const align_msg *m, align_tf **out, align_error *err);

/*
 * FRAME pixels.  align_wire_px_bytes: the bytes of a pixel in format px
 * (0 for none).  put: f's pixels into p (f->w * f->h pixels of that many
 * bytes), as the format says, over background (ALIGN_WIRE_PX_SRGB8 only;
 * NULL is black); ALIGN_ERANGE when f does not fit the format (halves: a
 * value beyond 65504; any: one not finite), err saying why, and then the
 * sender sends floats, for the client's writer to refuse as it would.
 * get: a decoded FRAME's float or half pixels into f, which must be w x h
 * (ALIGN_EINVAL otherwise, or for 8-bit pixels: those are bytes to write
 * as they are, at align_wire_frame_px()).
 */
ALIGN_EXTERN size_t align_wire_px_bytes(unsigned px);
ALIGN_EXTERN int align_wire_px_put(unsigned char *p, const align_frame *f, unsigned px,
                                   const float background[3], align_error *err);
ALIGN_EXTERN int align_wire_px_get(const align_msg *m, align_frame *f);
ALIGN_EXTERN const unsigned char *align_wire_frame_px(const align_msg *m);

/*
 * TILE bulk: *len gets the bytes of a tile of nruns runs and ncols columns
 * of nv rays (ALIGN_EOVERFLOW if above ALIGN_WIRE_MAX); pack writes the
 * record, the runs (as align_base_runs() gives them) and the columns
 * (ncols * nv * 4 floats, as align_render_tile() fills them).
 */
ALIGN_EXTERN int align_wire_tile_size(size_t nruns, size_t ncols, size_t nv, size_t *len);
ALIGN_EXTERN void align_wire_tile_pack(unsigned char *bulk, const align_render_report *r,
                                       const uint32_t *runs, size_t nruns,
                                       const float *cols, size_t ncols, size_t nv);
/*
 * Copy a decoded TILE's columns into b and its record into r (may be NULL).
 * With want (want_nruns runs, e.g. align_base_runs() of the sender) the
 * tile must hold exactly those columns.  ALIGN_EINVAL, ALIGN_EMISMATCH (nu
 * or nv not b's), ALIGN_EPROTO (other columns than wanted).
 */
ALIGN_EXTERN int align_wire_tile_unpack(const align_msg *m, const uint32_t *want,
                                        size_t want_nruns, align_render_report *r,
                                        align_base *b);

/*
 * Authentication (libsodium): both ends of a connection prove that they know
 * the cluster key.  Each sends a CHALLENGE with a fresh random nonce; the
 * connecting side answers the other's nonce first, and the accepting side
 * answers only once that answer checked out, so it never computes a MAC for
 * a stranger.  A RESPONSE is crypto_auth (HMAC-SHA-512-256) under the key
 * of a label naming the responder's side, the challenger's nonce and the
 * responder's own, so a response cannot be reflected or replayed.
 *
 * Keys have roles.  The cluster key, which only nodes hold, is a file of 16
 * to 4096 bytes of any content, hashed into 32 bytes.  From it each role's
 * key is derived (libsodium's crypto_kdf, one way): ring links prove the
 * node key, the client port the client key, so a client that holds its key
 * cannot speak the ring protocol.  A client key file holds only the client
 * key ("alignd client key 1", then 64 hex digits).
 *
 * align_auth_key_load reads either kind (role ALIGN_KEY_CLUSTER or
 * ALIGN_KEY_CLIENT) and refuses one owned by another user than the
 * caller's or root, or that anyone else may read or write: group or other
 * mode bits, or on Linux a POSIX ACL entry for a group, for others or for
 * another user (an entry letting the caller's own user read is how systemd
 * passes credentials): ALIGN_EIO (cannot read), ALIGN_EAUTH (owner, mode,
 * ACL), ALIGN_EFORMAT (size, a damaged client key, or not a regular file:
 * a FIFO is refused, not waited on).  align_auth_key_for gives the key of
 * role (NODE or CLIENT) that responses are made and checked with: derived
 * from a cluster key, or the client key itself; ALIGN_EAUTH asking a
 * client key for the node's.  align_auth_key_save_client writes the client
 * key of a cluster key to a new file of mode 600 (ALIGN_EIO with the
 * reason, e.g. it exists).
 * align_auth_check is constant-time: 0 or ALIGN_EAUTH.
 */
enum { ALIGN_KEY_CLUSTER = 0, ALIGN_KEY_NODE = 1, ALIGN_KEY_CLIENT = 2 };
typedef struct align_auth_key { unsigned char k[32]; unsigned role; } align_auth_key;
ALIGN_EXTERN int align_auth_key_load(align_auth_key *key, const char *path,
                                     align_error *err);
ALIGN_EXTERN int align_auth_key_for(align_auth_key *out, const align_auth_key *key,
                                    unsigned role, align_error *err);
ALIGN_EXTERN int align_auth_key_save_client(const align_auth_key *cluster,
                                            const char *path, align_error *err);
/* A fresh random nonce: 0, or ALIGN_EIO when libsodium has no randomness. */
ALIGN_EXTERN int align_auth_nonce(unsigned char nonce[ALIGN_AUTH_BYTES]);
/* acceptor: 1 when the responder accepted the connection, 0 if it dialled. */
ALIGN_EXTERN void align_auth_response(const align_auth_key *key, int acceptor,
                                      const unsigned char challenge[ALIGN_AUTH_BYTES],
                                      const unsigned char own[ALIGN_AUTH_BYTES],
                                      unsigned char mac[ALIGN_AUTH_BYTES]);
ALIGN_EXTERN int align_auth_check(const align_auth_key *key, int acceptor,
                                  const unsigned char challenge[ALIGN_AUTH_BYTES],
                                  const unsigned char own[ALIGN_AUTH_BYTES],
                                  const unsigned char mac[ALIGN_AUTH_BYTES]);

/*
 * Incremental decoder.  max_payload (1..ALIGN_WIRE_MAX) is the largest
 * payload it accepts.  Errors: ALIGN_EINVAL, ALIGN_ENOMEM.
 */
typedef struct align_wire_decoder align_wire_decoder;
ALIGN_EXTERN int align_wire_decoder_create(align_wire_decoder **out,
                                           size_t max_payload);
ALIGN_EXTERN void align_wire_decoder_destroy(align_wire_decoder *d);

/*
 * Feed up to len bytes.  Bytes are consumed up to the end of the first
 * message they complete; *used says how many.  Returns 1 and fills *f when
 * a message is complete, 0 when every byte was consumed and more are
 * needed, or a negative code (see above) for a malformed stream -- sticky:
 * every later call returns it again.  Call again with the rest of the bytes
 * after handling a message.
 */
ALIGN_EXTERN int align_wire_feed(align_wire_decoder *d, const void *data,
                                 size_t len, size_t *used, align_wire_frame *f);

/*
 * Receiving straight into the decoder, without align_wire_feed's copy:
 * inside a payload with at least min bytes to come, align_wire_space
 * returns where the next *n of them go (all of them, unless that is more
 * than 4 MiB, or than twice what came, ahead of the bytes in), else NULL.
 * After writing k <= *n bytes there, align_wire_wrote(d, k, f) returns as
 * align_wire_feed would.
 */
ALIGN_EXTERN void *align_wire_space(align_wire_decoder *d, size_t min, size_t *n);
ALIGN_EXTERN int align_wire_wrote(align_wire_decoder *d, size_t n, align_wire_frame *f);
/*
 * Right after a message was returned: its payload buffer (f->payload, not
 * deflated), now the caller's to free(); NULL when it cannot be had.  The
 * decoder allocates a new one for the next message.
 */
ALIGN_EXTERN void *align_wire_take(align_wire_decoder *d);

/* At end of stream: 0 if it ended between messages, ALIGN_ETRUNCATED if
 * inside one, or the sticky error. */
ALIGN_EXTERN int align_wire_finish(const align_wire_decoder *d);
/* What was wrong with the stream ("bad magic 0x12345678"), "" if nothing. */
ALIGN_EXTERN const char *align_wire_error(const align_wire_decoder *d);

#ifdef __cplusplus
}
#endif

#endif /* ALIGN_WIRE_H */
