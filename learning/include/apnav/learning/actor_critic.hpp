// The trained recurrent actor-critic for inference (deployment, evaluation): observations in,
// raw actions out, one GRU state per env. LibTorch stays behind this header.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "apnav/plugin/policy.hpp"

namespace apnav::learning {

class ActorCriticModel {
 public:
  /// Loads a policy file (policy.pt) or a training checkpoint (checkpoint_*.pt) written by
  /// `apnav train`. Throws apnav::Error naming the file when it is missing, corrupt or not one.
  ActorCriticModel(const std::filesystem::path& file, int threads);
  ~ActorCriticModel();
  ActorCriticModel(const ActorCriticModel&) = delete;
  ActorCriticModel& operator=(const ActorCriticModel&) = delete;

  [[nodiscard]] int state_dim() const;
  /// Cells of the local grid the network takes (0: a network without the grid encoder).
  [[nodiscard]] int grid_cells() const;
  [[nodiscard]] const std::filesystem::path& file() const;

  /// Sizes the recurrent states for `num_envs` envs (all zero).
  void configure(int num_envs);
  /// Zeroes env `env`'s recurrent state and seeds its action noise.
  void reset(int env, std::uint64_t seed);
  /// Writes num_envs x 6 raw actions: the Gaussian's mean (`sample` false) or a sample of it, clipped
  /// to [-1, 1]. Throws apnav::Error when the observation does not match the network's inputs.
  void act(const ObservationBatch& obs, std::span<float> actions, bool sample);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes to `out` a policy file whose weights and input/return statistics are the element-wise means
/// of those of `files` (policy files or checkpoints of one network shape, e.g. a run's snapshots):
/// weight averaging (Izmailov et al. 2018; Nikishin et al. 2018 for RL) finds the centre of the
/// region that late iterates of a run oscillate in. `out` is written atomically. Throws apnav::Error
/// naming the file when one is unreadable or of another shape.
void average_policies(const std::vector<std::filesystem::path>& files, const std::filesystem::path& out);

}  // namespace apnav::learning
