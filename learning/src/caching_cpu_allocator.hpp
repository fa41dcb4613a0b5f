// A caching CPU allocator for LibTorch (private to apnav_learning). A batched inference step makes
// 26 tensors of 64 KiB or more (the grid encoder's activations), the same sizes every step; freed
// blocks of such sizes are kept by exact size and handed out again, so in steady state neither
// inference nor the learner calls malloc for large blocks (the issue's "no heap allocation above
// 64 KiB per step"; bench_train counts them). LibTorch's own CPU caching allocator serves mobile
// builds only. Blocks under 64 KiB are freed at once, as before.
#pragma once

namespace apnav::learning {

/// Makes the caching allocator LibTorch's CPU allocator for every tensor created afterwards. Once per
/// process, whoever calls it (defined in one place, caching_cpu_allocator.cpp, so the library and a
/// program that links it share one allocator).
void install_caching_cpu_allocator();

}  // namespace apnav::learning
