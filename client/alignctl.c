/*
 * alignctl: the client of an alignd ring, and the whole pipeline in one
 * process.  One file per command; this one dispatches.
 */
#include <stdlib.h>
#include <string.h>
#include "cli.h"

static const cli_cmd commands[] = {
	{"render", cmd_render, "render frames from a stream of viewing angles"},
	{"phantom", cmd_phantom, "write a test volume (Marschner-Lobb, sphere, seam, ...)"},
	{"bench", cmd_bench, "benchmarks: what accuracy costs in time"},
	{"model", cmd_model, "communication model: the paper's Table 1 and figures"},
	{"submit", cmd_submit, "send a volume to an alignd ring"},
	{"status", cmd_status, "state of every node of a ring"},
	{"client-key", cmd_client_key, "derive the key clients prove from a cluster key"},
	{"align", cmd_align, "align a ring's volume to a stream of angles"},
	{"demo", cmd_demo, "start a local ring, render a full turn over it, stop it"},
	{NULL, NULL, NULL},
};

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl COMMAND [OPTIONS]\n"
	           "       alignctl --help | --version\n\ncommands:\n");
	for (const cli_cmd *c = commands; c->name; c++)
		fprintf(f, "  %-10s %s\n", c->name, c->summary);
	fprintf(f, "\n'alignctl COMMAND --help' describes one command; see alignctl(1).\n");
}

int main(int argc, char **argv)
{
	if (argc >= 2 && strcmp(argv[1], "--version") == 0) {
		printf("alignctl %s (libalign %s)\n", ALIGN_VERSION_STRING, align_version());
		return CLI_OK;
	}
	return cli_dispatch(NULL, "command", commands, usage, argc, argv);
}
