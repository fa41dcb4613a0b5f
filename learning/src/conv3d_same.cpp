#include "conv3d_same.hpp"

#include <ATen/Parallel.h>
#include <ATen/record_function.h>
#include <torch/autograd.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace apnav::learning {
namespace {

// Eight floats: one AVX2 register (two SSE registers in the portable clone).
using v8 = float __attribute__((vector_size(32)));
__attribute__((always_inline)) inline v8 load(const float* p) {
  v8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
__attribute__((always_inline)) inline float lanes_sum(v8 v) {
  float s = 0;
  for (int l = 0; l < 8; ++l) s += v[l];
  return s;
}

// One sample's weight gradient, by zero padding: x is laid out with a border of one cell
// ((D+2) x (H+2) x (W+2) per channel) and grad_out in the same row and slab strides with zeros
// after each row and slab. Then the product for kernel offset (kd, kh, kw) is one dot product of
// two contiguous arrays, grad_out's and x's shifted by (kd * (H+2) + kh) * (W+2) + kw: no edge
// cases, in vector code.
struct Padded {
  int D, H, W, Hp, Wp, n;   // n: grad_out's padded length, a multiple of 8
  std::size_t x_len;        // x's padded length per channel, with room for the last shifted reads
  std::vector<float> x, g;  // [C][x_len], [O][n]; the borders stay zero, only cells are written
  Padded(int C, int O, int D_, int H_, int W_) : D(D_), H(H_), W(W_), Hp(H_ + 2), Wp(W_ + 2) {
    n = (D * Hp * Wp + 7) / 8 * 8;
    x_len = static_cast<std::size_t>(n) + static_cast<std::size_t>((2 * Hp + 2) * Wp + 2) + 8;
    x.assign(static_cast<std::size_t>(C) * x_len, 0.0f);
    g.assign(static_cast<std::size_t>(O) * n, 0.0f);
  }
  void fill(const float* xs, const float* gs, int C, int O) {
    for (int c = 0; c < C; ++c)
      for (int d = 0; d < D; ++d)
        for (int h = 0; h < H; ++h)
          std::memcpy(x.data() + c * x_len + ((d + 1) * Hp + h + 1) * Wp + 1, xs + ((c * D + d) * H + h) * W,
                      sizeof(float) * W);
    for (int o = 0; o < O; ++o)
      for (int d = 0; d < D; ++d)
        for (int h = 0; h < H; ++h)
          std::memcpy(g.data() + static_cast<std::size_t>(o) * n + (d * Hp + h) * Wp, gs + ((o * D + d) * H + h) * W,
                      sizeof(float) * W);
  }
};

// Outputs o0 .. o0 + kBlock - 1 of channel c, kernel rows (kd, kh), all three kw: 3 * kBlock
// accumulators, the largest block that stays in AVX2's 16 registers.
template <int kBlock>
__attribute__((always_inline)) inline void dot_block(const Padded& p, int c, int o0, int kd, int kh, float* out /* [O][C][27] */, int C) {
  v8 acc[kBlock][3] = {};
  const float* xs = p.x.data() + c * p.x_len + (kd * p.Hp + kh) * p.Wp;
  for (int q = 0; q < p.n; q += 8) {
    const v8 x0 = load(xs + q), x1 = load(xs + q + 1), x2 = load(xs + q + 2);
    for (int b = 0; b < kBlock; ++b) {
      const v8 g = load(p.g.data() + static_cast<std::size_t>(o0 + b) * p.n + q);
      acc[b][0] += g * x0;
      acc[b][1] += g * x1;
      acc[b][2] += g * x2;
    }
  }
  for (int b = 0; b < kBlock; ++b)
    for (int kw = 0; kw < 3; ++kw) out[((o0 + b) * C + c) * 27 + (kd * 3 + kh) * 3 + kw] = lanes_sum(acc[b][kw]);
}

__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"))) void sample_weight_grad(const Padded& p, int C, int O, float* out) {
  for (int c = 0; c < C; ++c)
    for (int kd = 0; kd < 3; ++kd)
      for (int kh = 0; kh < 3; ++kh) {
        int o = 0;
        for (; o + 4 <= O; o += 4) dot_block<4>(p, c, o, kd, kh, out, C);
        for (; o < O; ++o) dot_block<1>(p, c, o, kd, kh, out, C);
      }
}

struct Conv3dSameFunction : torch::autograd::Function<Conv3dSameFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias) {
    ctx->save_for_backward({x, weight});
    return torch::conv3d(x, weight, bias, 1, 1);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::variable_list grad) {
    const auto saved = ctx->get_saved_variables();
    const auto& x = saved[0];
    const auto& weight = saved[1];
    const auto g = grad[0].contiguous();
    torch::Tensor gx, gw, gb;
    if (ctx->needs_input_grad(0))
      gx = std::get<0>(at::convolution_backward(g, x, weight, c10::nullopt, {1, 1, 1}, {1, 1, 1}, {1, 1, 1}, false,
                                                {0, 0, 0}, 1, {true, false, false}));
    if (ctx->needs_input_grad(1)) gw = conv3d_same_weight_grad(x, g);
    if (ctx->needs_input_grad(2)) gb = g.sum({0, 2, 3, 4});
    return {gx, gw, gb};
  }
};

}  // namespace

torch::Tensor conv3d_same_weight_grad(const torch::Tensor& x_in, const torch::Tensor& grad_out) {
  RECORD_FUNCTION("apnav::conv3d_same_weight_grad", std::vector<c10::IValue>{x_in, grad_out});
  TORCH_CHECK(x_in.dim() == 5 && grad_out.dim() == 5 && x_in.scalar_type() == torch::kFloat &&
                  grad_out.scalar_type() == torch::kFloat && x_in.size(0) == grad_out.size(0) &&
                  x_in.sizes().slice(2) == grad_out.sizes().slice(2),
              "conv3d_same_weight_grad: float x [N, C, D, H, W] and grad_out [N, O, D, H, W] expected");
  const auto x = x_in.contiguous(), g = grad_out.contiguous();
  const int N = static_cast<int>(x.size(0)), C = static_cast<int>(x.size(1)), O = static_cast<int>(g.size(1));
  const int D = static_cast<int>(x.size(2)), H = static_cast<int>(x.size(3)), W = static_cast<int>(x.size(4));
  const std::int64_t per_sample = static_cast<std::int64_t>(O) * C * 27, cells = static_cast<std::int64_t>(D) * H * W;
  auto partial = torch::empty({N, per_sample});
  const float* xs = x.data_ptr<float>();
  const float* gs = g.data_ptr<float>();
  float* ps = partial.data_ptr<float>();
  at::parallel_for(0, N, 1, [&](std::int64_t first, std::int64_t last) {
    Padded p(C, O, D, H, W);
    for (std::int64_t n = first; n < last; ++n) {
      p.fill(xs + n * C * cells, gs + n * O * cells, C, O);
      sample_weight_grad(p, C, O, ps + n * per_sample);
    }
  });
  // The samples in order, whatever the threads did.
  auto out = torch::zeros({per_sample});
  float* os = out.data_ptr<float>();
  at::parallel_for(0, per_sample, 64, [&](std::int64_t first, std::int64_t last) {
    for (std::int64_t n = 0; n < N; ++n)
      for (std::int64_t i = first; i < last; ++i) os[i] += ps[n * per_sample + i];
  });
  return out.view({O, C, 3, 3, 3});
}

torch::Tensor conv3d_same(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  TORCH_CHECK(weight.dim() == 5 && weight.size(2) == 3 && weight.size(3) == 3 && weight.size(4) == 3,
              "conv3d_same: a 3 x 3 x 3 kernel expected");
  if (!own_weight_gradient(x.size(1))) return torch::conv3d(x, weight, bias, 1, 1);
  // A custom function's inputs must be defined: without a bias, a zero one (the same outputs).
  return Conv3dSameFunction::apply(x, weight, bias.defined() ? bias : torch::zeros({weight.size(0)}, weight.options()));
}

}  // namespace apnav::learning
