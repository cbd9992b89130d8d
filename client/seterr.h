/* Filling an align_error in the client's own pieces (frameout, tfjson). */
#ifndef ALIGNCTL_SETERR_H
#define ALIGNCTL_SETERR_H

#include "cli.h"

/* err gets code and the formatted message; returns code. */
int set_err(align_error *err, int code, const char *fmt, ...) CLI_PRINTF(3, 4);

#endif
