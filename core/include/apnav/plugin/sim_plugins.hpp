// Interfaces of the simulation stages: world, dynamics, controller and action filters. Each method
// is const: a plugin holds configuration only, per-env state lives in the PluginState the host keeps.
#pragma once

#include <memory>
#include <span>

#include "apnav/plugin/plugin.hpp"
#include "apnav/rng.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/sim/perception.hpp"
#include "apnav/sim/types.hpp"
#include "apnav/world.hpp"

namespace apnav {

/// Builds the world of an episode: geometry, start, goal, bounds.
/// Inputs: the episode's RNG. Outputs: World (not finalized), EpisodeLayout.
class WorldGenerator : public Plugin {
 public:
  static constexpr const char* kKind = "world";
  ~WorldGenerator() override;
  /// False when every episode has the same geometry (mesh worlds): the host then builds it once.
  [[nodiscard]] virtual bool varies_per_episode() const = 0;
  virtual void generate(Rng& rng, World& world, EpisodeLayout& layout) const = 0;
};

/// Rigid-body dynamics with its actuators (allocation, motors, drag, disturbances).
/// Inputs: the controller's wrench command. Outputs: the next VehicleState.
class Dynamics : public Plugin {
 public:
  static constexpr const char* kKind = "dynamics";
  ~Dynamics() override;
  /// Reads mass, inertia and rotor layout from the robot. Called once before any episode.
  virtual void bind(const RobotModel& robot) = 0;
  [[nodiscard]] virtual std::unique_ptr<PluginState> make_state() const = 0;
  /// Starts an episode: randomises per-episode parameters and the initial velocities.
  virtual void reset(PluginState& state, VehicleState& vehicle, Rng& rng) const = 0;
  /// Advances one physics step of `dt` seconds under the commanded body wrench.
  virtual void step(PluginState& state, VehicleState& vehicle, const Wrench& command, double dt, Rng& rng) const = 0;
  /// Last applied total rotor thrust (N), for logs and tests.
  [[nodiscard]] virtual double total_thrust(const PluginState& state) const = 0;
};

/// Low-level velocity controller (runs every physics step).
/// Inputs: VehicleState, Command (velocity in the vehicle frame, yaw rate). Outputs: body Wrench.
class Controller : public Plugin {
 public:
  static constexpr const char* kKind = "controller";
  ~Controller() override;
  virtual void bind(const RobotModel& robot) = 0;
  [[nodiscard]] virtual std::unique_ptr<PluginState> make_state() const = 0;
  /// Starts an episode: draws this episode's gains.
  virtual void reset(PluginState& state, Rng& rng) const = 0;
  [[nodiscard]] virtual Wrench compute(PluginState& state, const VehicleState& vehicle, const Command& command) const = 0;
};

/// What an action filter may look at.
struct ActionContext {
  const VehicleState* vehicle = nullptr;
  const RobotModel* robot = nullptr;
  double camera_pitch = 0.0;  ///< current (measured) camera angles, rad
  double camera_yaw = 0.0;
  /// What the policy observed this step (its local grid among it); null where no perception runs.
  const Perception* perception = nullptr;
};

/// Transforms the action on its way from the policy to the vehicle, in the order the scenario lists
/// them. The first filter receives the raw policy output in `raw` and writes `command`; later ones
/// refine `command`.
class ActionFilter : public Plugin {
 public:
  static constexpr const char* kKind = "action_filter";
  ~ActionFilter() override;
  virtual void bind(const RobotModel& robot) = 0;
  virtual void apply(const ActionContext& context, std::span<const float> raw, Command& command) const = 0;
  /// The perception products apply() reads from ActionContext::perception (a training run keeps
  /// the mappers that write them); none unless a filter says so.
  [[nodiscard]] virtual PerceptionProducts reads() const { return perception_product::kNone; }
};

/// Runs `filters` in order on the raw action (none: the raw action is taken as physical units).
void apply_action_filters(std::span<ActionFilter* const> filters, const ActionContext& context,
                          std::span<const float> raw, Command& command);

/// The camera gimbal's servos (runs once per control step).
/// Inputs: the commanded camera setpoints. Outputs: GimbalState.
class CameraActuator : public Plugin {
 public:
  static constexpr const char* kKind = "actuator";
  ~CameraActuator() override;
  virtual void bind(const RobotModel& robot) = 0;
  [[nodiscard]] virtual std::unique_ptr<PluginState> make_state() const = 0;
  /// Starts an episode: draws the servo constants and the initial angles.
  virtual void reset(PluginState& state, GimbalState& gimbal, Rng& rng) const = 0;
  virtual void step(PluginState& state, GimbalState& gimbal, double pitch_setpoint, double yaw_setpoint,
                    double dt) const = 0;
};

/// What a sensor sees when it renders.
struct SensorContext {
  const World* world = nullptr;
  const VehicleState* vehicle = nullptr;
  const GimbalState* gimbal = nullptr;
};

/// Renders observations of the world (runs once per control step, after the actuator).
/// Outputs: Perception::depth.
class Sensor : public Plugin {
 public:
  static constexpr const char* kKind = "sensor";
  ~Sensor() override;
  virtual void bind(const RobotModel& robot) = 0;
  [[nodiscard]] virtual std::unique_ptr<PluginState> make_state() const = 0;
  /// Starts an episode: draws the mount perturbation.
  virtual void reset(PluginState& state, Rng& rng) const = 0;
  virtual void render(PluginState& state, const SensorContext& context, Perception& out, Rng& rng) const = 0;
  /// For hosts fed by a real camera (apnav node policy): fills `out`'s size, intrinsics, ranges and
  /// optical pose (nominal mount) for `vehicle` and `gimbal`, leaving the pixels to the host.
  /// False when the sensor is not a depth camera.
  virtual bool describe_frame(const VehicleState& /*vehicle*/, const GimbalState& /*gimbal*/, DepthFrame& /*out*/) const {
    return false;
  }
};

/// What a mapping plugin may use.
struct MappingContext {
  const World* world = nullptr;
  const EpisodeLayout* layout = nullptr;
  const VehicleState* vehicle = nullptr;  ///< ground truth, or the robot's odometry (measured_odometry)
  /// True on a robot (apnav node policy): `vehicle` is measured odometry, world and layout are
  /// null, and plugins add no simulated odometry error.
  bool measured_odometry = false;
};

/// Builds maps from the depth frames (runs after the sensors, in scenario order).
/// Inputs: Perception::depth. Outputs: Perception::local_grid and/or Perception::exploration.
class Mapper : public Plugin {
 public:
  static constexpr const char* kKind = "mapping";
  ~Mapper() override;
  virtual void bind(const RobotModel& robot) = 0;
  [[nodiscard]] virtual std::unique_ptr<PluginState> make_state() const = 0;
  /// Starts an episode in `context`'s world.
  virtual void reset(PluginState& state, const MappingContext& context, Rng& rng) const = 0;
  virtual void update(PluginState& state, const MappingContext& context, Perception& io, Rng& rng) const = 0;
  /// True for privileged mappers that read the simulated world (left out on a robot).
  [[nodiscard]] virtual bool needs_world() const { return false; }
  /// The Perception fields update() writes (perception_product bits). A mapper nothing reads is
  /// left out (VecEnv::Options::skip_unread_mappers): skip() is called instead of update().
  [[nodiscard]] virtual PerceptionProducts writes() const { return perception_product::kAll; }
  /// In place of update() when the mapper is left out (it then has no state, and neither bind()
  /// nor reset() is called): draws from `rng` as many numbers as update() would, so that leaving it
  /// out changes no other stage's random numbers. The default draws nothing: right for a mapper
  /// whose update() draws nothing. Nothing stands in for reset(), so reset() must draw nothing.
  virtual void skip(const MappingContext& /*context*/, Rng& /*rng*/) const {}
};

}  // namespace apnav
