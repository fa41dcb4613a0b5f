// The vectorised environment: N independent environments of one scenario, stepped together on a
// thread pool. Every env owns its world, vehicle state and plugin states; plugins are shared and
// immutable. Episode k always draws its world, start and goal from the same random stream
// (derived from the scenario seed and k alone), so episodes are reproducible whatever the thread
// count and paired across variants that share a world plugin.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "apnav/plugin/policy.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/rng.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/observation.hpp"
#include "apnav/sim/types.hpp"
#include "apnav/thread_pool.hpp"
#include "apnav/world.hpp"

namespace apnav {


/// Random streams of one episode; separate so that a plugin drawing more numbers in one stage does
/// not change what another stage sees.
enum class Stream : std::uint64_t { kWorld = 1, kVehicle = 2, kSensor = 3, kPolicy = 4 };
std::uint64_t stream_seed(std::uint64_t scenario_seed, std::uint64_t episode, Stream stream);

/// Where the camera looks against where the robot flies, over an episode: the angle between the
/// camera's optical axis and the velocity direction, at every control step flown at 0.2 m/s or
/// more (slower, the direction of flight is noise), in 10-degree bins.
struct CameraAxisStats {
  static constexpr int kBins = 18;
  static constexpr double kBinDeg = 10.0;
  static constexpr double kMinSpeed = 0.2;  ///< m/s
  static constexpr double kOffAxisDeg = 20.0;
  std::array<int, kBins> hist{};
  int steps = 0;
  int off_axis_steps = 0;  ///< more than kOffAxisDeg off
  double sum_deg = 0.0;
  void clear() { *this = CameraAxisStats{}; }
  /// Adds one step; `axis` is the optical axis, `velocity` the world velocity.
  void add(const Vec3& axis, const Vec3& velocity);
  /// Adds another episode's steps.
  void merge(const CameraAxisStats& other);
  [[nodiscard]] double mean_deg() const { return steps == 0 ? 0.0 : sum_deg / steps; }
  [[nodiscard]] double off_axis_share() const { return steps == 0 ? 0.0 : static_cast<double>(off_axis_steps) / steps; }
};

/// What the camera had shown of the point where a crash touched the world: was the obstacle's surface
/// there in some frame of the episode (inside the image, within the depth range, and not hidden behind
/// other geometry), and how long before the contact it was last. Judged from the ground truth (the
/// true camera poses and the world's geometry, no sensor noise).
struct CrashView {
  static constexpr double kSurfaceToleranceM = 0.1;  ///< a ray reaching this near the point sees it
  bool located = false;     ///< a crash whose contact FCL located (all others: nothing below is set)
  Vec3 contact_W = Vec3::Zero();
  double last_seen_s = -1;  ///< seconds from the last frame that showed the contact to the contact; -1: none did
  double off_axis_deg = 0;  ///< the last frame's optical axis against the direction from the camera to the contact
  /// The velocity at the contact against the contact's normal into the touched object: 0 flying
  /// straight at its surface, 90 grazing it, more moving away from it.
  double off_travel_deg = 0;
  /// What the robot's own map (the one its policy's grid is cut from) held at the contact, as it was
  /// at the last frame: LocalGrid::kOccupied if any voxel within one voxel of the contact was
  /// occupied, else kFree if any was free, else kUnknown; -1 without an own map. Odometry drift is
  /// not undone (a few centimetres in 10 s at the default drift).
  int own_map_state = -1;
  [[nodiscard]] bool seen() const { return last_seen_s >= 0; }
};

/// Whether a frame of `camera`'s intrinsics and range taken at T_W_C shows the world point p: p in the
/// image, within the depth range, and the first surface on the ray towards it within
/// CrashView::kSurfaceToleranceM of it (no hit at all counts: p lies just off the surface it touches).
[[nodiscard]] bool frame_shows_point(const DepthFrame& camera, const Pose& T_W_C, const RayScene& scene, const Vec3& p);

/// One finished episode.
struct EpisodeResult {
  std::uint64_t episode = 0;  ///< global episode index
  int env = 0;
  Outcome outcome = Outcome::kRunning;
  /// Ended by the time limit, not by a crash or an arrival (a time-out, or a success under the
  /// at_timeout rule): the episode was cut, not finished, so a learner bootstraps its value.
  bool truncated = false;
  int steps = 0;              ///< control steps taken
  int crash_substep = -1;     ///< physics substep (within the last control step) of the first contact
  double duration_s = 0.0;
  double path_length_m = 0.0;
  double final_goal_distance_m = 0.0;
  VehicleState final_state;   ///< vehicle state at the end (at the contact for crashes)
  double episode_return = 0.0;
  std::vector<double> term_sums;  ///< per reward term (VecEnv::reward_terms() order)
  double explored_fraction = 0.0; ///< ground-truth exploration at the end (0 without the plugin)
  /// The authors' measure at the end (apnav.mapping.reference_map; 0 without it)
  double explored_fraction_reference = 0.0;
  CameraAxisStats camera;          ///< empty without a camera
  CrashView crash_view;            ///< crashes with a camera only
};

/// Everything one environment holds.
struct Env {
  World world;
  EpisodeLayout layout;
  VehicleState vehicle;
  Command command;
  std::unique_ptr<PluginState> dynamics_state;
  std::unique_ptr<PluginState> controller_state;
  std::unique_ptr<RobotCollider> collider;
  Perception perception;
  std::unique_ptr<PluginState> actuator_state;
  std::vector<std::unique_ptr<PluginState>> sensor_states;
  std::vector<std::unique_ptr<PluginState>> mapper_states;
  Rng vehicle_rng;
  Rng sensor_rng;
  // Task bookkeeping.
  std::vector<std::unique_ptr<PluginState>> reward_states;
  std::vector<double> term_values;  ///< this step, per reward term
  std::vector<double> term_sums;    ///< this episode, per reward term
  double reward = 0.0;              ///< this step
  double episode_return = 0.0;
  std::array<double, 6> action{};       ///< this step's action in physical units
  std::array<double, 6> prev_action{};  ///< the previous step's
  double prev_goal_distance = 0.0;
  std::uint64_t episode = 0;
  int step = 0;
  bool active = true;          ///< false once the episode limit is reached
  Outcome outcome = Outcome::kRunning;  ///< of the last step
  int crash_substep = -1;
  double path_length = 0.0;
  CameraAxisStats camera;
  std::vector<Pose> frame_poses;  ///< the camera's optical frame at each frame of the episode (frame k at k control steps)
  CrashView crash_view;
};

class VecEnv {
 public:
  struct Options {
    int num_envs = 0;                   ///< 0: the scenario's env.num_envs
    int threads = -1;                   ///< -1: the scenario's env.threads
    std::int64_t episode_limit = -1;    ///< stop starting episodes at this index (-1: never)
    std::uint64_t first_episode = 0;    ///< reset() starts episodes from this index (a resumed run)
    /// Episode indices advance by this much (rank r of K data-parallel trainers: first r, stride K,
    /// so that no two ranks run the same episode).
    std::uint64_t episode_stride = 1;
    std::vector<std::uint64_t> episode_list;  ///< if set: run exactly these episodes, in this order
    /// Called for each finished episode, before its env starts the next one (the env still holds
    /// the finished episode's world and state).
    std::function<void(const Env&, const EpisodeResult&)> on_episode_end;
    bool check_collisions = true;       ///< false only for benchmarks and debugging
    /// Training: leave out the mapping plugins none of whose products (Mapper::writes) the reward
    /// terms, the observation or `extra_reads` read (RewardTerm::reads, Policy::reads). Episode
    /// results then report 0 for the measures they would have made (explored fractions).
    bool skip_unread_mappers = false;
    PerceptionProducts extra_reads = perception_product::kNone;  ///< e.g. an expert policy's reads
  };

  /// Binds the scenario's plugins to `robot`. Needs world, dynamics and controller slots; action
  /// filters are applied in order (none: the raw action is taken as physical units).
  VecEnv(const Scenario& scenario, const RobotModel& robot, Options options);
  VecEnv(const Scenario& scenario, const RobotModel& robot) : VecEnv(scenario, robot, Options{}) {}
  ~VecEnv();

  [[nodiscard]] int num_envs() const { return static_cast<int>(envs_.size()); }
  /// The mapping plugins Options::skip_unread_mappers left out (their config paths).
  [[nodiscard]] const std::vector<std::string>& skipped_mappers() const { return skipped_mappers_; }
  [[nodiscard]] int threads() const { return pool_.size(); }
  [[nodiscard]] double control_dt() const { return control_dt_; }
  [[nodiscard]] double physics_dt() const { return physics_dt_; }
  [[nodiscard]] int substeps() const { return substeps_; }

  /// Starts episodes first_episode, first_episode + stride, ... in envs 0..N-1.
  void reset();
  /// Advances every active env by one control step with `raw_actions` (num_envs x 6). Envs whose
  /// episode ends are reset to their next episode at the end of the step (results in finished()).
  void step(std::span<const float> raw_actions);
  /// Like step(), with physical commands (one per env) instead of raw actions: the action filters
  /// are skipped. For hosts whose commands come from elsewhere (apnav node sim).
  void step_commands(std::span<const Command> commands);

  [[nodiscard]] const Env& env(int i) const { return envs_.at(static_cast<std::size_t>(i)); }
  /// Episodes that ended during the last step(), in env order.
  [[nodiscard]] const std::vector<EpisodeResult>& finished() const { return finished_; }
  /// Per-env reward of the last step.
  [[nodiscard]] const std::vector<float>& rewards() const { return rewards_; }
  /// Names of the reward terms (scenario keys: "progress", "smoothness", ...).
  [[nodiscard]] const std::vector<std::string>& reward_terms() const { return reward_names_; }
  /// The observations after the last step() or reset(): for envs whose episode just ended, the
  /// first observation of their next episode.
  [[nodiscard]] ObservationBatch observations() const;
  [[nodiscard]] int state_dim() const { return state_dim_; }
  [[nodiscard]] int latent_dim() const { return latent_dim_; }
  /// The index the next episode to start will get.
  [[nodiscard]] std::uint64_t next_episode() const { return next_episode_; }
  /// True when the episode limit is reached and no env is active.
  [[nodiscard]] bool all_done() const;
  [[nodiscard]] const RobotModel& robot() const { return robot_; }
  [[nodiscard]] bool has_camera_actuator() const { return actuator_ != nullptr; }
  /// Seed for the policy's per-episode randomness in env `i` (depends on the episode alone).
  [[nodiscard]] std::uint64_t policy_seed(int i) const { return stream_seed(seed_, env(i).episode, Stream::kPolicy); }

 private:
  void reset_env(Env& e, std::uint64_t episode, bool active);
  /// The next episode to start, and whether there is one.
  std::pair<std::uint64_t, bool> take_episode();
  /// One env's control step: `given` if set, else the filters applied to `raw`.
  void step_env(Env& e, std::span<const float> raw, const Command* given);
  void view_crash(Env& e) const;
  /// Episode bookkeeping and resets after the envs have stepped.
  void finish_step();
  /// Renders the sensors and updates the maps from the env's current state.
  void perceive(Env& e);
  void compute_reward(Env& e, bool first_step);
  /// Encodes every env's depth frame and assembles the observation buffers (on demand: only when
  /// observations() is asked for after a step).
  void observe() const;

  const RobotModel& robot_;
  std::uint64_t seed_;
  WorldGenerator* world_gen_ = nullptr;
  Dynamics* dynamics_ = nullptr;
  Controller* controller_ = nullptr;
  CameraActuator* actuator_ = nullptr;
  std::vector<Sensor*> sensors_;
  std::vector<Mapper*> mappers_;
  std::vector<std::string> skipped_mappers_;  ///< their config paths (mapping.NAME)
  /// Every mapper in config order with its index in mappers_ (and Env::mapper_states), or -1 where
  /// it is left out and skip() stands in for update().
  std::vector<std::pair<Mapper*, int>> mapping_order_;
  std::vector<ActionFilter*> filters_;
  std::vector<RewardTerm*> reward_terms_;
  std::vector<std::string> reward_names_;
  DepthEncoder* encoder_ = nullptr;
  ObservationSettings obs_settings_;
  Options options_;
  double control_dt_ = 0.1;
  double physics_dt_ = 0.01;
  int substeps_ = 10;
  int max_steps_ = 100;
  double success_radius_ = 1.0;
  bool success_at_timeout_ = false;
  std::uint64_t next_episode_ = 0;
  std::vector<Env> envs_;
  std::vector<EpisodeResult> finished_;
  std::vector<float> rewards_;
  int latent_dim_ = 0;
  int state_dim_ = 0;
  mutable bool observed_ = false;
  mutable std::vector<float> obs_state_;
  mutable std::vector<std::uint8_t> obs_grid_;
  mutable std::vector<float> latents_;
  mutable std::vector<const DepthFrame*> frames_;
  mutable std::vector<PrivilegedView> privileged_;
  mutable std::vector<Rng> obs_rng_;  ///< observation noise, one stream per env
  mutable ThreadPool pool_;
};

/// The trajectory CSV (`apnav run --trajectory`, `apnav node sim --trajectory`): one row per env per
/// control step with the state after the step, the camera's angles and the step's command (physical
/// units). An env whose episode ended in the step gets that episode's last state (at the contact for
/// a crash) and its outcome, not the first state of the episode it was reset to.
class TrajectoryWriter {
 public:
  /// Writes the header. `name` (the file) is what a failed write's error names.
  explicit TrajectoryWriter(std::ostream& out, std::string name = "the trajectory file");
  TrajectoryWriter(const TrajectoryWriter&) = delete;  // the episode-end hook holds its address
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  /// Chains the writer into `options.on_episode_end`; call before the VecEnv is built from them.
  /// The writer must outlive that VecEnv.
  void attach(VecEnv::Options& options);
  /// After each step(): the rows of the active envs whose episode did not end in it. Throws
  /// apnav::Error naming the file once a write has failed (a full disk): no row is lost silently.
  void write_step(const VecEnv& env);
  /// Flushes; throws like write_step() if that fails.
  void finish();

 private:
  void write_row(int env_index, const Env& env);

  void check() const;

  std::ostream* out_;
  std::string name_;
  int step_ = 0;
  std::vector<char> ended_;  ///< per env: its row of this step was written at its episode's end
};

}  // namespace apnav
