#include "cli/processes.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>

#ifdef TRUNKFES_HAVE_MPI
#include <mpi.h>
#endif

// MPI is called by its PMPI_ names (the standard's profiling interface, which every MPI defines):
// IPOPT's sequential MUMPS, linked for bench, defines stand-ins for MPI_Init, MPI_Comm_rank and
// MPI_Finalize that would otherwise be bound instead of OpenMPI's.

#include <trunkfes/model/error.hpp>

namespace trunkfes::cli {
namespace {

ProcessGroup g_group;
#ifdef TRUNKFES_HAVE_MPI
bool g_mpi = false;  // MPI was started (and is to be finalized)
#endif

int launched_size() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* s = std::getenv(v)) return std::atoi(s);
  return 0;
}

}  // namespace

ProcessGroup start_processes(int& argc, char**& argv) {
  const int launched = launched_size();
#ifdef TRUNKFES_HAVE_MPI
  if (launched > 0) {
    PMPI_Init(&argc, &argv);
    g_mpi = true;
    PMPI_Comm_rank(MPI_COMM_WORLD, &g_group.rank);
    PMPI_Comm_size(MPI_COMM_WORLD, &g_group.size);
  }
#else
  (void)argc;
  (void)argv;
  if (launched > 1)
    throw InputError("launched by mpirun as " + std::to_string(launched) +
                     " processes, but this trunkfes was built without MPI (configure with -DTRUNKFES_MPI=ON)");
#endif
  return g_group;
}

void finish_processes() {
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi) PMPI_Finalize();
  g_mpi = false;
#endif
}

const ProcessGroup& processes() { return g_group; }

PostureShare posture_share() {
  PostureShare share;
  share.index = g_group.rank;
  share.count = g_group.size;
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi && g_group.size > 1)
    share.merge = [](std::vector<std::uint8_t>& verdicts, std::vector<long>& counts) {
      // In pieces: MPI counts are ints.
      constexpr std::size_t kPiece = 1 << 30;
      for (std::size_t at = 0; at < verdicts.size(); at += kPiece)
        PMPI_Allreduce(MPI_IN_PLACE, verdicts.data() + at, static_cast<int>(std::min(kPiece, verdicts.size() - at)),
                       MPI_UNSIGNED_CHAR, MPI_MAX, MPI_COMM_WORLD);
      PMPI_Allreduce(MPI_IN_PLACE, counts.data(), static_cast<int>(counts.size()), MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    };
#endif
  return share;
}

bool agree_with_rank0(bool ok) {
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi && g_group.size > 1) {
    int flag = ok ? 1 : 0;
    PMPI_Bcast(&flag, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return flag == 1;
  }
#endif
  return ok;
}

void abort_group_on_error(int status) {
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi && g_group.size > 1) PMPI_Abort(MPI_COMM_WORLD, status);
#else
  (void)status;
#endif
}

}  // namespace trunkfes::cli
