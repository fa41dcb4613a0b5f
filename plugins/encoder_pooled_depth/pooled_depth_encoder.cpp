// apnav.encoder.pooled_depth: the depth code of the shipped policies (the trained Deep Collision
// Encoder's decoded images lose single obstacles: docs/DCE.md, docs/LEARNING.md). The normalised depth
// image (reference encoding: 1 far / no return, -1 invalid, else depth / max_range) is split into
// rows x cols blocks, and each latent entry is the block's nearest valid value (1 when the block has
// none): what is closest in each direction, the information a collision encoding keeps. 8 x 8 = 64
// values, the size of the paper's latent.
#include <algorithm>

#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct PooledDepthConfig {
  int rows = 8;
  int cols = 8;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("rows", rows, "blocks down the image", between(1, 135));
    a("cols", cols, "blocks across the image", between(1, 240));
  }
};

class PooledDepthEncoder final : public DepthEncoder {
 public:
  using Config = PooledDepthConfig;
  explicit PooledDepthEncoder(const Config& c) : c_(c) {}

  int latent_dim() const override { return c_.rows * c_.cols; }

  void encode(std::span<const DepthFrame* const> frames, std::span<float> out) const override {
    const int d = latent_dim();
    for (std::size_t n = 0; n < frames.size(); ++n) {
      const DepthFrame& f = *frames[n];
      float* z = out.data() + n * static_cast<std::size_t>(d);
      std::fill(z, z + d, 1.0f);
      for (int v = 0; v < f.height; ++v) {
        const int r = v * c_.rows / f.height;
        for (int u = 0; u < f.width; ++u) {
          const float x = f.normalized(static_cast<std::size_t>(v * f.width + u));
          if (x < 0.0f) continue;  // invalid pixels carry no distance
          float& cell = z[r * c_.cols + u * c_.cols / f.width];
          cell = std::min(cell, x);
        }
      }
    }
  }

 private:
  Config c_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::PooledDepthEncoder, "apnav.encoder.pooled_depth",
             "pooled depth code: nearest normalised depth in 8 x 8 image blocks (64 values); the shipped policies' encoder")
