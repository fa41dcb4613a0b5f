// apnav.reward.smoothness: l_t, penalty on action changes (physical units: m/s, rad/s, rad).
//   paper:     -sum_k lambda_a[k] |a_k - a_prev_k|
//   reference: weight x sum_k magnitude (exp(-exponent (a_k - a_prev_k)^2) - 1)   (saturating)
#include <cmath>

#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct SmoothnessConfig {
  std::string form = "paper";
  std::array<double, 6> lambda_a = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
  double weight = 0.01;
  double magnitude = 0.25;
  double exponent = 5.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("form", form, "paper or reference", one_of({"paper", "reference"}));
    a("lambda_a", lambda_a, "paper: per-component weights [vx, vy, vz, yaw rate, cam pitch, cam yaw]", at_least(0.0));
    a("weight", weight, "reference: overall weight", at_least(0.0));
    a("magnitude", magnitude, "reference: per-component magnitude", at_least(0.0));
    a("exponent", exponent, "reference: per-component exponent", at_least(0.0));
  }
};

class SmoothnessReward final : public RewardTerm {
 public:
  using Config = SmoothnessConfig;
  explicit SmoothnessReward(const Config& c) : c_(c), paper_(c.form == "paper") {}

  PerceptionProducts reads() const override { return perception_product::kNone; }

  RewardValue compute(PluginState* /*s*/, const RewardContext& x) const override {
    double r = 0.0;
    for (int k = 0; k < 6; ++k) {
      const double da = x.action[k] - x.previous_action[k];
      if (paper_) r -= c_.lambda_a[k] * std::abs(da);
      else r += c_.weight * c_.magnitude * (std::exp(-c_.exponent * da * da) - 1.0);
    }
    return {r, false, 0};
  }

 private:
  Config c_;
  bool paper_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::SmoothnessReward, "apnav.reward.smoothness", "l_t: penalty on action changes (paper or reference form)")
