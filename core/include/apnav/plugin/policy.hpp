// Policy plugins: choose the raw 6-D action [vx, vy, vz, yaw_rate, cam_pitch, cam_yaw] in [-1, 1]
// (before the action filters) for a batch of environments.
#pragma once

#include <cstdint>
#include <span>

#include "apnav/plugin/plugin.hpp"
#include "apnav/sim/perception.hpp"

namespace apnav {

inline constexpr int kActionDim = 6;

struct EpisodeLayout;
struct VehicleState;
struct GimbalState;
struct Perception;
class World;

/// Ground truth about one env, for privileged policies (the expert); absent on a real robot.
struct PrivilegedView {
  const World* world = nullptr;
  const EpisodeLayout* layout = nullptr;
  const VehicleState* vehicle = nullptr;
  const GimbalState* gimbal = nullptr;
  std::uint64_t episode = 0;
  const Perception* perception = nullptr;  ///< the env's perception, privileged bookkeeping included
};

/// Observations of a batch of envs, row-major (layout in docs/OBSERVATIONS.md). `grid` is null for
/// variants without the local grid; `privileged` is null outside simulation.
struct ObservationBatch {
  int num_envs = 0;
  int state_dim = 0;
  const float* state = nullptr;             ///< num_envs x state_dim
  int grid_cells = 0;
  const std::uint8_t* grid = nullptr;       ///< num_envs x grid_cells: 0 unknown, 1 free, 2 occupied
  const PrivilegedView* privileged = nullptr;  ///< num_envs entries
};

class Policy : public Plugin {
 public:
  static constexpr const char* kKind = "policy";
  ~Policy() override;

  /// Sizes internal per-env state (recurrent state, RNGs) for `num_envs` environments.
  virtual void configure(int num_envs) = 0;
  /// Starts a new episode in env `env`; `seed` is that episode's seed.
  virtual void reset(int env, std::uint64_t seed) = 0;
  /// Writes num_envs x kActionDim raw actions.
  virtual void act(const ObservationBatch& obs, std::span<float> actions) = 0;
  /// The mapping products act() reads through obs.privileged[i].perception (perception_product bits;
  /// the observation's own grid is not one).
  [[nodiscard]] virtual PerceptionProducts reads() const { return perception_product::kAll; }
};

}  // namespace apnav
