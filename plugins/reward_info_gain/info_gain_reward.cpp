// apnav.reward.info_gain: n_t, reward for observing new ground-truth voxels, counted on apnav's
// bookkeeping (`map: ground_truth`, needs apnav.mapping.ground_truth) or on the authors' map over
// their fixed box (`map: reference`, needs apnav.mapping.reference_map).
//   paper:     lambda_g x (voxels first observed this step)
//   reference: scale x (change of the observed fraction of the map), one step late: the step is paid
//              what the previous step's frame revealed, and the first step of an episode is paid
//              the whole first frame
#include "apnav/error.hpp"
#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct InfoGainConfig {
  std::string form = "paper";
  double lambda_g = 100.0 / 597861.0;
  double scale = 100.0;
  std::string map = "ground_truth";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("form", form, "paper or reference", one_of({"paper", "reference"}));
    a("map", map,
      "whose count of new voxels: ground_truth (apnav.mapping.ground_truth, the environment's volume) or reference "
      "(apnav.mapping.reference_map, the authors' box and ranges)",
      one_of({"ground_truth", "reference"}));
    a("lambda_g", lambda_g, "paper: reward per newly observed voxel (default: the reference's 100 / 597,861 voxels)",
      at_least(0.0));
    a("scale", scale, "reference: reward per unit change of the observed fraction", at_least(0.0));
  }
};

class InfoGainReward final : public RewardTerm {
 public:
  using Config = InfoGainConfig;
  explicit InfoGainReward(const Config& c) : c_(c), paper_(c.form == "paper"), reference_map_(c.map == "reference") {}

  struct State final : PluginState {
    double pending_fraction = 0.0;  // what the last frame revealed, paid next step (reference form)
  };
  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(); }
  void reset(PluginState* s) const override { state_as<State>(*s).pending_fraction = 0.0; }

  PerceptionProducts reads() const override { return reference_map_ ? perception_product::kExplorationReference : perception_product::kExploration; }

  RewardValue compute(PluginState* ps, const RewardContext& x) const override {
    if (reference_map_ ? !x.perception->has_exploration_reference : !x.perception->has_exploration)
      throw ConfigError(reference_map_
                            ? "rewards: apnav.reward.info_gain with map: reference needs the apnav.mapping.reference_map mapping plugin"
                            : "rewards: apnav.reward.info_gain needs the apnav.mapping.ground_truth mapping plugin");
    const auto& e = reference_map_ ? x.perception->exploration_reference : x.perception->exploration;
    if (paper_) return {c_.lambda_g * static_cast<double>(e.new_voxels), false, 0};
    auto* s = &state_as<State>(*ps);
    const double total = e.total_voxels == 0 ? 1.0 : static_cast<double>(e.total_voxels);
    // The first step is paid the episode's first frame (taken at reset): everything observed
    // before this step's frame.
    const double pay = x.first_step ? static_cast<double>(e.observed_voxels - e.new_voxels) / total : s->pending_fraction;
    s->pending_fraction = static_cast<double>(e.new_voxels) / total;
    return {c_.scale * pay, false, 0};
  }

 private:
  Config c_;
  bool paper_;
  bool reference_map_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::InfoGainReward, "apnav.reward.info_gain",
             "n_t: reward for newly observed ground-truth voxels (paper or reference form)")
