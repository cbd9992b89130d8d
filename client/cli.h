/* alignctl's shared pieces: the command table and error reporting. */
#ifndef ALIGNCTL_CLI_H
#define ALIGNCTL_CLI_H

#include <getopt.h>
#include <stdio.h>
#include "align.h"
#include "inputs.h"

#if defined(__GNUC__)
#define CLI_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define CLI_PRINTF(a, b)
#endif

/* Exit codes: 0 done, 1 the work failed, 2 the command line was wrong. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

/* cli.c: what messages begin with ("alignctl"; the test rig's own name). */
extern const char *cli_program;
/* "alignctl: <message>\n" on stderr; returns CLI_FAIL. */
int cli_error(const char *fmt, ...) CLI_PRINTF(1, 2);
/* cli_error("%s", msg), for callbacks that report (frameout_start). */
void cli_report(const char *msg);
/* "alignctl: note: <message>\n" on stderr: something done that the user
 * should know of, not a failure. */
void cli_note(const char *fmt, ...) CLI_PRINTF(1, 2);
/* The same with the library's text for code appended. */
int cli_align_error(int code, const char *what);
/* Too many nodes (ALIGN_ENODES) for a volume nx voxels wide: the limit,
 * and that it is the volume's x size; returns CLI_FAIL. */
int cli_nodes_error(const char *what, size_t nodes, size_t nx, const char *volume);
/* Usage error: message, then "try 'alignctl CMD --help'" (CMD NULL:
 * 'alignctl --help'); returns CLI_USAGE. */
int cli_usage(const char *cmd, const char *fmt, ...) CLI_PRINTF(2, 3);
/* opts.c: every command's options go through getopt_long, by one of
 * these scans: argv[0] is the command's name, opts ends with a {NULL}
 * entry, -h is --help (val 'h'). */
typedef struct cli_getopt {
	int argc;
	char **argv;
	const struct option *opts;
	const char *cmd;           /* for "try 'alignctl CMD --help'" */
	const char *what;          /* what messages begin with: "model scale" (or NULL) */
	void (*usage)(FILE *);     /* --help prints it on stdout (NULL: 'h' is returned) */
	const char *arg;           /* the value of the option just returned */
	int index;                 /* its entry in opts (-1: -h) */
	int started;               /* 0 before the first call */
} cli_getopt;
#define CLI_GETOPT(argc, argv, opts, cmd, what, usage) \
	{argc, argv, opts, cmd, what, usage, NULL, -1, 0}
enum { CLI_OPT_END = -1, CLI_OPT_BAD = -2, CLI_OPT_HELP = -3 };
/* The next option's val (its value in g->arg, its entry g->index: a
 * unique abbreviation is taken, as GNU programs do), CLI_OPT_END after the
 * last, CLI_OPT_HELP after --help printed g->usage, or CLI_OPT_BAD after a
 * usage error naming an unknown option, a missing value or an argument
 * that is no option was printed. */
int cli_opt_next(cli_getopt *g);
/* The exit code of a scan that ended early (CLI_OPT_HELP or _BAD). */
static inline int cli_opt_exit(int c)
{
	return c == CLI_OPT_HELP ? CLI_OK : CLI_USAGE;
}
/* Append more (up to its {NULL}) to t's n entries, cap entries in all
 * with the {NULL} kept at the end; the new count. */
size_t cli_opt_add(struct option *t, size_t n, size_t cap, const struct option *more);
/* A command of subcommands: argv[1] names one of cmds (up to a {NULL}),
 * run on argv + 1.  None: usage on stderr, CLI_USAGE; --help: on stdout,
 * CLI_OK; an unknown name: "CMD: unknown KIND 'NAME'", CLI_USAGE. */
typedef struct cli_cmd {
	const char *name;
	int (*run)(int argc, char **argv);
	const char *summary;
} cli_cmd;
int cli_dispatch(const char *cmd, const char *kind, const cli_cmd *cmds, void (*usage)(FILE *),
                 int argc, char **argv);

/* input.c: reading what users give without trusting it.  Every number
 * in an option's value or a scene file is read by one of these, which
 * take the whole text or nothing: "10x12junk", " 5", "0x10" and "1e999"
 * are refused. */
/* A whole decimal number (digits only, no sign, fits size_t); 0 or -1. */
int cli_parse_size(const char *s, size_t *out);
/* A finite decimal real, nothing before or after it; 0 or -1. */
int cli_parse_double(const char *s, double *out);
/* Up to max such reals separated by commas or blanks ("1,2,3", "1 2 3",
 * "1, 2, 3"): their count (0 for a blank value), or -1 when one is not a
 * number, a comma has none after it, or there are more than max. */
int cli_parse_reals(const char *s, double *out, int max);
/* "WxH" (or "WXH"): two whole numbers as cli_parse_size reads them. */
int cli_parse_wxh(const char *s, size_t *w, size_t *h);
/* Bytes (K, M, G) and host:port are read as alignd reads them:
 * align__parse_bytes and align__parse_hostport (lib/proto/inputs.h). */
/* "NX,NY,NZ,TYPE[,big]" (commas or blanks between): each dimension a whole
 * number 1..2^30, TYPE under 16 characters, nothing after; 0, or -1 with
 * why the text is wrong. */
int cli_parse_raw(const char *s, size_t dims[3], char type[16], int *big, char *why,
                  size_t len);
/* NULL for a regular file (or none at all), else what path is ("a FIFO"):
 * input files must not be FIFOs or devices, which block or never end. */
const char *cli_not_regular(const char *path);
/* One line of f into buf, its LF included, then a NUL (NULs inside are
 * kept, and *len counts them): 1, 0 at the end, or -1 when the line did
 * not fit in cap bytes, in which case the rest of it was read and dropped
 * so that memory stays bounded. */
int cli_read_line(FILE *f, char *buf, size_t cap, size_t *len);

int cmd_model(int argc, char **argv);
/* cmd_model_scale.c: alignctl model scale. */
int cmd_model_scale(int argc, char **argv);
int cmd_render(int argc, char **argv);
int cmd_phantom(int argc, char **argv);
int cmd_bench(int argc, char **argv);
/* bench_speed.c: alignctl bench speed. */
int bench_speed(int argc, char **argv);
/* cmd_ring.c: talking to an alignd ring. */
int cmd_submit(int argc, char **argv);
int cmd_status(int argc, char **argv);
int cmd_align(int argc, char **argv);
/* cmd_demo.c: a local ring, a phantom, a turn. */
int cmd_demo(int argc, char **argv);
/* cmd_key.c: alignctl client-key. */
int cmd_client_key(int argc, char **argv);

#endif
