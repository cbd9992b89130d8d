/*
 * libalign angle streams: one view per line, "yaw [pitch [roll]]".  Part
 * of <align.h>; include that, not this file.
 */
#ifndef ALIGN_ANGLES_H
#define ALIGN_ANGLES_H

#include <stddef.h>

/* ------------------------------------------------------------------------
 * Angle streams
 *
 * One frame per line: "yaw [pitch [roll]]" in degrees, separated by blanks,
 * a missing pitch or roll being 0; '#' starts a comment; blank and comment
 * lines are skipped.  Yaw and roll may be any finite number (the core
 * reduces yaw mod 360); pitch must lie within [-90, 90].
 */
typedef struct align_view_angles {
	double yaw, pitch, roll;
} align_view_angles;

/*
 * Parse one NUL-terminated line of an angle stream (leading and trailing
 * blanks, a trailing LF or CRLF, and a "# ..." comment after the numbers
 * are accepted).  Returns 1 and fills *out for a frame line; 0 for a blank
 * or comment line (out untouched); or a negative code with err naming the
 * problem and its column, *out untouched:
 *   ALIGN_EFORMAT  not a decimal number, junk after a number, more than 3
 *                  numbers
 *   ALIGN_EANGLE   a number is NaN or infinite (or overflows a double)
 *   ALIGN_ERANGE   |pitch| > 90
 *   ALIGN_EINVAL   line or out NULL
 *   ALIGN_ENOMEM   no memory for the C locale object
 * Numbers are read as in the C locale whatever the program's locale.
 */
ALIGN_EXTERN int align_angles_parse_line(const char *line,
                                         align_view_angles *out,
                                         align_error *err);
/* The longest angle line a reader need keep, its LF excluded. */
#define ALIGN_ANGLE_LINE_MAX 4096
/*
 * The same for the len bytes at line, as a reader got them (a trailing LF
 * included or not; no NUL needed after them): a NUL byte among them
 * (ALIGN_EFORMAT, naming its column) or more than ALIGN_ANGLE_LINE_MAX of
 * them before the LF (ALIGN_ELIMIT) is an error, never a shorter line.
 */
ALIGN_EXTERN int align_angles_parse_buf(const char *line, size_t len,
                                        align_view_angles *out,
                                        align_error *err);

#endif
