/*
 * alignctl demo: a ring of alignd processes on 127.0.0.1, a Marschner-Lobb
 * phantom submitted to it, a full turn rendered over the ring (through all
 * four major-axis switches, with pitch and a light), a summary, and the
 * ring stopped again -- whatever happens, signals included.
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include "cli.h"
#include "frameout.h"
#include "localring.h"
#include "proc.h"
#include "ringcmd.h"
#include "stop.h"

static int write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f || fputs(text, f) < 0 || fclose(f))
		return cli_error("%s: %s", path, strerror(errno));
	return 0;
}

static void usage(FILE *f)
{
	fprintf(f, "usage: alignctl demo [--nodes P] [--size N] [--frames F] [--out DIR]\n"
	           "Starts P alignd processes on 127.0.0.1 (1..%d, default 4), submits an N^3\n"
	           "Marschner-Lobb phantom (2..1024, default 128), renders F frames of a full\n"
	           "turn at pitch 20 with a light over the ring (1..100000, default 120) into\n"
	           "DIR/NNNN.exr (default ./demo-frames, made if missing), prints a summary and\n"
	           "stops the ring.\n", LOCALRING_MAX);
}

static const char demo_tf[] =
	"# Marschner-Lobb: a glowing shell around 0.5, transparent below\n"
	"0    0    0    0    0\n"
	"0.38 0.1  0.2  0.9  0\n"
	"0.48 0.2  0.6  1    0.4\n"
	"0.55 1    0.8  0.3  0.95\n"
	"1    1    1    1    1\n";

static int run_demo(localring *ring, unsigned p, size_t n, unsigned frames, const char *outpat,
                    const char *dir)
{
	char path[PATH_MAX], alignd[PATH_MAX], msg[256];
	if (localring_find_alignd(alignd, sizeof alignd))
		return cli_error("demo: no alignd beside alignctl or on PATH (run make first)");
	if (localring_start(ring, alignd, dir, p, "timeout 10\nlog-level info\n"))
		return CLI_FAIL;
	fprintf(stderr, "demo: ring of %u alignd on 127.0.0.1 (%s) in %s\n", p, alignd, dir);
	snprintf(path, sizeof path, "%s/ml.tf", dir);
	if (write_file(path, demo_tf))
		return CLI_FAIL;
	scene s;
	scene_defaults(&s);
	char vol[64];
	snprintf(vol, sizeof vol, "phantom:marschner-lobb:%zu", n);
	const char *set[][2] = {{"volume", vol}, {"tf", path}, {"sampling", "trilinear"},
	                        {"light", "1,1,1"}, {"nodes", "1"}, {"out", outpat}};
	for (size_t i = 0; i < sizeof set / sizeof set[0]; i++)
		if (scene_set(&s, set[i][0], set[i][1], NULL, msg, sizeof msg))
			return cli_error("demo: %s", msg);
	/* A full turn in equal steps, through 45, 135, 225 and 315 whenever
	 * the step divides them. */
	char *angles = malloc((size_t)frames * 32 + 1);
	if (!angles)
		return cli_error("out of memory");
	size_t k = 0;
	for (unsigned i = 0; i < frames; i++)
		k += (size_t)sprintf(angles + k, "%.17g 20\n", 360.0 * i / frames);
	snprintf(s.angles, sizeof s.angles, "%s/angles", dir);
	int rc = write_file(s.angles, angles);
	free(angles);
	if (rc)
		return CLI_FAIL;
	snprintf(path, sizeof path, "%s", ring->file);
	ring_totals *tot = calloc(1, sizeof *tot);
	if (!tot)
		return cli_error("out of memory");
	ring_render rr = {path, NULL, 0, 30, 0, 0, tot};
	fprintf(stderr, "demo: %zu^3 Marschner-Lobb, %u frames of a full turn at pitch 20 -> %s\n",
	        n, frames, outpat);
	rc = render_ring(&s, &rr);
	if (rc == CLI_OK) {
		printf("demo: %lu frames in %.2f s (%.1f frames/s) on a ring of %u nodes\n",
		       tot->frames, tot->seconds, tot->frames / (tot->seconds > 0 ? tot->seconds : 1),
		       p);
		printf("bytes per link over the turn (alignment: cells shifted; tiles: to the entry)\n");
		for (unsigned q = 0; q < p; q++)
			printf("  node %u -> %u right: %12llu alignment %12llu tiles   node %u -> %u left: "
			       "%12llu alignment %12llu tiles\n", q, (q + 1) % p,
			       (unsigned long long)tot->sent[q][0], (unsigned long long)tot->tile[q][0],
			       q, (q + p - 1) % p, (unsigned long long)tot->sent[q][1],
			       (unsigned long long)tot->tile[q][1]);
	}
	free(tot);
	return rc;
}

int cmd_demo(int argc, char **argv)
{
	size_t p = 4, n = 128, frames = 120;
	const char *out = "demo-frames";
	static const struct option lo[] = {
		{"help", no_argument, NULL, 'h'}, {"out", required_argument, NULL, 'o'},
		{"nodes", required_argument, NULL, 'p'}, {"size", required_argument, NULL, 's'},
		{"frames", required_argument, NULL, 'f'}, {NULL, 0, NULL, 0},
	};
	cli_getopt g = CLI_GETOPT(argc, argv, lo, "demo", "demo", usage);
	for (int c; (c = cli_opt_next(&g)) != CLI_OPT_END;) {
		const char *v = g.arg;
		if (c < 0)
			return cli_opt_exit(c);
		if (c == 'o')
			out = v;
		else if (c == 'p' ? cli_parse_size(v, &p) || p < 1 || p > LOCALRING_MAX
		         : c == 's' ? cli_parse_size(v, &n) || n < 2 || n > 1024
		         : cli_parse_size(v, &frames) || frames < 1 || frames > 100000)
		{
			char want[24];
			if (c == 'p')
				snprintf(want, sizeof want, "1..%d", LOCALRING_MAX);
			else
				snprintf(want, sizeof want, "%s", c == 's' ? "2..1024" : "1..100000");
			return cli_usage("demo", "demo: --%s '%s': want a whole number, %s",
			                 lo[g.index].name, v, want);
		}
	}
	if (p > n)
		return cli_usage("demo", "demo: %zu nodes need a volume of at least %zu slices", p, p);
	/* DIR/NNNN.exr, '%' in DIR escaped; checked and DIR made (frameout)
	 * before any node starts. */
	char outpat[PATH_MAX];
	size_t o = 0;
	for (const char *c = out; *c && o + 12 < sizeof outpat; c++) {
		if (*c == '%')
			outpat[o++] = '%';
		outpat[o++] = *c;
	}
	snprintf(outpat + o, sizeof outpat - o, "/%%04d.exr");
	frameout fo;
	align_error err = {0, ""};
	if (frameout_open(&fo, outpat, 0, FRAMEOUT_EXR_DEFAULT, (const float[3]){0, 0, 0}, &err))
		return cli_error("demo: %s", err.msg);
	/* INT, TERM or HUP: the nodes are killed at once (so that nothing
	 * waits on them), the frames received are written, the scratch
	 * directory goes, then the signal ends alignctl (stop.h).  Caught
	 * from before the directory exists: a signal between the two would
	 * leave it behind (it_ring_render's early SIGTERM, now and then). */
	stop_init();
	stop_hook(proc_kill_all);
	stop_graceful(1);
	char dir[512];
	const char *tmp = getenv("TMPDIR");
	snprintf(dir, sizeof dir, "%s/alignctl-demo.XXXXXX", tmp && *tmp ? tmp : "/tmp");
	if (!mkdtemp(dir)) {
		int e = errno;
		stop_exit();
		return cli_error("mkdtemp: %s", strerror(e));
	}
	localring ring;
	memset(&ring, 0, sizeof ring);
	int rc = run_demo(&ring, (unsigned)p, n, (unsigned)frames, outpat, dir);
	localring_stop(&ring);
	if (rc == CLI_OK || stop_signal()) {
		char f[PATH_MAX];
		static const char *const ours[] = {"angles", "ml.tf"};
		for (size_t i = 0; i < 2; i++) {
			snprintf(f, sizeof f, "%s/%s", dir, ours[i]);
			unlink(f);
		}
		localring_remove(&ring);
	} else
		fprintf(stderr, "demo: node logs kept in %s\n", dir);
	stop_exit();
	return rc;
}
