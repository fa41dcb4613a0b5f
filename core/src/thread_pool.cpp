#include "apnav/thread_pool.hpp"

#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace apnav {

int ThreadPool::machine_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

int ThreadPool::hardware_threads() {
  // The CPUs this process may run on: fewer than the machine's under taskset, cgroups' cpusets or
  // an MPI launcher that binds each rank to a core.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return machine_threads();
}

ThreadPool::ThreadPool(int threads) {
  const int cores = hardware_threads();
  threads_ = std::clamp(threads <= 0 ? cores : threads, 1, cores);
}

void ThreadPool::parallel_for(int n, const std::function<void(int)>& fn) {
  if (n <= 0) return;
  // Every call runs, also after one threw (an exception must not leave an OpenMP region); the
  // first exception is rethrown at the end, the same on one thread as on several.
  std::exception_ptr error;
  std::mutex error_mutex;
  auto call = [&](int i) {
    try {
      fn(i);
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
#if defined(__SANITIZE_THREAD__)
  // ThreadSanitizer cannot see libgomp's futex barriers (every hand-over between OpenMP threads
  // would be a race to it): the same loop on std::threads, whose joins it does see.
  thread_local bool inside = false;
  if (threads_ == 1 || n == 1 || inside) {
    for (int i = 0; i < n; ++i) call(i);
  } else {
    std::atomic<int> next{0};
    auto worker = [&] {
      inside = true;
      for (int i; (i = next.fetch_add(1)) < n;) call(i);
      inside = false;
    };
    std::vector<std::thread> team;
    for (int t = 1; t < std::min(threads_, n); ++t) team.emplace_back(worker);
    worker();
    for (auto& t : team) t.join();
  }
#else
  if (threads_ == 1 || n == 1 || omp_in_parallel() != 0) {
    for (int i = 0; i < n; ++i) call(i);
  } else {
#pragma omp parallel for num_threads(std::min(threads_, n)) schedule(dynamic, 1)
    for (int i = 0; i < n; ++i) call(i);
  }
#endif
  if (error) std::rethrow_exception(error);
}

}  // namespace apnav
