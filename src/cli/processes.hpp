// The processes one run is split over: under mpirun, MPI's world; otherwise one. The
// engine knows nothing of MPI: a command hands run_select a PostureShare whose merge is an
// MPI_Allreduce, and run_study_streamed a BlockShare whose gather is an MPI_Gatherv
// (processes.cpp, built with -DTRUNKFES_MPI=ON).
#pragma once
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <trunkfes/analysis/robustness.hpp>
#include <trunkfes/analysis/select.hpp>
#include <trunkfes/io/results_folder.hpp>
#include <trunkfes/study/study.hpp>

namespace trunkfes::cli {

struct ProcessGroup {
  int rank = 0, size = 1;
};

// Starts MPI when the run was launched by mpirun (OpenMPI's OMPI_COMM_WORLD_SIZE or PMI_SIZE set),
// else one process. A launch by mpirun of a build without MPI is refused (each process would
// write the whole result): InputError.
ProcessGroup start_processes(int& argc, char**& argv);
// Ends MPI if it was started.
void finish_processes();
const ProcessGroup& processes();

// This process's share of a grid's postures, merged over the group: for select (verdicts, to
// everyone) and for study (each block's solutions, to rank 0).
PostureShare posture_share();
BlockShare block_share();
SampleShare sample_share();  // for robustness: samples split, results summed to everyone
// Rank 0's `ok` given to every process (a check only rank 0 makes, e.g. the results folder).
bool agree_with_rank0(bool ok);
// After an error in one process while the others may wait for it: ends every process (MPI_Abort)
// when there are several; returns otherwise.
void abort_group_on_error(int status);

// Runs `step` (a check or a setup only process 0 makes) on process 0; every process throws when it
// threw there (process 0 its own error; the others that process 0 could not `what`).
void on_rank0(const std::function<void()>& step, const std::string& what);

// The results folder `out` (`inputs`: files it must not replace) into `folder`, opened by process
// 0 alone; every process throws when process 0 could not (process 0 its own error).
void open_results_folder_on_rank0(std::optional<ResultsFolder>& folder, const std::string& out,
                                  const std::vector<std::filesystem::path>& inputs);

// Runs `work` (a share of a run every process takes part in). An error in one process while there
// are several is printed with the process's rank and ends them all (the others may be waiting for
// its share); with one process it propagates.
template <class Work>
auto run_share(Work&& work) -> decltype(work()) {
  try {
    return work();
  } catch (const std::exception& e) {
    const ProcessGroup& group = processes();
    if (group.size > 1) {
      std::cerr << "trunkfes: error (process " << group.rank << " of " << group.size << "): " << e.what() << "\n";
      abort_group_on_error(1);
    }
    throw;
  }
}

}  // namespace trunkfes::cli
