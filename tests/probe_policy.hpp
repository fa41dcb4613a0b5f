// A deterministic policy for tests of the hosts that run policies: its action is a fixed smooth
// function of the whole observation (state and grid), so two hosts that show it the same
// observation get the same action, and it keeps the last observation it saw for inspection.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "apnav/plugin/policy.hpp"

namespace apnav::test {

class ProbePolicy final : public Policy {
 public:
  void configure(int num_envs) override { resets.assign(static_cast<std::size_t>(num_envs), 0); }
  void reset(int env, std::uint64_t /*seed*/) override { ++resets.at(static_cast<std::size_t>(env)); }
  void act(const ObservationBatch& obs, std::span<float> actions) override {
    for (int i = 0; i < obs.num_envs; ++i) {
      const float* s = obs.state + static_cast<std::size_t>(i) * static_cast<std::size_t>(obs.state_dim);
      double occupied = 0;
      if (obs.grid != nullptr)
        for (int c = 0; c < obs.grid_cells; ++c) occupied += obs.grid[static_cast<std::size_t>(i) * obs.grid_cells + c] == 2;
      for (int k = 0; k < kActionDim; ++k) {
        double z = 0.2 + 0.01 * occupied / 100.0;
        for (int j = 0; j < obs.state_dim; ++j) z += std::sin(0.7 * (j + 1) * (k + 1)) * 0.3 * s[j];
        actions[static_cast<std::size_t>(i) * kActionDim + static_cast<std::size_t>(k)] = static_cast<float>(std::tanh(z));
      }
      if (i == 0) {
        last_state.assign(s, s + obs.state_dim);
        last_grid.assign(obs.grid, obs.grid == nullptr ? obs.grid : obs.grid + obs.grid_cells);
      }
    }
  }
  std::vector<int> resets;
  std::vector<float> last_state;
  std::vector<std::uint8_t> last_grid;
};

/// Scenario overrides that make a simulated robot's observations exactly what a host fed by its
/// published sensors reconstructs: no observation noise, no mount perturbation, no simulated
/// odometry drift (those are simulator-side effects a robot node cannot know).
inline std::vector<std::string> exact_observation_overrides() {
  return {"observation.position_noise=0",
          "observation.velocity_noise=0",
          "sensors.depth.mount_position_noise=0",
          "sensors.depth.mount_rotation_noise_deg=0",
          "mapping.local_map.odometry_drift.position_walk=0",
          "mapping.local_map.odometry_drift.yaw_walk=0"};
}

}  // namespace apnav::test
