// The arithmetic rate apnav's networks reach on this machine against its GEMM rate measured in the
// same call (bench_train prints them; docs/PERFORMANCE.md).
#pragma once

namespace apnav::learning {

struct ArithmeticRate {
  double gflop = 0;    ///< per call, exact (flop_count.hpp: convolutions and linear layers)
  double seconds = 0;  ///< per call
  [[nodiscard]] double gflops_per_s() const { return seconds > 0 ? gflop / seconds : 0.0; }
};

struct NetworkRates {
  double sgemm_gflops_per_s = 0;  ///< LibTorch's fp32 matrix product, 1024 x 1024 x 1024
  ArithmeticRate dce_paper;       ///< the paper's DCE encoder, inference of 32 images (270 x 480)
  ArithmeticRate dce_paper_bf16;  ///< the same in bfloat16 (weights and activations)
  double dce_paper_bf16_max_error = 0, dce_paper_latent_scale = 0;  ///< |mu_bf16 - mu_fp32| max; |mu_fp32| max
  ArithmeticRate dce_cpu;         ///< apnav's CPU DCE encoder, inference of 32 images (135 x 240)
  ArithmeticRate grid3d_train;    ///< the paper's 3-D ResNet grid encoder and MLP (8/16/16, max-pool):
                                  ///< forward and backward of one minibatch of 512 samples
  double dce_paper_gflop_per_image = 0, grid3d_gflop_per_sample = 0;  ///< forward, exact
  /// The 3-D encoder's first max-pooling (3, stride 2, padding 1) of 512 x 8 x 21^3 with indices, s
  /// per call: LibTorch's max_pool3d and apnav's three passes (learning/src/max_pool3d.hpp).
  double max_pool_torch_s = 0, max_pool_apnav_s = 0;
};

/// Measures them on `threads` LibTorch threads (untrained weights: the cost does not depend on them).
NetworkRates measure_network_rates(int threads);

}  // namespace apnav::learning
