/* alignctl bench speed: throughput against memcpy, raw TCP and VolPack. */
#include <string.h>
#include "cli.h"

int bench_speed(int argc, char **argv)
{
	(void)argc;
	(void)argv;
	return cli_error("bench speed: not built yet");
}
