// apnav.policy.random: independent uniform actions, seeded per episode so runs are reproducible.
#include <array>
#include <random>
#include <vector>

#include "apnav/plugin/policy.hpp"

namespace apnav::plugins {

struct RandomPolicyConfig {
  double scale = 1.0;
  int hold_steps = 1;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("scale", scale, "actions are uniform in [-scale, scale] before the action filters", between(0.0, 1.0));
    a("hold_steps", hold_steps, "control steps each random action is held", between(1, 10000));
  }
};

class RandomPolicy final : public Policy {
 public:
  using Config = RandomPolicyConfig;
  explicit RandomPolicy(const Config& config) : config_(config) {}

  void configure(int num_envs) override {
    envs_.assign(static_cast<std::size_t>(num_envs), EnvState{});
  }
  void reset(int env, std::uint64_t seed) override {
    auto& e = envs_.at(static_cast<std::size_t>(env));
    e.rng.seed(seed);
    e.steps_left = 0;
  }
  PerceptionProducts reads() const override { return perception_product::kNone; }
  void act(const ObservationBatch& obs, std::span<float> actions) override {
    std::uniform_real_distribution<float> u(static_cast<float>(-config_.scale), static_cast<float>(config_.scale));
    for (int i = 0; i < obs.num_envs; ++i) {
      auto& e = envs_.at(static_cast<std::size_t>(i));
      if (e.steps_left <= 0) {
        for (float& a : e.held) a = u(e.rng);
        e.steps_left = config_.hold_steps;
      }
      --e.steps_left;
      for (int k = 0; k < kActionDim; ++k) actions[static_cast<std::size_t>(i * kActionDim + k)] = e.held[static_cast<std::size_t>(k)];
    }
  }

 private:
  struct EnvState {
    std::mt19937_64 rng{0};
    int steps_left = 0;
    std::array<float, kActionDim> held{};
  };
  Config config_;
  std::vector<EnvState> envs_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::RandomPolicy, "apnav.policy.random",
             "uniform random actions, reproducible per episode seed")
