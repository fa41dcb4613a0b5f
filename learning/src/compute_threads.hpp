// LibTorch's thread count, the one BLAS setting that goes with it, and its CPU allocator.
#pragma once

#include <dlfcn.h>
#include <torch/torch.h>

#include "caching_cpu_allocator.hpp"

namespace apnav::learning {

/// Sets LibTorch's intra-op team to `threads` and keeps OpenBLAS (Debian's BLAS for LibTorch) on the
/// calling thread: LibTorch parallelises around its BLAS calls itself, and OpenBLAS's own pthread
/// pool on top made 4 compute threads on 2 cores, spinning in sched_yield (bench_train: 372 -> 490
/// env steps/s end to end with it at 1). Other BLAS libraries lack the symbol and are left alone.
inline void set_compute_threads(int threads) {
  install_caching_cpu_allocator();  // every LibTorch user here comes through this function first
#if defined(__SANITIZE_THREAD__)
  threads = 1;  // LibTorch's OpenMP team synchronises where ThreadSanitizer cannot see (thread_pool.cpp)
#endif
  if (threads > 0) torch::set_num_threads(threads);
  using SetThreads = void (*)(int);
  void* sym = dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
  // Loaded by a plugin (RTLD_LOCAL), OpenBLAS is not in the global scope: look in the library itself.
  for (const char* lib : {"libopenblas.so.0", "libblas.so.3"}) {
    if (sym != nullptr) break;
    if (void* h = dlopen(lib, RTLD_LAZY | RTLD_NOLOAD)) {
      sym = dlsym(h, "openblas_set_num_threads");
      dlclose(h);
    }
  }
  if (sym != nullptr) reinterpret_cast<SetThreads>(sym)(1);
}

}  // namespace apnav::learning
