// Data-parallel loops over environments, on the OpenMP runtime (GCC's libgomp) that LibTorch also
// uses. One thread team serves the envs and the network in turn. A pool of our own beside LibTorch's
// team made one compute thread per core too many: LibTorch's idle worker spun on a core the envs
// needed (perf: 9 % of `apnav train`'s cycles in libgomp). With one team, and indices handed out one
// at a time (and the voxel traversal of the same commit), `apnav train` in the fast setup went from
// 825 to 910 env steps/s (docs/PERFORMANCE.md).
#pragma once

#include <functional>

namespace apnav {

class ThreadPool {
 public:
  /// threads <= 0: one per core. Clamped to [1, cores].
  explicit ThreadPool(int threads = 0);

  [[nodiscard]] int size() const { return threads_; }

  /// Calls fn(i) for every i in [0, n) on up to size() threads, handing out indices one at a time
  /// (episodes that reset or crash make some envs' steps dearer than others). Blocks until all calls
  /// return; every call runs, and the first exception a call threw is rethrown after the loop. Inside
  /// another parallel loop it runs serially.
  void parallel_for(int n, const std::function<void(int)>& fn);

  static int hardware_threads();
  /// The machine's hardware threads, whatever this process may run on.
  static int machine_threads();

 private:
  int threads_;
};

}  // namespace apnav
