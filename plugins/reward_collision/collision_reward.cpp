// apnav.reward.collision: the crash penalty and an optional success bonus.
//   paper:     crash_penalty is added on the crash step
//   reference: the crash step's whole reward is replaced by crash_penalty (an override that beats
//              the proximity override)
#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct CollisionConfig {
  std::string form = "paper";
  double crash_penalty = -2.0;
  double success_bonus = 0.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("form", form, "paper: added; reference: replaces the step's reward", one_of({"paper", "reference"}));
    a("crash_penalty", crash_penalty, "reward on a crash", at_most(0.0));
    a("success_bonus", success_bonus, "reward on the step that reaches the goal", at_least(0.0));
  }
};

class CollisionReward final : public RewardTerm {
 public:
  using Config = CollisionConfig;
  explicit CollisionReward(const Config& c) : c_(c), paper_(c.form == "paper") {}

  PerceptionProducts reads() const override { return perception_product::kNone; }

  RewardValue compute(PluginState* /*s*/, const RewardContext& x) const override {
    if (x.outcome == Outcome::kCrash) return {c_.crash_penalty, !paper_, 2};
    if (x.outcome == Outcome::kSuccess) return {c_.success_bonus, false, 0};
    return {0.0, false, 0};
  }

 private:
  Config c_;
  bool paper_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::CollisionReward, "apnav.reward.collision", "crash penalty and optional success bonus")
