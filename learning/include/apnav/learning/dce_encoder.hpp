// A trained Deep Collision Encoder for inference: depth images in, 64-D latents out (batched).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace apnav::learning {

/// The arithmetic of the frozen encoder's inference. bfloat16: weights and activations in bfloat16
/// (oneDNN's AVX-512 BF16 kernels; 8 bits of mantissa), the latents returned in float. int8: the
/// convolutional trunk in 8-bit integers (oneDNN's quantized kernels; weights per output channel,
/// the input and activations per tensor with ranges calibrated at load on seeded synthetic depth
/// images), the fully connected head in float (docs/DCE.md).
enum class DcePrecision { kFloat32, kBFloat16, kInt8 };

/// Whether this CPU runs bfloat16 convolutions natively (AVX-512 BF16, and oneDNN not held below it by
/// ONEDNN_MAX_CPU_ISA); without it oneDNN emulates them, slower than float.
[[nodiscard]] bool cpu_has_bfloat16();
/// Whether this LibTorch has oneDNN's quantized engine, which int8 inference runs on.
[[nodiscard]] bool int8_inference_available();

class DceEncoder {
 public:
  /// Loads weights written by `apnav dce train` (dce_vae.pt). `sample`: z = mu + sigma * eps, as the
  /// reference does; otherwise mu. Throws apnav::Error naming the file when it is missing or does
  /// not hold this network's weights.
  DceEncoder(const std::filesystem::path& weights, bool sample, std::uint64_t seed, int threads,
             DcePrecision precision = DcePrecision::kFloat32);
  /// A network with freshly initialised weights (for benchmarks): "cpu" or "paper".
  static std::unique_ptr<DceEncoder> untrained(const std::string& architecture, std::uint64_t seed, int threads,
                                               DcePrecision precision = DcePrecision::kFloat32);
  ~DceEncoder();
  DceEncoder(const DceEncoder&) = delete;
  DceEncoder& operator=(const DceEncoder&) = delete;

  [[nodiscard]] int latent_dim() const;
  /// `images`: n x 135 x 240 in the reference encoding (-1 invalid, 1 no return, else depth / 10 m);
  /// writes n x latent_dim() values.
  void encode(const float* images, int n, float* latents);

 private:
  DceEncoder() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace apnav::learning
