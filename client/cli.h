/* alignctl's shared pieces: the command table and error reporting. */
#ifndef ALIGNCTL_CLI_H
#define ALIGNCTL_CLI_H

#include <stdio.h>
#include "align.h"

#if defined(__GNUC__)
#define CLI_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define CLI_PRINTF(a, b)
#endif

/* Exit codes: 0 done, 1 the work failed, 2 the command line was wrong. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

/* "alignctl: <message>\n" on stderr; returns CLI_FAIL. */
int cli_error(const char *fmt, ...) CLI_PRINTF(1, 2);
/* cli_error("%s", msg), for callbacks that report (frameout_start). */
void cli_report(const char *msg);
/* "alignctl: note: <message>\n" on stderr: something done that the user
 * should know of, not a failure. */
void cli_note(const char *fmt, ...) CLI_PRINTF(1, 2);
/* The same with the library's text for code appended. */
int cli_align_error(int code, const char *what);
/* Usage error: message, then "try 'alignctl CMD --help'"; returns CLI_USAGE. */
int cli_usage(const char *cmd, const char *fmt, ...) CLI_PRINTF(2, 3);
/* Parse a whole decimal number / real into *out; 0 on success. */
int cli_parse_size(const char *s, size_t *out);
int cli_parse_double(const char *s, double *out);

int cmd_model(int argc, char **argv);
/* cmd_model_scale.c: alignctl model scale. */
int cmd_model_scale(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_phantom(int argc, char **argv);
int cmd_bench(int argc, char **argv);
/* cmd_bench_speed.c: alignctl bench speed. */
int bench_speed(int argc, char **argv);
/* cmd_ring.c: talking to an alignd ring. */
int cmd_submit(int argc, char **argv);
int cmd_status(int argc, char **argv);
int cmd_align(int argc, char **argv);
/* cmd_demo.c: a local ring, a phantom, a turn. */
int cmd_demo(int argc, char **argv);
/* cmd_probe.c: malformed conversations, for tests. */
int cmd_probe(int argc, char **argv);

#endif
