// Int8 inference of the frozen DCE's convolutional trunk (private to apnav_learning): LibTorch's
// quantized operators on oneDNN's kernels (AVX-512 VNNI or AVX2 integer multiply-adds), weights per
// output channel, activations per tensor, their ranges calibrated once on synthetic depth images.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dce_vae.hpp"

namespace apnav::learning {

/// The instruction set oneDNN is held to (ONEDNN_MAX_CPU_ISA or DNNL_MAX_CPU_ISA, as to measure
/// another CPU's speed); "ALL" when neither is set.
[[nodiscard]] std::string onednn_isa_cap();

/// Whether LibTorch offers oneDNN's quantized engine here (Debian's LibTorch does; a build
/// without it has only QNNPACK's, written for ARM).
[[nodiscard]] bool int8_engine_available();

/// `n` depth images (n x 1 x 135 x 240, the encoder's input encoding: depth / 10 m, 1 no return,
/// -1 invalid) of the kinds the camera sees: floor and walls receding to no return, boxes at all
/// ranges with slanted faces, invalid patches, fully near and fully open views. Seeded, so that a
/// calibration, and every latent after it, is the same on every run and in every process.
[[nodiscard]] torch::Tensor synthetic_depth_images(int n, std::uint64_t seed);

/// The trunk in int8: its input and every activation quantized with the range the float trunk
/// showed on the calibration images (min and max, widened by a margin); the convolutions (oneDNN),
/// the residual sums (LibTorch) and the ELUs (a table of 256 values) on the quantized tensors; the
/// trunk's output dequantized for the float head.
class Int8TrunkOps final : public TrunkOps {
 public:
  /// Runs `vae`'s float trunk over `calibration` (n x 1 x 135 x 240) to fix the activations'
  /// ranges, then quantizes and packs the convolutions' weights. `vae` must outlive this.
  Int8TrunkOps(VaeNet& vae, const torch::Tensor& calibration);

  /// (mu, logvar) of x with the trunk in int8.
  std::pair<torch::Tensor, torch::Tensor> encode(const torch::Tensor& x);

  torch::Tensor conv(torch::nn::Conv2d& c, const torch::Tensor& x) override;
  torch::Tensor elu(const torch::Tensor& x) override;
  torch::Tensor add(const torch::Tensor& a, const torch::Tensor& b) override;
  torch::Tensor to_float(const torch::Tensor& x) override;

 private:
  struct Point {  // one operation's output: its observed range, then its quantization
    double lo = 0.0, hi = 0.0;
    double scale = 1.0;
    std::int64_t zero_point = 0;
    c10::IValue packed;  // convolutions: the prepacked int8 weights
    std::vector<std::uint8_t> table;  // ELUs: the output of each input value
    std::pair<double, std::int64_t> table_input{0.0, -1};  // the input quantization the table is for
  };
  std::size_t next();  // the index of the next operation's point (created while calibrating)

  VaeNet& vae_;
  std::vector<Point> points_;
  std::size_t at_ = 0;
  bool calibrating_ = true;
};

}  // namespace apnav::learning
