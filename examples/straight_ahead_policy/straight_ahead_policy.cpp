// mylab.policy.straight_ahead: an example of a user plugin. It flies along the body x axis at a
// configurable fraction of the maximum speed and points the camera slightly down.
#include <apnav/plugin/policy.hpp>

namespace mylab {

struct StraightAheadConfig {
  double speed = 0.5;       // fraction of the maximum speed, before the action filters
  double camera_pitch = 0.2;  // fraction of the pitch limit; positive looks down
  template <class A>
  void describe(A& a) {
    using namespace apnav::config;
    a("speed", speed, "forward speed as a fraction of the maximum", between(0.0, 1.0));
    a("camera_pitch", camera_pitch, "camera pitch setpoint as a fraction of its limit", between(-1.0, 1.0));
  }
};

class StraightAheadPolicy final : public apnav::Policy {
 public:
  using Config = StraightAheadConfig;
  explicit StraightAheadPolicy(const Config& config) : config_(config) {}

  void configure(int /*num_envs*/) override {}
  void reset(int /*env*/, std::uint64_t /*seed*/) override {}
  void act(const apnav::ObservationBatch& obs, std::span<float> actions) override {
    for (int i = 0; i < obs.num_envs; ++i) {
      float* a = actions.data() + static_cast<std::size_t>(i) * apnav::kActionDim;
      a[0] = static_cast<float>(config_.speed);
      a[1] = a[2] = a[3] = 0.0f;
      a[4] = static_cast<float>(config_.camera_pitch);
      a[5] = 0.0f;
    }
  }

 private:
  Config config_;
};

}  // namespace mylab

APNAV_PLUGIN(mylab::StraightAheadPolicy, "mylab.policy.straight_ahead",
             "example out-of-tree plugin: fly straight ahead")
