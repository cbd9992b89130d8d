/*
 * ParaView's transfer-function and colour-map presets (JSON, as its
 * "Export" writes them) read into our piecewise-linear transfer functions.
 * Independent of the rest of alignctl, so that its unit test links it alone.
 *
 * The file is one preset object or an array of them (the first is used).
 * Keys read:
 *   "RGBPoints"  [x, r, g, b, ...]: the colour function, required;
 *   "Points"     [x, opacity, midpoint, sharpness, ...]: the opacity
 *                function; without it, opacity ramps from 0 to 1 over the
 *                RGBPoints' range (ParaView's default for a new map);
 *   "ColorSpace" anything but "RGB" is interpolated in RGB all the same,
 *                with a note saying so;
 *   "Name"       in notes and errors.
 * Other keys ("NanColor", "Creator", ...) are ignored.  Values are taken as
 * they are (ParaView's "use preset range"): nothing is rescaled to the
 * volume's range.  Colour and opacity points are merged: the result has a
 * point wherever either function has one, with both functions' values
 * there, so between points it is both functions exactly.  Opacity means
 * what ParaView's means with ScalarOpacityUnitDistance 1 (our
 * --opacity-unit 1).
 *
 * Between two opacity points, midpoint 0.5 and sharpness 0 is linear.
 * Other values follow vtkPiecewiseFunction: sharpness below 0.01 is linear
 * through (y1 + y2) / 2 at the midpoint (one more point, exact); above 0.99
 * a step at the midpoint (exact); in between, its Hermite curve sampled at
 * 64 points either side of the midpoint, within 0.003 of the curve
 * (relative to y2 - y1).  Midpoints are clamped to [0.00001, 0.99999] as
 * VTK does.
 */
#ifndef ALIGNCTL_TFJSON_H
#define ALIGNCTL_TFJSON_H

#include <stddef.h>
#include "align.h"

/* 1 if path is to be read as JSON: its name ends in .json, or its first
 * byte that is not a blank is '[' or '{'.  0 otherwise (also when it
 * cannot be read: the text reader then says why). */
int tfjson_is_json(const char *path);

/*
 * The first preset of the JSON file at path as a new transfer function
 * (*out).  note (len bytes) gets "" or what the caller should tell the user
 * (a colour space interpolated in RGB, the other presets skipped).  0, or
 * a negative ALIGN_E* code with err naming the file and the problem --
 * "FILE:LINE:COLUMN: ..." for JSON that does not parse.
 */
int tfjson_read(const char *path, align_tf **out, char *note, size_t len,
                align_error *err);

#endif
