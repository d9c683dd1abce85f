// The processes one run is split over (issue 14): under mpirun, MPI's world; otherwise one. The
// engine knows nothing of MPI: a command hands run_select a PostureShare whose merge is an
// MPI_Allreduce, and run_study_streamed a BlockShare whose gather is an MPI_Gatherv
// (processes.cpp, built with -DTRUNKFES_MPI=ON).
#pragma once
#include <trunkfes/study/robustness.hpp>
#include <trunkfes/study/select.hpp>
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

}  // namespace trunkfes::cli
