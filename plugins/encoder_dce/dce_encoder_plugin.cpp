// apnav.encoder.dce: the trained Deep Collision Encoder as the observation's depth latent
// (weights from `apnav dce train`). Batched over all envs in one LibTorch call per step.
#include <vector>

#include "apnav/error.hpp"
#include "apnav/learning/dce_encoder.hpp"
#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct DceEncoderConfig {
  std::filesystem::path weights;
  std::string latent = "mean";
  std::uint64_t seed = 0;
  int threads = 0;
  std::string precision = "float32";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("weights", weights, "dce_vae.pt written by apnav dce train", required, file_path);
    a("latent", latent, "mean: mu; sample: mu + sigma * eps (the reference)", one_of({"mean", "sample"}));
    a("seed", seed, "seed of the sampled latents");
    a("threads", threads, "LibTorch threads (0: leave LibTorch's default)", between(0, 1024));
    a("precision", precision,
      "float32; bfloat16: the frozen encoder's weights and activations in bfloat16 (needs AVX-512 BF16; "
      "latents within about 1 % of float32's); int8: its convolutions in 8-bit integers, calibrated at "
      "load (docs/DCE.md)",
      one_of({"float32", "bfloat16", "int8"}));
  }
  std::string validate() const {
    if (precision == "bfloat16" && !learning::cpu_has_bfloat16())
      return "precision: bfloat16 needs a CPU with AVX-512 BF16 (this one has none, so oneDNN would emulate it, "
             "slower than float32); use float32";
    if (precision == "int8" && !learning::int8_inference_available())
      return "precision: int8 needs LibTorch with oneDNN's quantized engine (this one has none); use float32";
    return {};
  }
  learning::DcePrecision arithmetic() const {
    if (precision == "bfloat16") return learning::DcePrecision::kBFloat16;
    if (precision == "int8") return learning::DcePrecision::kInt8;
    return learning::DcePrecision::kFloat32;
  }
};

class DceEncoderPlugin final : public DepthEncoder {
 public:
  using Config = DceEncoderConfig;
  explicit DceEncoderPlugin(const Config& c)
      : model_(loading_key("weights", [&] { return learning::DceEncoder(c.weights, c.latent == "sample", c.seed, c.threads,
                                                                      c.arithmetic()); })) {}

  int latent_dim() const override { return model_.latent_dim(); }

  void encode(std::span<const DepthFrame* const> frames, std::span<float> out) const override {
    constexpr std::size_t kPixels = 135 * 240;
    buffer_.resize(frames.size() * kPixels);  // kept between steps: no per-step allocation
    for (std::size_t n = 0; n < frames.size(); ++n) {
      const DepthFrame& f = *frames[n];
      if (f.width != 240 || f.height != 135)
        throw ConfigError("encoder: apnav.encoder.dce takes 240 x 135 depth images, the camera gives " +
                          std::to_string(f.width) + " x " + std::to_string(f.height));
      float* dst = buffer_.data() + n * kPixels;
      for (std::size_t i = 0; i < kPixels; ++i) dst[i] = f.normalized(i);
    }
    model_.encode(buffer_.data(), static_cast<int>(frames.size()), out.data());
  }

 private:
  mutable learning::DceEncoder model_;
  mutable std::vector<float> buffer_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::DceEncoderPlugin, "apnav.encoder.dce",
             "the trained Deep Collision Encoder (LibTorch): 64-D latent of the depth image")
