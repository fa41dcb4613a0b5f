// Timing for benchmarks: seconds per call of a function, averaged over a minimum wall time.
#pragma once

#include <chrono>

namespace apnav {

/// Seconds per call of f, after one warm-up call, over at least `min_seconds` of calls.
template <class F>
double seconds_per_call(F&& f, double min_seconds = 2.0) {
  f();
  int n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  do {
    f();
    ++n;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (elapsed < min_seconds);
  return elapsed / n;
}

}  // namespace apnav
