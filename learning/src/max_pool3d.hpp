// 3-D max-pooling (cubic kernel, stride and padding; no dilation, floor mode) as three 1-D passes,
// with LibTorch's own backward. LibTorch 1.13's CPU max_pool3d scans the whole k^3 window of every
// output in scalar code: 22 % of the paper architecture's learner (docs/PERFORMANCE.md). The passes
// (along d, then h, then w) pick what LibTorch picks: the largest value and among equal ones the
// smallest index (so the window's first cell where all are -inf); planes with a NaN take LibTorch's
// scan (the last NaN wins). So the values and the indices are LibTorch's exactly, and the gradient is its max_pool3d_with_indices_backward of them.
#pragma once

#include <torch/torch.h>

namespace apnav::learning {

/// torch::max_pool3d(x, kernel, stride, padding) for x [N, C, D, H, W] (any float layout; computed
/// on a contiguous copy), the same values, indices and gradient.
torch::Tensor max_pool3d(const torch::Tensor& x, int kernel, int stride, int padding);

/// The pooled values and LibTorch's flat indices (d * H * W + h * W + w within each plane).
std::pair<torch::Tensor, torch::Tensor> max_pool3d_with_indices(const torch::Tensor& x, int kernel, int stride, int padding);

}  // namespace apnav::learning
