/*
 * tests/it_mpi.sh's MPI program: a phantom on the ring of the
 * communicator's ranks, given by the root (distribute) or by every rank
 * from its own slices (register), rendered from several views; the root
 * checks every frame bit for bit against the in-process renderer's on as
 * many nodes (render --local --nodes P).
 * usage: mpi_frames slab|cyclic distribute|register SIZE
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <align_mpi.h>

static const align_view_angles views[] = {{0, 0, 0}, {30, 10, 0}, {100, -20, 15},
                                          {225, 5, 0}, {359, 0, 0}};

static int fail(const char *what, int rc, const align_mpi *m)
{
	fprintf(stderr, "mpi_frames: %s: %s (%s) %s\n", what, align_strerror(rc),
	        align_err_name(rc), m ? align_mpi_error(m) : "");
	return 1;
}

int main(int argc, char **argv)
{
	MPI_Init(&argc, &argv);
	int rank, size, rc, bad = 0;
	MPI_Comm_rank(MPI_COMM_WORLD, &rank);
	MPI_Comm_size(MPI_COMM_WORLD, &size);
	if (argc != 4) {
		MPI_Finalize();
		return 2;
	}
	int part = strcmp(argv[1], "cyclic") == 0 ? ALIGN_PART_CYCLIC : ALIGN_PART_SLAB;
	int reg = strcmp(argv[2], "register") == 0;
	size_t n = (size_t)atoi(argv[3]);
	align_volume *v;
	align_tf *tf;
	align_render_opts o;
	align_render_opts_default(&o);
	o.sampling = ALIGN_SAMPLE_TRILINEAR;
	unsigned pad = (unsigned)align_render_pad(&o);
	if (align_phantom(&v, "chiral", n, NULL) || align_tf_ramp(&tf, 0, 255))
		return 1;
	align_mpi *m;
	if ((rc = align_mpi_create(&m, MPI_COMM_WORLD, size - 1)) != 0)
		return fail("create", rc, NULL);
	/* Renders before a volume, and before settings: ALIGN_ESTATE, saying
	 * why, and the ring stays usable (libalign_mpi(3)). */
	align_frame *early;
	if (align_frame_create(&early, 4, 4))
		return 1;
	if ((rc = align_mpi_render(m, &views[0], early)) != ALIGN_ESTATE ||
	    (rank == size - 1 && !*align_mpi_error(m)))
		return fail("a render before any volume", rc, m);
	if (reg) {
		/* This rank's slices, as a simulation would hold them. */
		align_layout_desc d = {n, n, n, 1, (unsigned)size, part, pad};
		align_layout *l;
		if (align_layout_create(&l, &d))
			return 1;
		size_t count = 0;
		for (size_t x = 0; x < n; x++)
			count += align_layout_owner(l, x) == (unsigned)rank;
		unsigned char *local = malloc(count * n * n + 1), *src = v->data;
		for (size_t x = 0, i = 0; x < n; x++) {
			if (align_layout_owner(l, x) != (unsigned)rank)
				continue;
			for (size_t yz = 0; yz < n * n; yz++)
				local[i + count * yz] = src[x + n * yz];
			i++;
		}
		align_layout_destroy(l);
		rc = align_mpi_register(m, n, n, n, ALIGN_U8, NULL, part, pad, local, count * n * n);
		free(local);
		if (rc)
			return fail("register", rc, m);
	} else if ((rc = align_mpi_distribute(m, rank == size - 1 ? v : NULL, part, pad)) != 0) {
		return fail("distribute", rc, m);
	}
	if ((rc = align_mpi_render(m, &views[0], early)) != ALIGN_ESTATE ||
	    (rank == size - 1 && !*align_mpi_error(m)))
		return fail("a render before settings", rc, m);
	align_frame_destroy(early);
	size_t w = n + 9, h = n + 5;
	if ((rc = align_mpi_settings(m, tf, &o, w, h, 1.25)) != 0)
		return fail("settings", rc, m);
	align_frame *got, *want;
	align_renderer *r;
	if (align_frame_create(&got, w, h) || align_frame_create(&want, w, h) ||
	    align_renderer_create(&r, v, (unsigned)size, part, tf, &o))
		return 1;
	for (size_t k = 0; k < sizeof views / sizeof views[0]; k++) {
		if ((rc = align_mpi_render(m, &views[k], got)) != 0)
			return fail("render", rc, m);
		if (rank != size - 1)
			continue;
		align_renderer_frame(r, &views[k], 1.25, want, NULL);
		if (!align_frame_equal(got, want)) {
			fprintf(stderr, "mpi_frames: view %zu differs from the in-process frame\n", k);
			bad = 1;
		}
	}
	uint64_t b[2];
	align_mpi_bytes(m, b);
	if (rank == size - 1 && !bad)
		printf("ok: %d ranks, %s, %s: %zu frames as --local (root sent %llu+%llu bytes)\n",
		       size, argv[1], argv[2], sizeof views / sizeof views[0],
		       (unsigned long long)b[0], (unsigned long long)b[1]);
	align_mpi_destroy(m);
	align_renderer_destroy(r);
	align_frame_destroy(got);
	align_frame_destroy(want);
	align_tf_destroy(tf);
	align_volume_destroy(v);
	MPI_Finalize();
	return bad;
}
