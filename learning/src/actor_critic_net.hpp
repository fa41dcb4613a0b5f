// The recurrent actor-critic of the paper (reference doc 6.3-6.5), private to apnav_learning:
// state vector (+ optional 21^3 local grid through a 3-D IMPALA ResNet) -> MLP 256-128-64 ELU ->
// GRU 64 -> Gaussian head with state-dependent log-std (6 means + 6 log-stds) and a value head
// (optionally asymmetric: it also sees ground-truth features, sim/critic_features.hpp).
// Running normalisation of both inputs and of the returns lives in buffers, so a saved network
// carries its statistics.
#pragma once

#include <torch/torch.h>

#include "conv3d_same.hpp"
#include "max_pool3d.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace apnav::learning {

/// Elementwise running mean / variance (parallel merge of batch moments), normalised values clipped.
struct RunningNormImpl : torch::nn::Module {
  explicit RunningNormImpl(std::vector<std::int64_t> shape, double clip = 5.0, double eps = 1e-5)
      : clip_(clip), eps_(eps) {
    mean = register_buffer("mean", torch::zeros(shape, torch::kDouble));
    var = register_buffer("var", torch::ones(shape, torch::kDouble));
    count = register_buffer("count", torch::full({1}, 1e-4, torch::kDouble));
  }
  /// x: N x shape... Updates the statistics with the batch.
  void update(const torch::Tensor& x) {
    torch::NoGradGuard ng;
    auto xd = x.to(torch::kDouble).reshape({x.size(0), -1});
    const double n = static_cast<double>(x.size(0));
    merge(n, xd.mean(0), xd.var(0, /*unbiased=*/false));
  }
  /// Merges a batch of n rows with mean `bm` and (biased) variance `bv` into the statistics.
  void merge(double n, const torch::Tensor& batch_mean, const torch::Tensor& batch_var) {
    torch::NoGradGuard ng;
    auto bm = batch_mean.view_as(mean);
    auto bv = batch_var.view_as(var);
    auto c = count.item<double>();
    auto delta = bm - mean;
    const double tot = c + n;
    auto new_mean = mean + delta * (n / tot);
    auto m2 = var * c + bv * n + delta.pow(2) * (c * n / tot);
    mean.copy_(new_mean);
    var.copy_(m2 / tot);
    count.fill_(tot);
  }
  /// The statistics in float as forward() and forward_grid() apply them: mean, sqrt(var + eps).
  [[nodiscard]] std::pair<torch::Tensor, torch::Tensor> float_scales() const {
    return {mean.to(torch::kFloat).contiguous(), torch::sqrt(var.to(torch::kFloat) + eps_).contiguous()};
  }
  torch::Tensor forward(const torch::Tensor& x) const {
    const auto [m, s] = float_scales();
    return torch::clamp((x - m) / s, -clip_, clip_);
  }
  /// forward() of a byte grid [B, side^3] with the statistics' shape 1 x side^3, in one pass: the
  /// same float operations as forward() on the converted grid, so the same values, without the
  /// conversion and the three elementwise passes over the minibatch (7 % of the shipped recipe's
  /// learner). Returns [B, 1, side, side, side] float.
  torch::Tensor forward_grid(const torch::Tensor& grid, int side) const {
    const auto [m, s] = float_scales();
    const auto g = grid.contiguous();
    const std::int64_t B = g.size(0), n = static_cast<std::int64_t>(side) * side * side;
    TORCH_CHECK(g.numel() == B * n && m.numel() == n, "forward_grid: a grid of ", n, " cells per row expected");
    auto out = torch::empty({B, 1, side, side, side});
    const std::uint8_t* in = g.data_ptr<std::uint8_t>();
    const float* mp = m.data_ptr<float>();
    const float* sp = s.data_ptr<float>();
    float* op = out.data_ptr<float>();
    const auto lo = static_cast<float>(-clip_), hi = static_cast<float>(clip_);
    at::parallel_for(0, B, 8, [&](std::int64_t b0, std::int64_t b1) {
      for (std::int64_t b = b0; b < b1; ++b) {
        const std::uint8_t* row = in + b * n;
        float* dst = op + b * n;
        for (std::int64_t c = 0; c < n; ++c) dst[c] = std::min(std::max((static_cast<float>(row[c]) - mp[c]) / sp[c], lo), hi);
      }
    });
    return out;
  }
  torch::Tensor mean, var, count;
  double clip_, eps_;
};
TORCH_MODULE(RunningNorm);

/// One IMPALA stage in 3-D: conv 3^3 -> max-pool 3 s2 p1 (the reference) or one stride-2 conv 3^3
/// (the same output size without the full-resolution convolution) -> residual blocks (pre-activation).
struct ResStage3dImpl : torch::nn::Module {
  ResStage3dImpl(int in, int out, int blocks, bool strided) : strided_(strided) {
    using namespace torch::nn;
    conv = register_module("conv", Conv3d(Conv3dOptions(in, out, 3).padding(1).stride(strided ? 2 : 1)));
    for (int b = 0; b < blocks; ++b) {
      a.push_back(register_module("block" + std::to_string(b) + "_a", Conv3d(Conv3dOptions(out, out, 3).padding(1))));
      c.push_back(register_module("block" + std::to_string(b) + "_b", Conv3d(Conv3dOptions(out, out, 3).padding(1))));
    }
  }
  torch::Tensor forward(torch::Tensor x) {
    // LibTorch's values, faster: the pooling (max_pool3d.hpp) and the stride-1 convolutions' weight
    // gradients where the input is thin (conv3d_same.hpp).
    auto same = [](const torch::nn::Conv3d& m, const torch::Tensor& in) { return conv3d_same(in, m->weight, m->bias); };
    x = strided_ ? conv(x) : max_pool3d(same(conv, x), 3, 2, 1);
    for (std::size_t b = 0; b < a.size(); ++b) x = x + same(c[b], torch::elu(same(a[b], torch::elu(x))));
    return x;
  }
  torch::nn::Conv3d conv{nullptr};
  std::vector<torch::nn::Conv3d> a, c;
  bool strided_;
};
TORCH_MODULE(ResStage3d);

/// The same IMPALA stage in 2-D over the grid's x-y plane, its z-slices as channels (the CPU
/// default: LibTorch trains 3-D convolutions ~10x slower on this CPU, docs/LEARNING.md).
struct ResStage2dImpl : torch::nn::Module {
  ResStage2dImpl(int in, int out, int blocks) {
    using namespace torch::nn;
    conv = register_module("conv", Conv2d(Conv2dOptions(in, out, 3).padding(1).stride(2)));
    for (int b = 0; b < blocks; ++b) {
      a.push_back(register_module("block" + std::to_string(b) + "_a", Conv2d(Conv2dOptions(out, out, 3).padding(1))));
      c.push_back(register_module("block" + std::to_string(b) + "_b", Conv2d(Conv2dOptions(out, out, 3).padding(1))));
    }
  }
  torch::Tensor forward(torch::Tensor x) {
    x = conv(x);
    for (std::size_t b = 0; b < a.size(); ++b) x = x + c[b](torch::elu(a[b](torch::elu(x))));
    return x;
  }
  torch::nn::Conv2d conv{nullptr};
  std::vector<torch::nn::Conv2d> a, c;
};
TORCH_MODULE(ResStage2d);

/// What a network file records about its shape (checked against the scenario that loads it).
struct ActorCriticShape {
  int state_dim = 0;
  int grid_side = 0;                   ///< 0: no grid encoder
  std::vector<int> grid_channels{8, 16, 16};
  int blocks = 2;
  bool strided = true;                 ///< 3-D: stride-2 convolutions instead of conv + max-pool
  bool planar = true;                  ///< 2-D convolutions over x-y with z as channels (else 3-D)
  std::vector<int> mlp{256, 128, 64};
  int gru = 64;
  int action_dim = 6;
  int critic_inputs = 0;               ///< ground-truth features the value head also sees (0: none)
};

struct ActorCriticNetImpl : torch::nn::Module {
  explicit ActorCriticNetImpl(const ActorCriticShape& s) : shape(s) {
    using namespace torch::nn;
    state_norm = register_module("state_norm", RunningNorm(std::vector<std::int64_t>{s.state_dim}));
    return_norm = register_module("return_norm", RunningNorm(std::vector<std::int64_t>{1}, 1e9));
    int in = s.state_dim;
    if (s.grid_side > 0) {
      grid_norm = register_module("grid_norm", RunningNorm(std::vector<std::int64_t>{1, s.grid_side, s.grid_side, s.grid_side}));
      int c_in = s.planar ? s.grid_side : 1, side = s.grid_side;
      for (std::size_t i = 0; i < s.grid_channels.size(); ++i) {
        const std::string name = "grid_stage" + std::to_string(i);
        if (s.planar)
          stages2d.push_back(register_module(name, ResStage2d(c_in, s.grid_channels[i], s.blocks)));
        else
          stages.push_back(register_module(name, ResStage3d(c_in, s.grid_channels[i], s.blocks, s.strided)));
        c_in = s.grid_channels[i];
        side = (side - 1) / 2 + 1;  // stride 2 (or max-pool 3, stride 2, padding 1), padding 1
      }
      grid_features = c_in * side * side * (s.planar ? 1 : side);
      in += grid_features;
    }
    for (std::size_t i = 0; i < s.mlp.size(); ++i) {
      mlp.push_back(register_module("mlp" + std::to_string(i), Linear(in, s.mlp[i])));
      in = s.mlp[i];
    }
    gru = register_module("gru", GRUCell(GRUCellOptions(in, s.gru)));
    actor = register_module("actor", Linear(s.gru, 2 * s.action_dim));
    if (s.critic_inputs > 0) {
      // Asymmetric critic: the GRU's output and the normalised ground truth through one ELU layer.
      critic_norm = register_module("critic_norm", RunningNorm(std::vector<std::int64_t>{s.critic_inputs}));
      critic_hidden = register_module("critic_hidden", Linear(s.gru + s.critic_inputs, kCriticHidden));
      critic = register_module("critic", Linear(kCriticHidden, 1));
    } else {
      critic = register_module("critic", Linear(s.gru, 1));
    }
    // Shape record for loaders; an 8th entry only with critic inputs, so other files read as before.
    auto meta = std::vector<std::int64_t>{s.state_dim, s.grid_side, s.blocks, s.gru, s.action_dim, s.strided ? 1 : 0, s.planar ? 1 : 0};
    if (s.critic_inputs > 0) meta.push_back(s.critic_inputs);
    register_buffer("shape_meta", torch::tensor(meta, torch::kLong));
    std::vector<std::int64_t> chans(s.grid_channels.begin(), s.grid_channels.end()), widths(s.mlp.begin(), s.mlp.end());
    register_buffer("shape_grid_channels", torch::tensor(chans, torch::kLong));
    register_buffer("shape_mlp", torch::tensor(widths, torch::kLong));
    // Sample Factory zero-fills the biases it reaches.
    torch::NoGradGuard ng;
    for (auto& p : named_parameters())
      if (p.key().find("bias") != std::string::npos) p.value().zero_();
  }

  /// Features before the GRU: state [B, D] float, grid [B, side^3] uint8 (or undefined) -> [B, mlp.back()].
  torch::Tensor features(const torch::Tensor& state, const torch::Tensor& grid) {
    auto x = state_norm(state);
    if (shape.grid_side > 0) {
      const auto s = shape.grid_side;
      auto g = grid.scalar_type() == torch::kUInt8 ? grid_norm->forward_grid(grid, static_cast<int>(s))
                                                    : grid_norm(grid.to(torch::kFloat).view({-1, 1, s, s, s}));
      if (shape.planar) {
        // Grid cells are x-major (x, y, z): z-slices become the channels of an x-y image (a view:
        // its channels are the innermost dimension in memory, the layout the convolutions get).
        g = g.view({-1, s, s, s}).permute({0, 3, 1, 2});
        for (auto& st : stages2d) g = st(g);
      } else {
        for (auto& st : stages) g = st(g);
      }
      x = torch::cat({x, torch::elu(g).flatten(1)}, 1);
    }
    for (auto& l : mlp) x = torch::elu(l(x));
    return x;
  }
  /// One recurrent step: returns (means, log_stds, new hidden).
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> step(const torch::Tensor& feat, const torch::Tensor& hidden) {
    auto h = gru(feat, hidden);
    auto [mu, log_std] = head(h);
    return {mu, log_std, h};
  }
  /// Normalised value [B] of GRU outputs h [B, gru]; `privileged` [B, critic_inputs] when the
  /// critic takes ground truth (else ignored).
  torch::Tensor value(const torch::Tensor& h, const torch::Tensor& privileged) {
    if (shape.critic_inputs == 0) return critic(h).squeeze(1);
    return critic(torch::elu(critic_hidden(torch::cat({h, critic_norm(privileged)}, 1)))).squeeze(1);
  }
  std::pair<torch::Tensor, torch::Tensor> head(const torch::Tensor& h) {
    auto out = actor(h);
    auto mu = out.narrow(1, 0, shape.action_dim);
    // std = exp(log_std) clamped to [1e-4, 1e4] as in Sample Factory.
    auto log_std = torch::clamp(out.narrow(1, shape.action_dim, shape.action_dim), std::log(1e-4), std::log(1e4));
    return {mu, log_std};
  }

  ActorCriticShape shape;
  static constexpr int kCriticHidden = 64;
  RunningNorm state_norm{nullptr}, grid_norm{nullptr}, return_norm{nullptr}, critic_norm{nullptr};
  std::vector<ResStage3d> stages;
  std::vector<ResStage2d> stages2d;
  std::vector<torch::nn::Linear> mlp;
  torch::nn::GRUCell gru{nullptr};
  torch::nn::Linear actor{nullptr}, critic{nullptr}, critic_hidden{nullptr};
  int grid_features = 0;
};
TORCH_MODULE(ActorCriticNet);

/// Log-density of `a` under N(mu, exp(log_std)^2), summed over the action dimensions.
inline torch::Tensor gaussian_log_prob(const torch::Tensor& a, const torch::Tensor& mu, const torch::Tensor& log_std) {
  constexpr double kHalfLog2Pi = 0.91893853320467274178;
  return (-0.5 * ((a - mu) / log_std.exp()).pow(2) - log_std - kHalfLog2Pi).sum(-1);
}
inline torch::Tensor gaussian_entropy(const torch::Tensor& log_std) {
  constexpr double kHalfLog2PiE = 1.41893853320467274178;
  return (log_std + kHalfLog2PiE).sum(-1);
}
/// KL(p_old || p_new) of diagonal Gaussians, summed over the action dimensions.
inline torch::Tensor gaussian_kl(const torch::Tensor& mu0, const torch::Tensor& ls0, const torch::Tensor& mu1,
                                 const torch::Tensor& ls1) {
  return (ls1 - ls0 + ((2 * ls0).exp() + (mu0 - mu1).pow(2)) / (2 * (2 * ls1).exp()) - 0.5).sum(-1);
}

/// Reads the shape a network file records (throws std::runtime_error when it holds none).
inline ActorCriticShape read_shape(torch::serialize::InputArchive& ar) {
  torch::Tensor meta, chans, widths;
  ar.read("shape_meta", meta, true);
  ar.read("shape_grid_channels", chans, true);
  ar.read("shape_mlp", widths, true);
  if (meta.numel() != 7 && meta.numel() != 8)
    throw std::runtime_error("shape record has " + std::to_string(meta.numel()) + " entries, expected 7 or 8");
  ActorCriticShape s;
  auto m = meta.accessor<std::int64_t, 1>();
  s.state_dim = static_cast<int>(m[0]);
  s.grid_side = static_cast<int>(m[1]);
  s.blocks = static_cast<int>(m[2]);
  s.gru = static_cast<int>(m[3]);
  s.action_dim = static_cast<int>(m[4]);
  s.strided = m[5] != 0;
  s.planar = m[6] != 0;
  s.critic_inputs = meta.numel() > 7 ? static_cast<int>(m[7]) : 0;
  s.grid_channels.clear();
  for (std::int64_t i = 0; i < chans.numel(); ++i) s.grid_channels.push_back(static_cast<int>(chans[i].item<std::int64_t>()));
  s.mlp.clear();
  for (std::int64_t i = 0; i < widths.numel(); ++i) s.mlp.push_back(static_cast<int>(widths[i].item<std::int64_t>()));
  if (s.state_dim < 1 || s.state_dim > 100000 || s.grid_side < 0 || s.grid_side > 256 || s.gru < 1 || s.action_dim != 6 ||
      s.mlp.empty() || s.critic_inputs < 0 || s.critic_inputs > 100000)
    throw std::runtime_error("implausible shape record");
  return s;
}

}  // namespace apnav::learning
