/*
 * Where frames go (--out), for render --local, render --ring and demo
 * alike: files named by a pattern with one %d, in the format the pattern's
 * extension names -- .exr (linear, premultiplied), .png (8-bit sRGB,
 * straight alpha), .ppm (8-bit sRGB over the background) -- or "-", the
 * PPM stream on standard output.  Independent of the rest of alignctl, so
 * that its unit test links it alone.
 */
#ifndef ALIGNCTL_FRAMEOUT_H
#define ALIGNCTL_FRAMEOUT_H

#include <stddef.h>
#include "align.h"

enum { FRAMEOUT_STREAM, FRAMEOUT_EXR, FRAMEOUT_PNG, FRAMEOUT_PPM };

/*
 * The format of an --out value: FRAMEOUT_STREAM for "-", else that of the
 * pattern's extension (any case).  -1 for a pattern without exactly one
 * %d (%%, %0Nd allowed) or with another extension, msg saying what is
 * accepted.
 */
int frameout_kind(const char *out, char *msg, size_t len);

/* The pattern for frame i into buf; -1 if the pattern is bad or buf short. */
int frameout_path(const char *pattern, unsigned long i, char *buf, size_t len);

/* EXR compression names (ALIGN_EXR_* in order) and the default: RLE,
 * nearly as cheap to write as none and half the bytes of a float frame
 * (the empty space around a volume is runs); zip on request. */
extern const char *const frameout_compressions[];
#define FRAMEOUT_EXR_DEFAULT ALIGN_EXR_RLE
/* ALIGN_EXR_* for a name, or -1. */
int frameout_compression(const char *name);

typedef struct frameout_q frameout_q;

typedef struct frameout {
	char out[1100];       /* "-" or the pattern */
	int kind;
	int half;             /* EXR: half floats */
	int compression;      /* EXR: ALIGN_EXR_* */
	float background[3];  /* linear, behind the 8-bit outputs */
	char dir[1100];       /* the directory the last frame went to, made */
	frameout_q *q;        /* the writer thread's, or NULL: write at once */
	void (*report)(const char *msg); /* says a failure at once, or NULL */
} frameout;

/*
 * Check out and create the directories of frame 0's path (mkdir -p), so
 * that a path that cannot be written fails before any work.  0, or a
 * negative ALIGN_E* code with err saying why.  compression is an
 * ALIGN_EXR_* (only EXR files read it).
 */
int frameout_open(frameout *o, const char *out, int half, int compression,
                  const float background[3], align_error *err);

/*
 * From now on frames are written by a thread of their own, in order, while
 * the caller renders the next: frameout_write() copies the frame into one
 * of two buffers (waiting while both are full) and returns.  report (may
 * be NULL) is called with the message of a frame that failed as soon as it
 * failed, in whichever thread wrote it, once.  0, or ALIGN_ENOMEM (then
 * frames go on being written at once).
 */
int frameout_start(frameout *o, void (*report)(const char *msg), align_error *err);

/*
 * Frame f as number i: to the stream, or to its file (its directories made
 * first when they differ from the last frame's), written beside it and
 * renamed over it once complete, so a reader never sees part of a frame.
 * 0, or a negative ALIGN_E* code with err ("frame I: ...") naming the file
 * and the problem: with a writer thread, that of an earlier frame that
 * failed (no frame after a failed one is written).
 */
int frameout_write(frameout *o, const align_frame *f, unsigned long i,
                   align_error *err);
/*
 * The same, saying the frame's quality (a string that outlives the
 * writing, e.g. "preview" or "full"; NULL: none): EXR files carry it as
 * the string attribute alignQuality.
 */
int frameout_write_q(frameout *o, const align_frame *f, unsigned long i,
                     const char *quality, align_error *err);

/*
 * The same for a frame whose 8-bit pixels are already encoded as the
 * output wants them (a ring entry did it, with the same code): w * h
 * pixels of frameout_channels() bytes, align_frame_srgb8() with 4 channels
 * for PNG, with 3 over the background for PPM files and the stream.
 * ALIGN_EINVAL for EXR files, which need float frames.
 */
int frameout_write8(frameout *o, const unsigned char *px, size_t w, size_t h, unsigned long i,
                    align_error *err);
/* The bytes of an 8-bit pixel for o's output: 4 (PNG), 3 (PPM), 0 (EXR). */
int frameout_channels(const frameout *o);

/*
 * Wait until every frame handed over is written and stop the writer
 * thread, if any.  0, or the first failure as frameout_write() reports it
 * when frameout_write() has not returned it already.  o may be opened
 * again afterwards.
 */
int frameout_close(frameout *o, align_error *err);

#endif
