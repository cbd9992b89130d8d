/* Reporting to the user (cli.h): errors, notes and usage errors on stderr. */
#include <stdarg.h>
#include "cli.h"

const char *cli_program = "alignctl";

/* "alignctl: " what message, a line on stderr. */
static void say(const char *what, const char *fmt, va_list ap) CLI_PRINTF(2, 0);
static void say(const char *what, const char *fmt, va_list ap)
{
	fprintf(stderr, "%s: %s", cli_program, what);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
}

int cli_error(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	say("", fmt, ap);
	va_end(ap);
	return CLI_FAIL;
}

void cli_report(const char *msg)
{
	cli_error("%s", msg);
}

void cli_note(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	say("note: ", fmt, ap);
	va_end(ap);
}

int cli_align_error(int code, const char *what)
{
	return cli_error("%s: %s", what, align_strerror(code));
}

int cli_nodes_error(const char *what, size_t nodes, size_t nx, const char *volume)
{
	return cli_error("%s: --nodes %zu: want 1..%zu, the x size of %s (each node holds at "
	                 "least one x-slice)", what, nodes, nx, volume);
}

int cli_usage(const char *cmd, const char *fmt, ...)
{
	va_list ap;
	fprintf(stderr, "%s: ", cli_program);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fprintf(stderr, "\ntry '%s %s%s--help'\n", cli_program, cmd ? cmd : "", cmd ? " " : "");
	return CLI_USAGE;
}
