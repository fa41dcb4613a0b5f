// The 3-D encoder's 3^3 convolutions with stride 1 and padding 1, whose weight gradient apnav
// computes itself where the input has few channels. oneDNN 2.6 (LibTorch 1.13) has no direct kernel
// for the weight gradient of an 8-channel input and falls back to its GEMM convolution, at about a
// quarter of its forward pass's rate: about a third of the paper architecture's learner (docs/PERFORMANCE.md).
// Forward and input gradient stay LibTorch's (the same values); the weight gradient is the same sum
// in another order (within float rounding, not bit for bit).
#pragma once

#include <torch/torch.h>

namespace apnav::learning {

/// Whether conv3d_same computes the weight gradient itself for an input of `channels` channels
/// (2 to 15: where oneDNN falls back to GEMM; with 1 its direct kernel is faster, from 16 on it blocks).
[[nodiscard]] constexpr bool own_weight_gradient(std::int64_t channels) { return channels > 1 && channels < 16; }

/// torch::conv3d(x, weight, bias, 1, 1) for x [N, C, D, H, W] and weight [O, C, 3, 3, 3] (bias [O] or
/// undefined), with the weight gradient below where own_weight_gradient(C).
torch::Tensor conv3d_same(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

/// The weight gradient of that convolution: sum over the batch and the positions of
/// grad_out[n, o, p] * x[n, c, p + k - 1] (zero outside), [O, C, 3, 3, 3]. Each sample's sum is
/// computed alone and the samples are added in order, so it does not depend on the thread count.
torch::Tensor conv3d_same_weight_grad(const torch::Tensor& x, const torch::Tensor& grad_out);

}  // namespace apnav::learning
