#pragma once
// The MPI process group (built with SWITCHDYN_MPI; linked by the CLI, not by the library).

#include <memory>

#include "solvers/runtime/distributed.h"

namespace switchdyn {

// MPI_COMM_WORLD after MPI_Init; MPI_Finalize when the returned group is destroyed.
std::unique_ptr<ProcessGroup> start_mpi(int* argc, char*** argv);

}  // namespace switchdyn
