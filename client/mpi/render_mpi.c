/*
 * alignctl render --mpi: the ring on the ranks of MPI_COMM_WORLD
 * (libalign_mpi(3)), for batch jobs under mpirun or srun.  Every rank has
 * parsed the same command line and scene file.  Rank 0 -- the one mpirun
 * gives standard input -- reads the volume and spreads it round the ring
 * (the other ranks read no file), reads the angle stream and broadcasts
 * each view, and writes the frames; all ranks end with its exit code.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "align_mpi.h"
#include "cli.h"
#include "frameout.h"
#include "ringcmd.h"
#include "stop.h"

#define ROOT 0

/* Set by the launchers that start MPI processes: Open MPI's mpirun, PMIx
 * (prterun, srun --mpi=pmix), PMI (MPICH's hydra, srun --mpi=pmi2). */
static const char *const launcher_vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK",
                                            "PMI_SIZE", NULL};

static int launched(void)
{
	for (int i = 0; launcher_vars[i]; i++)
		if (getenv(launcher_vars[i]))
			return 1;
	return 0;
}

/* What the root holds: its inputs and outputs. */
typedef struct root {
	align_volume *v;
	align_tf *tf;
	align_frame *f;
	frameout fo;
	FILE *in;
	unsigned long lineno, frame;
	int bad;
} root;

/* The root's inputs, checked before any rank works, and the cut in the
 * volume's voxels (the settings are the root's).  CLI_OK or CLI_FAIL. */
static int root_open(scene *s, root *r)
{
	align_error err = {0, ""};
	size_t w = s->w, h = s->h;
	int e;
	if (!(r->v = scene_load_volume(s)) || !(r->tf = scene_load_tf(s, r->v)) ||
	    scene_cut(s, r->v))
		return CLI_FAIL;
	if (!w && scene_default_size(r->v, &w, &h))
		return CLI_FAIL;
	if ((e = align_frame_create(&r->f, w, h)) != 0)
		return cli_align_error(e, "frame");
	if (frameout_open(&r->fo, s->out, s->half, s->exr_compression, s->background, &err) ||
	    frameout_start(&r->fo, cli_report, &err))
		return cli_error("%s", err.msg);
	r->in = strcmp(s->angles, "-") == 0 ? stdin : fopen(s->angles, "r");
	if (!r->in)
		return cli_error("%s: %s", s->angles, strerror(errno));
	return CLI_OK;
}

/* The root's next view: 1, or 0 at the end of the stream or on a signal.
 * Bad lines are said and skipped. */
static int root_next(const scene *s, root *r, align_view_angles *va)
{
	char line[ALIGN_ANGLE_LINE_MAX + 2];
	size_t got;
	int more;
	while (!stop_signal() && (more = cli_read_line(r->in, line, sizeof line, &got)) != 0) {
		align_error err = {0, ""};
		r->lineno++;
		int k = more < 0 ? ALIGN_ELIMIT : align_angles_parse_buf(line, got, va, &err);
		if (k == ALIGN_ELIMIT)
			snprintf(err.msg, sizeof err.msg, "line longer than %d bytes", ALIGN_ANGLE_LINE_MAX);
		if (k < 0) {
			cli_error("%s:%lu: %s", s->angles, r->lineno, err.msg);
			r->bad = 1;
		} else if (k > 0) {
			return 1;
		}
	}
	if (ferror(r->in) && !stop_signal()) {
		cli_error("%s: read error", s->angles);
		r->bad = 1;
	}
	return 0;
}

/* The frames: the root's views broadcast one by one, each rendered by
 * all.  CLI_OK or CLI_FAIL, on the root. */
static int stream(const scene *s, align_mpi *m, int rank, root *r)
{
	int tty = rank == ROOT && isatty(2) && !s->stats, rc = CLI_OK;
	for (;;) {
		/* [0]: 1 for a view, 0 for the end; then yaw, pitch, roll. */
		double cmd[4] = {0, 0, 0, 0};
		align_view_angles va;
		if (rank == ROOT && rc == CLI_OK && root_next(s, r, &va))
			cmd[0] = 1, cmd[1] = va.yaw, cmd[2] = va.pitch, cmd[3] = va.roll;
		MPI_Bcast(cmd, 4, MPI_DOUBLE, ROOT, MPI_COMM_WORLD);
		if (cmd[0] == 0)
			break;
		va = (align_view_angles){cmd[1], cmd[2], cmd[3]};
		double t0 = MPI_Wtime();
		int e = align_mpi_render(m, &va, rank == ROOT ? r->f : NULL);
		if (rank != ROOT)
			continue;
		align_error err = {0, ""};
		if (e) {
			/* Every rank had the same code: the ring is left as alignd
			 * leaves it, and the stream stops as --ring's does. */
			cli_error("%s:%lu: frame %lu: %s (%s)", s->angles, r->lineno, r->frame,
			          align_mpi_error(m)[0] ? align_mpi_error(m) : align_strerror(e),
			          align_err_name(e));
			rc = CLI_FAIL;
		} else if (frameout_write(&r->fo, r->f, r->frame, &err) != 0) {
			rc = CLI_FAIL; /* said by cli_report */
		} else {
			if (s->stats) {
				align_frame_stats st;
				align_mpi_stats(m, &st);
				scene_print_stats(stderr, r->frame, &va, NULL, &st, MPI_Wtime() - t0);
			} else if (tty) {
				fprintf(stderr, "\rframe %lu", r->frame);
			}
			r->frame++;
		}
	}
	if (tty && r->frame)
		fputc('\n', stderr);
	return rc;
}

/* --stats: what each rank sent on its links for the frames (since
 * before[]), every message counted. */
static void print_bytes(const align_mpi *m, int rank, int size, const uint64_t before[2])
{
	uint64_t mine[2], *all = rank == ROOT ? calloc(2 * (size_t)size, sizeof *all) : NULL;
	align_mpi_bytes(m, mine);
	mine[0] -= before[0];
	mine[1] -= before[1];
	MPI_Gather(mine, 2, MPI_UINT64_T, all, 2, MPI_UINT64_T, ROOT, MPI_COMM_WORLD);
	for (int q = 0; all && q < size; q++)
		fprintf(stderr, "rank %d: sent %llu bytes right, %llu left for the frames\n", q,
		        (unsigned long long)all[2 * q], (unsigned long long)all[2 * q + 1]);
	free(all);
}

static int run(scene *s, int rank, int size)
{
	root r = {.fo = {.q = NULL}};
	align_mpi *m = NULL;
	int rc = CLI_OK, e;
	int pad = align_render_pad(&s->opts);
	/* The same on every rank: all parsed the same options. */
	if (s->nodes != 1 && s->nodes != (unsigned)size)
		rc = rank == ROOT ? cli_usage("render", "render --mpi: --nodes %u, but %d ranks: "
		                              "the ranks are the nodes", s->nodes, size) : CLI_USAGE;
	else if (pad < 0)
		rc = rank == ROOT ? cli_align_error(pad, "render options") : CLI_FAIL;
	if (rc)
		return rc;
	if (rank == ROOT)
		rc = root_open(s, &r);
	MPI_Bcast(&rc, 1, MPI_INT, ROOT, MPI_COMM_WORLD);
	if (rc)
		goto out;
	const char *step = "MPI ring";
	if ((e = align_mpi_create(&m, MPI_COMM_WORLD, ROOT)) != 0 ||
	    (step = "distributing the volume",
	     e = align_mpi_distribute(m, r.v, s->partition, (unsigned)pad)) != 0 ||
	    (step = "render settings",
	     e = align_mpi_settings(m, r.tf, &s->opts, r.f ? r.f->w : 0, r.f ? r.f->h : 0,
	                            s->zoom)) != 0) {
		if (rank == ROOT)
			cli_error("render --mpi: %s: %s (%s)", step,
			          m && align_mpi_error(m)[0] ? align_mpi_error(m) : align_strerror(e),
			          align_err_name(e));
		rc = CLI_FAIL;
		goto out;
	}
	/* The ring holds the volume now. */
	align_volume_destroy(r.v);
	r.v = NULL;
	uint64_t before[2];
	align_mpi_bytes(m, before);
	stop_graceful(1);
	rc = stream(s, m, rank, &r);
	if (s->stats)
		print_bytes(m, rank, size, before);
out:
	if (rank == ROOT) {
		align_error err = {0, ""};
		/* The frames still being written: a late failure fails the run. */
		if (frameout_close(&r.fo, &err) != 0)
			rc = CLI_FAIL; /* said by cli_report */
		if (rc == CLI_OK && r.bad)
			rc = CLI_FAIL;
		if (r.in && r.in != stdin)
			fclose(r.in);
	}
	align_mpi_destroy(m);
	MPI_Bcast(&rc, 1, MPI_INT, ROOT, MPI_COMM_WORLD);
	align_frame_destroy(r.f);
	align_tf_destroy(r.tf);
	align_volume_destroy(r.v);
	return rc;
}

int render_mpi(scene *s)
{
	if (!launched())
		return cli_usage("render", "render --mpi: not started by an MPI launcher (none of "
		                 "OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK is set): run "
		                 "'mpirun -np P alignctl render --mpi ...' or srun");
	/* Only this thread calls MPI; the frame writer and libalign's render
	 * threads never do. */
	int provided, rank, size;
	if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
		return cli_error("render --mpi: MPI_Init_thread failed");
	MPI_Comm_rank(MPI_COMM_WORLD, &rank);
	MPI_Comm_size(MPI_COMM_WORLD, &size);
	int rc = provided < MPI_THREAD_FUNNELED
	         ? cli_error("render --mpi: the MPI library gives thread level %d, "
	                     "MPI_THREAD_FUNNELED is needed", provided)
	         : run(s, rank, size);
	MPI_Finalize();
	return rc;
}
