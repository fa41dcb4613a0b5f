// The robot-side half of the simulation loop, for flying a trained policy on measured data (apnav
// node policy): the scenario's mapping plugins build the local grid from depth frames and odometry,
// its encoder makes the depth latent, the state vector is assembled exactly as in training (without
// the simulated observation noise), the policy acts, and the action filters turn its output into a
// physical Command. Plugins that read the simulated world (the ground-truth mapper) are left out.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "apnav/plugin/policy.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"

namespace apnav {

class OnboardPipeline {
 public:
  /// What the robot measured for one control step.
  struct Inputs {
    VehicleState vehicle;            ///< odometry: world-frame pose and velocity, body rates
    GimbalState gimbal;              ///< measured camera angles
    Vec3 goal = Vec3::Zero();        ///< world frame (the odometry's)
    std::span<const float> depth;    ///< depth_width() x depth_height() metres (DepthFrame conventions)
    const LocalGrid* external_grid = nullptr;  ///< an external mapper's grid instead of the own map
  };

  /// Binds the scenario's perception, encoder and filter plugins to `robot`; `policy` must outlive it.
  OnboardPipeline(const Scenario& scenario, const RobotModel& robot, Policy& policy);
  ~OnboardPipeline();
  OnboardPipeline(const OnboardPipeline&) = delete;
  OnboardPipeline& operator=(const OnboardPipeline&) = delete;

  /// Starts an episode (a new goal): clears the maps, the previous action and the policy's memory.
  void reset(std::uint64_t seed = 0);
  /// One control step; returns the command (physical units, after the action filters).
  const Command& step(const Inputs& inputs);

  [[nodiscard]] bool needs_depth() const { return sensor_ != nullptr; }
  [[nodiscard]] bool observes_grid() const { return grid_; }
  [[nodiscard]] bool maps_itself() const { return !mappers_.empty(); }
  [[nodiscard]] bool has_camera_actuator() const { return has_actuator_; }
  [[nodiscard]] int depth_width() const { return frame_.width; }
  [[nodiscard]] int depth_height() const { return frame_.height; }
  [[nodiscard]] double control_dt() const { return control_dt_; }
  [[nodiscard]] double success_radius() const { return success_radius_; }
  /// The perception of the last step (depth frame with its pose, local grid).
  [[nodiscard]] const Perception& perception() const { return perception_; }
  /// The raw policy output of the last step.
  [[nodiscard]] const std::array<float, kActionDim>& raw_action() const { return raw_; }

 private:
  const RobotModel& robot_;
  Policy& policy_;
  Sensor* sensor_ = nullptr;
  std::vector<Mapper*> mappers_;
  std::vector<std::unique_ptr<PluginState>> mapper_states_;
  std::vector<ActionFilter*> filters_;
  DepthEncoder* encoder_ = nullptr;
  bool grid_ = false;
  bool has_actuator_ = false;
  double control_dt_ = 0.1;
  double success_radius_ = 1.0;
  Perception perception_;
  DepthFrame frame_;                  ///< size and intrinsics of the scenario's camera
  std::vector<float> latent_, state_;
  std::array<double, 6> previous_action_{};
  std::array<float, kActionDim> raw_{};
  Command command_;
  Rng rng_;
};

}  // namespace apnav
