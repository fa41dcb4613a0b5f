#include "apnav/communicator.hpp"

#include <cstdio>
#include <cstdlib>

namespace apnav {

void SingleProcess::abort(int exit_code) {
  std::fflush(stderr);
  std::_Exit(exit_code);
}

bool launched_by_mpi() {
  // Open MPI's mpirun, MPICH/Hydra (PMI), and PMIx launchers such as srun --mpi=pmix.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

}  // namespace apnav
