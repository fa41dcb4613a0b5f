// A fixed pool of worker threads for data-parallel loops over environments. The calling thread
// takes part, so a pool of T threads starts T-1 workers; T never exceeds the cores.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace apnav {

class ThreadPool {
 public:
  /// threads <= 0: one per core. Clamped to [1, cores].
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls fn(i) for every i in [0, n), split into one contiguous block per thread. Blocks until
  /// all calls return; rethrows the first exception a call threw.
  void parallel_for(int n, const std::function<void(int)>& fn);

  static int hardware_threads();

 private:
  void worker_loop(int index);
  void run_block(int block, int blocks);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  const std::function<void(int)>* job_ = nullptr;
  int job_n_ = 0;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace apnav
