/*
 * alignctl render --mpi where alignctl was built without MPI: mpicc (Open
 * MPI's, Debian's libopenmpi-dev) was not found then.  The other render
 * modes do not need it.
 */
#include "cli.h"
#include "ringcmd.h"

int render_mpi(scene *s)
{
	(void)s;
	return cli_error("render --mpi: this alignctl was built without MPI (no mpicc); "
	                 "rebuild it where mpicc is (apt-get install libopenmpi-dev), "
	                 "or use render --local or --ring");
}
