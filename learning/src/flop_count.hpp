// Exact arithmetic of apnav's networks (private to apnav_learning): floating-point operations of
// each convolution and linear layer, a multiply-add counted as two, from the modules' own options
// and the sizes the forward passes give them. Element-wise work (activations, additions, pooling)
// is left out: it is a few per cent and not what a GEMM rate measures.
#pragma once

#include <torch/torch.h>

#include <array>
#include <variant>

#include "actor_critic_net.hpp"
#include "dce_vae.hpp"

namespace apnav::learning::flops {

/// Spatial size after a convolution or pooling along one axis.
inline int conv_out(int in, int k, int s, int p) { return (in + 2 * p - k) / s + 1; }

template <std::size_t D, class Options>
std::array<int, D> padding_of(const Options& o) {
  const auto& p = c10::get<torch::ExpandingArray<D>>(o.padding());
  std::array<int, D> r{};
  for (std::size_t i = 0; i < D; ++i) r[i] = static_cast<int>((*p)[i]);
  return r;
}

/// A convolution (2-D or 3-D) applied to `size` (spatial, per sample): its FLOPs per sample; `size`
/// becomes the output's.
template <std::size_t D, class Conv>
double conv(const Conv& m, std::array<int, D>& size) {
  const auto& o = m->options;
  const auto pad = padding_of<D>(o);
  double positions = 1, taps = 1;
  for (std::size_t i = 0; i < D; ++i) {
    size[i] = conv_out(size[i], static_cast<int>((*o.kernel_size())[i]), static_cast<int>((*o.stride())[i]), pad[i]);
    positions *= size[i];
    taps *= static_cast<double>((*o.kernel_size())[i]);
  }
  return 2.0 * positions * static_cast<double>(o.out_channels()) * static_cast<double>(o.in_channels() / o.groups()) * taps;
}

inline double linear(const torch::nn::Linear& m) {
  return 2.0 * static_cast<double>(m->options.in_features()) * static_cast<double>(m->options.out_features());
}

/// The DCE encoder's forward per image (the mean and log-variance heads included), as
/// VaeNet::encode runs it; `out` (optional) receives the last convolution's spatial size.
inline double dce_encoder(VaeNet& vae, std::array<int, 2>* out = nullptr) {
  double f = 0;
  if (auto* c = dynamic_cast<CpuVae*>(&vae)) {
    std::array<int, 2> s{135, 240};
    for (auto* m : {&c->c1, &c->c2, &c->c3, &c->c4, &c->c5}) f += conv<2>(*m, s);
    f += linear(c->fc) + linear(c->head);
    if (out) *out = s;
    return f;
  }
  auto& p = dynamic_cast<PaperVae&>(vae);
  std::array<int, 2> s{270, 480};  // after the bilinear resize to the paper's image
  f += conv<2>(p.conv0, s);
  f += conv<2>(p.conv0_1, s);
  const auto x0 = s;
  f += conv<2>(p.conv1_0, s);
  f += conv<2>(p.conv1_1, s);
  auto jump = x0;
  f += conv<2>(p.conv0_jump_2, jump);
  const auto x1 = s;
  f += conv<2>(p.conv2_0, s);
  f += conv<2>(p.conv2_1, s);
  jump = x1;
  f += conv<2>(p.conv1_jump_3, jump);
  f += conv<2>(p.conv3_0, s);
  f += linear(p.fc0) + linear(p.fc1);
  if (out) *out = s;
  return f;
}

/// The grid encoder's forward per sample (ActorCriticNetImpl::features' convolutions), and the
/// FLOPs of its first convolution (whose input gradient backpropagation does not compute).
inline double grid_encoder(ActorCriticNetImpl& net, double* first_conv = nullptr, int* out_side = nullptr) {
  const int side = net.shape.grid_side;
  double f = 0;
  bool first = true;
  auto add = [&](double x) {
    if (first && first_conv) *first_conv = x;
    first = false;
    f += x;
  };
  if (net.shape.planar) {
    std::array<int, 2> s{side, side};
    for (auto& st : net.stages2d) {
      add(conv<2>(st->conv, s));
      for (std::size_t b = 0; b < st->a.size(); ++b) {
        auto t = s;
        add(conv<2>(st->a[b], t));
        add(conv<2>(st->c[b], t));
      }
    }
    if (out_side) *out_side = s[0];
    return f;
  }
  std::array<int, 3> s{side, side, side};
  for (auto& st : net.stages) {
    add(conv<3>(st->conv, s));
    if (!st->strided_)
      for (int& x : s) x = conv_out(x, 3, 2, 1);  // max-pool 3, stride 2, padding 1
    for (std::size_t b = 0; b < st->a.size(); ++b) {
      auto t = s;
      add(conv<3>(st->a[b], t));
      add(conv<3>(st->c[b], t));
    }
  }
  if (out_side) *out_side = s[0];
  return f;
}

}  // namespace apnav::learning::flops
