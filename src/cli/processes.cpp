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
    share.merge = [](std::vector<std::uint64_t>& verdicts, std::vector<long>& counts) {
      // In pieces: MPI counts are ints.
      constexpr std::size_t kPiece = 1 << 28;
      for (std::size_t at = 0; at < verdicts.size(); at += kPiece)
        PMPI_Allreduce(MPI_IN_PLACE, verdicts.data() + at, static_cast<int>(std::min(kPiece, verdicts.size() - at)), MPI_UINT64_T,
                       MPI_BOR, MPI_COMM_WORLD);
      PMPI_Allreduce(MPI_IN_PLACE, counts.data(), static_cast<int>(counts.size()), MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    };
#endif
  return share;
}

SampleShare sample_share() {
  SampleShare share;
  share.index = g_group.rank;
  share.count = g_group.size;
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi && g_group.size > 1)
    share.sum = [](std::vector<double>& values) {
      // Each entry is one process's (the others give 0): the sum is exact in any order.
      constexpr std::size_t kPiece = 1 << 28;
      for (std::size_t at = 0; at < values.size(); at += kPiece)
        PMPI_Allreduce(MPI_IN_PLACE, values.data() + at, static_cast<int>(std::min(kPiece, values.size() - at)), MPI_DOUBLE,
                       MPI_SUM, MPI_COMM_WORLD);
    };
#endif
  return share;
}

BlockShare block_share() {
  BlockShare share;
  share.index = g_group.rank;
  share.count = g_group.size;
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi && g_group.size > 1)
    share.gather = [](const std::vector<double>& mine) {
      // A block (about 8192 solutions of a few hundred doubles) is far below 2^31 doubles: int counts.
      const int n = static_cast<int>(mine.size());
      std::vector<int> sizes(static_cast<std::size_t>(g_group.size), 0), offsets(sizes.size(), 0);
      PMPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
      std::vector<double> all;
      if (g_group.rank == 0) {
        for (std::size_t p = 1; p < sizes.size(); ++p) offsets[p] = offsets[p - 1] + sizes[p - 1];
        all.resize(static_cast<std::size_t>(offsets.back()) + static_cast<std::size_t>(sizes.back()));
      }
      PMPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), sizes.data(), offsets.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
      std::vector<std::vector<double>> packs;
      if (g_group.rank == 0)
        for (std::size_t p = 0; p < sizes.size(); ++p)
          packs.emplace_back(all.begin() + offsets[p], all.begin() + offsets[p] + sizes[p]);
      return packs;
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

void on_rank0(const std::function<void()>& step, const std::string& what) {
  std::exception_ptr refused;
  if (g_group.rank == 0) try {
      step();
    } catch (...) {
      refused = std::current_exception();
    }
  if (!agree_with_rank0(!refused)) {
    if (refused) std::rethrow_exception(refused);
    throw InputError("process 0 could not " + what);  // told by rank 0
  }
}

void open_results_folder_on_rank0(std::optional<ResultsFolder>& folder, const std::string& out,
                                  const std::vector<std::filesystem::path>& inputs) {
  on_rank0([&] { folder.emplace(out, inputs); }, "use the results folder");
}

void abort_group_on_error(int status) {
#ifdef TRUNKFES_HAVE_MPI
  if (g_mpi && g_group.size > 1) PMPI_Abort(MPI_COMM_WORLD, status);
#else
  (void)status;
#endif
}

}  // namespace trunkfes::cli
