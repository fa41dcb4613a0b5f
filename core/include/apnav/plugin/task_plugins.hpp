// Interfaces of the task stages: reward terms and depth encoders.
#pragma once

#include <array>
#include <memory>
#include <span>

#include "apnav/plugin/plugin.hpp"
#include "apnav/sim/perception.hpp"
#include "apnav/sim/types.hpp"
#include "apnav/world.hpp"

namespace apnav {

enum class Outcome : std::uint8_t { kRunning = 0, kSuccess, kCrash, kTimeout };
const char* outcome_name(Outcome o);

/// Everything a reward term may use about one env's step.
struct RewardContext {
  const VehicleState* vehicle = nullptr;
  const EpisodeLayout* layout = nullptr;
  const Perception* perception = nullptr;  ///< after this step (local grid, exploration)
  double goal_distance = 0.0;              ///< after the step (m)
  double previous_goal_distance = 0.0;     ///< before the step (m)
  bool first_step = false;                 ///< the first step of an episode
  std::array<double, 6> action{};          ///< this step's action in physical units (after the filters)
  std::array<double, 6> previous_action{}; ///< the previous step's (zeros at an episode's start)
  Outcome outcome = Outcome::kRunning;     ///< how this step ended
  int step = 0;                            ///< control steps taken, this one included
};

/// A term's contribution. An overriding value replaces the whole reward of the step (the reference
/// implementation's proximity and crash rules); among several, the highest priority wins.
struct RewardValue {
  double value = 0.0;
  bool overrides = false;
  int priority = 0;
};

/// One term of the reward (runs once per control step). The reward is the sum of the terms, unless
/// a term overrides it.
class RewardTerm : public Plugin {
 public:
  static constexpr const char* kKind = "reward";
  ~RewardTerm() override;
  /// Per-env state, if the term needs memory across steps (nullptr if not).
  [[nodiscard]] virtual std::unique_ptr<PluginState> make_state() const { return nullptr; }
  virtual void reset(PluginState* /*state*/) const {}
  [[nodiscard]] virtual RewardValue compute(PluginState* state, const RewardContext& context) const = 0;
  /// The mapping products compute() reads from context.perception (perception_product bits).
  [[nodiscard]] virtual PerceptionProducts reads() const { return perception_product::kAll; }
};

/// Compresses depth frames into the latent vector the policy observes (batched over envs).
class DepthEncoder : public Plugin {
 public:
  static constexpr const char* kKind = "encoder";
  ~DepthEncoder() override;
  [[nodiscard]] virtual int latent_dim() const = 0;
  /// Writes frames.size() x latent_dim() values.
  virtual void encode(std::span<const DepthFrame* const> frames, std::span<float> latents) const = 0;
};

}  // namespace apnav
