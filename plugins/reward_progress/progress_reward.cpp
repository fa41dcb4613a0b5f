// apnav.reward.progress: r_t, reward for approaching the goal.
//   paper:     lambda_d (d_{t-1} - d_t) + lambda_e exp(-alpha d_t^2)
//   reference: (d_{t-1} - d_t) x (approach_weight if approaching else recede_weight)
//              + sum_k gauss_k.magnitude exp(-gauss_k.exponent d_t^2)
// The distance term is 0 on the first step of an episode (no previous distance).
#include <cmath>

#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct Gaussian {
  double magnitude = 5.0;
  double exponent = 1.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("magnitude", magnitude, "peak value at the goal", at_least(0.0));
    a("exponent", exponent, "exp(-exponent d^2)", at_least(0.0));
  }
};

struct ProgressConfig {
  std::string form = "paper";
  double lambda_d = 10.0;
  double lambda_e = 10.0;
  double alpha = 1.0;
  double approach_weight = 10.0;
  double recede_weight = 20.0;
  std::vector<Gaussian> gaussians = {{5.0, 1.0}, {5.0, 5.0}};
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("form", form, "paper: the paper's r_t; reference: the authors' code", one_of({"paper", "reference"}));
    a("lambda_d", lambda_d, "paper: weight of the distance decrease (per m)", at_least(0.0));
    a("lambda_e", lambda_e, "paper: weight of the goal Gaussian", at_least(0.0));
    a("alpha", alpha, "paper: width of the goal Gaussian (1/m^2)", at_least(0.0));
    a("approach_weight", approach_weight, "reference: weight of a distance decrease (per m)", at_least(0.0));
    a("recede_weight", recede_weight, "reference: weight of a distance increase (per m)", at_least(0.0));
    a("gaussians", gaussians, "reference: goal Gaussians");
  }
};

class ProgressReward final : public RewardTerm {
 public:
  using Config = ProgressConfig;
  explicit ProgressReward(const Config& c) : c_(c), paper_(c.form == "paper") {}

  PerceptionProducts reads() const override { return perception_product::kNone; }

  RewardValue compute(PluginState* /*s*/, const RewardContext& x) const override {
    const double d = x.goal_distance;
    const double delta = x.first_step ? 0.0 : x.previous_goal_distance - d;
    double r = 0.0;
    if (paper_) {
      r = c_.lambda_d * delta + c_.lambda_e * std::exp(-c_.alpha * d * d);
    } else {
      r = delta * (delta > 0 ? c_.approach_weight : c_.recede_weight);
      for (const auto& g : c_.gaussians) r += g.magnitude * std::exp(-g.exponent * d * d);
    }
    return {r, false, 0};
  }

 private:
  Config c_;
  bool paper_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ProgressReward, "apnav.reward.progress", "r_t: progress toward the goal (paper or reference form)")
