// apnav.policy.hover: commands zero velocity, zero yaw rate and the camera's neutral pose.
#include <algorithm>

#include "apnav/plugin/policy.hpp"

namespace apnav::plugins {

class HoverPolicy final : public Policy {
 public:
  using Config = NoConfig;
  explicit HoverPolicy(const Config& /*config*/) {}

  void configure(int /*num_envs*/) override {}
  void reset(int /*env*/, std::uint64_t /*seed*/) override {}
  PerceptionProducts reads() const override { return perception_product::kNone; }
  void act(const ObservationBatch& /*obs*/, std::span<float> actions) override {
    std::fill(actions.begin(), actions.end(), 0.0f);
  }
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::HoverPolicy, "apnav.policy.hover",
             "holds position: zero velocity and yaw rate, camera centred")
