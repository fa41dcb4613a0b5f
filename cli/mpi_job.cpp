// The job an apnav verb runs in: MPI ranks under mpirun/srun, or this process alone.
#include <iostream>

#include "apnav/error.hpp"
#include "cli.hpp"

namespace apnav::cli {

std::shared_ptr<Communicator> job_communicator() {
#ifdef APNAV_WITH_MPI
  if (launched_by_mpi()) return mpi_world();
#else
  if (launched_by_mpi()) throw Error("this apnav was built without MPI; rebuild with Open MPI installed (libopenmpi-dev)");
#endif
  return std::make_shared<SingleProcess>();
}

void run_on_ranks(Communicator& comm, const std::function<void()>& body) {
  if (comm.size() == 1) {
    body();  // errors go to main's handler
    return;
  }
  try {
    body();
  } catch (const std::exception& e) {
    std::cerr << "apnav: error (rank " << comm.rank() << " of " << comm.size() << "): " << e.what() << "\n";
    comm.abort(1);
  }
}

}  // namespace apnav::cli
