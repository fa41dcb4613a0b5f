// The processes of one job as apnav's data-parallel code sees them: MPI ranks under mpirun/srun,
// or the one process. The interface keeps <mpi.h> out of every translation unit but one
// (core/src/mpi_communicator.cpp, in libapnav_mpi).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace apnav {

class Communicator {
 public:
  virtual ~Communicator() = default;
  [[nodiscard]] virtual int rank() const = 0;
  [[nodiscard]] virtual int size() const = 0;
  /// Processes of this job on this machine (they share its cores).
  [[nodiscard]] virtual int local_size() const = 0;
  /// Element-wise sum over the ranks, in place, on every rank (allreduce).
  virtual void sum(float* data, std::size_t n) = 0;
  virtual void sum(double* data, std::size_t n) = 0;
  /// Root's bytes to every rank; `bytes` is resized on the receivers.
  virtual void broadcast(std::string& bytes, int root) = 0;
  /// Every rank's bytes, in rank order, on every rank (allgather of variable sizes).
  [[nodiscard]] virtual std::vector<std::string> gather_all(const std::string& bytes) = 0;
  virtual void barrier() = 0;
  /// Ends every rank of the job (after a message on stderr): a collective the others wait in would
  /// otherwise hang.
  [[noreturn]] virtual void abort(int exit_code) = 0;

  [[nodiscard]] bool is_root() const { return rank() == 0; }
};

/// The one process: sums and gathers are identities.
class SingleProcess final : public Communicator {
 public:
  [[nodiscard]] int rank() const override { return 0; }
  [[nodiscard]] int size() const override { return 1; }
  [[nodiscard]] int local_size() const override { return 1; }
  void sum(float*, std::size_t) override {}
  void sum(double*, std::size_t) override {}
  void broadcast(std::string&, int) override {}
  [[nodiscard]] std::vector<std::string> gather_all(const std::string& bytes) override { return {bytes}; }
  void barrier() override {}
  [[noreturn]] void abort(int exit_code) override;
};

/// True when this process was started by an MPI launcher (mpirun, mpiexec, srun with PMI/PMIx).
[[nodiscard]] bool launched_by_mpi();

/// MPI_COMM_WORLD (MPI initialised with MPI_THREAD_SERIALIZED on the first call, finalised when the
/// last handle goes). Only in libapnav_mpi; throws apnav::Error when MPI cannot start.
[[nodiscard]] std::shared_ptr<Communicator> mpi_world();

}  // namespace apnav
