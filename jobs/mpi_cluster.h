// The Cluster of an MPI run over Open MPI (jobs/cluster.h). Built when CMake finds MPI
// (HOGEL_HAVE_MPI); `hogel` uses it when it was started by mpirun with more than one rank.
#pragma once

#include <memory>

#include "jobs/cluster.h"

namespace hogel {

// True when this process is one of several ranks started by mpirun (Open MPI's environment).
bool StartedByMpirun();
// Initialises MPI (MPI_THREAD_SERIALIZED) and returns the cluster; MPI is finalised when it is
// destroyed. Throws RuntimeError when MPI cannot give that thread level.
std::unique_ptr<Cluster> StartMpi();
// Ends the whole MPI job after an error on this rank (mpirun stops the others), with `code`.
[[noreturn]] void AbortMpi(int code);

}  // namespace hogel
