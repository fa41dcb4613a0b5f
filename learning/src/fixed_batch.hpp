// Inference whose results do not depend on how many rows share a call (private to apnav_learning).
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cstdint>

namespace apnav::learning {

/// LibTorch's CPU kernels (OpenBLAS's sgemm, oneDNN's convolutions) block their work by the batch's
/// size, so a row's outputs change in their last bits with the number of rows in the call: an env's
/// actions would depend on how many envs an evaluation runs (`--envs`, MPI ranks), and so, over an
/// episode, its trajectory. Inference that must not runs in chunks of one size, the last one padded:
/// kFixedBatch rows, the largest size at which a row's outputs were also the same at every place in
/// the chunk with this machine's kernels (16 and 32 were not). A property of the kernels LibTorch
/// picks for the CPU it runs on, so checked where it runs: `Cli.ANetworkPolicysEpisodesDoNotDependOnTheEnvsOrRanks`.
inline constexpr std::int64_t kFixedBatch = 8;

/// Rows [begin, begin + kFixedBatch) of `x` (a view), or, where fewer are left, those rows copied into
/// `pad` with zeros after them (`pad` is (re)allocated to kFixedBatch rows of x's shape and type).
inline torch::Tensor fixed_chunk(const torch::Tensor& x, std::int64_t begin, torch::Tensor& pad) {
  const std::int64_t n = std::min(kFixedBatch, x.size(0) - begin);
  if (n == kFixedBatch) return x.narrow(0, begin, n);
  auto sizes = x.sizes().vec();
  sizes[0] = kFixedBatch;
  if (!pad.defined() || pad.sizes() != c10::IntArrayRef(sizes) || pad.scalar_type() != x.scalar_type())
    pad = torch::zeros(sizes, x.options());
  else
    pad.zero_();
  pad.narrow(0, 0, n).copy_(x.narrow(0, begin, n));
  return pad;
}

}  // namespace apnav::learning
