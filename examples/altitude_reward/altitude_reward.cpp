// mylab.reward.altitude: an example reward term from outside apnav. It penalises flying far from a
// preferred height above the world's floor (the lower face of its bounds):
//   r = -weight * |z - (floor + height)|
#include <apnav/plugin/task_plugins.hpp>
#include <cmath>

namespace mylab {

struct AltitudeConfig {
  double height = 1.5;
  double weight = 0.1;
  template <class A>
  void describe(A& a) {
    using namespace apnav::config;
    a("height", height, "preferred height above the floor (m)", at_least(0.0));
    a("weight", weight, "penalty per metre away from it", at_least(0.0));
  }
};

class AltitudeReward final : public apnav::RewardTerm {
 public:
  using Config = AltitudeConfig;
  explicit AltitudeReward(const Config& c) : c_(c) {}

  apnav::RewardValue compute(apnav::PluginState* /*state*/, const apnav::RewardContext& x) const override {
    const double floor = x.layout->bounds.min().z();
    return {-c_.weight * std::abs(x.vehicle->position.z() - (floor + c_.height)), false, 0};
  }

 private:
  Config c_;
};

}  // namespace mylab

APNAV_PLUGIN(mylab::AltitudeReward, "mylab.reward.altitude", "example: keep a preferred height above the floor")
