#include "apnav/sim/vec_env.hpp"

#include <cmath>

#include "apnav/error.hpp"

namespace apnav {

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kRunning: return "running";
    case Outcome::kSuccess: return "success";
    case Outcome::kCrash: return "crash";
    case Outcome::kTimeout: return "timeout";
  }
  return "?";
}

std::uint64_t stream_seed(std::uint64_t scenario_seed, std::uint64_t episode, Stream stream) {
  return derive_seed(scenario_seed, episode, static_cast<std::uint64_t>(stream));
}

namespace {
template <class T>
T* require(const Scenario& s, const char* slot) {
  Plugin* p = s.find(slot);
  if (p == nullptr)
    throw ConfigError(std::string("scenario '") + s.spec().name + "' has no enabled '" + slot +
                      "' plugin, which the simulator needs");
  auto* typed = dynamic_cast<T*>(p);
  if (typed == nullptr) throw PluginError(std::string(slot) + ": plugin does not implement the expected interface");
  return typed;
}
}  // namespace

VecEnv::VecEnv(const Scenario& scenario, const RobotModel& robot, Options options)
    : robot_(robot),
      seed_(scenario.spec().seed),
      options_(options),
      pool_(options.threads >= 0 ? options.threads : scenario.spec().env.threads) {
  world_gen_ = require<WorldGenerator>(scenario, "world");
  dynamics_ = require<Dynamics>(scenario, "dynamics");
  controller_ = require<Controller>(scenario, "controller");
  for (Plugin* p : scenario.enabled("action_filters")) filters_.push_back(dynamic_cast<ActionFilter*>(p));
  actuator_ = dynamic_cast<CameraActuator*>(scenario.find("camera_actuator"));
  for (Plugin* p : scenario.enabled("sensors")) sensors_.push_back(dynamic_cast<Sensor*>(p));
  for (Plugin* p : scenario.enabled("mapping")) mappers_.push_back(dynamic_cast<Mapper*>(p));
  if (!mappers_.empty() && sensors_.empty())
    throw ConfigError("scenario '" + scenario.spec().name + "': mapping plugins need a sensor to map from");
  dynamics_->bind(robot);
  controller_->bind(robot);
  if (actuator_ != nullptr) actuator_->bind(robot);
  for (Sensor* x : sensors_) x->bind(robot);
  for (Mapper* x : mappers_) x->bind(robot);
  for (ActionFilter* f : filters_) f->bind(robot);

  const EnvSettings& es = scenario.spec().env;
  substeps_ = es.physics_substeps;
  control_dt_ = 1.0 / es.control_rate_hz;
  physics_dt_ = control_dt_ / substeps_;
  max_steps_ = static_cast<int>(std::llround(es.episode_timeout_s / control_dt_));
  const int n = options.num_envs > 0 ? options.num_envs : es.num_envs;
  envs_.resize(static_cast<std::size_t>(n));
  for (auto& e : envs_) {
    e.dynamics_state = dynamics_->make_state();
    e.controller_state = controller_->make_state();
    e.collider = std::make_unique<RobotCollider>(robot);
    if (actuator_ != nullptr) e.actuator_state = actuator_->make_state();
    for (Sensor* x : sensors_) e.sensor_states.push_back(x->make_state());
    for (Mapper* x : mappers_) e.mapper_states.push_back(x->make_state());
  }
  reset();
}

VecEnv::~VecEnv() = default;

void VecEnv::reset() {
  next_episode_ = 0;
  finished_.clear();
  std::vector<std::uint64_t> episodes(envs_.size());
  for (auto& ep : episodes) ep = next_episode_++;
  pool_.parallel_for(num_envs(), [&](int i) { reset_env(envs_[static_cast<std::size_t>(i)], episodes[static_cast<std::size_t>(i)]); });
}

void VecEnv::reset_env(Env& e, std::uint64_t episode) {
  e.episode = episode;
  e.step = 0;
  e.path_length = 0.0;
  e.crash_substep = -1;
  e.outcome = Outcome::kRunning;
  e.active = options_.episode_limit < 0 || static_cast<std::int64_t>(episode) < options_.episode_limit;
  if (!e.active) return;
  // A static world is built once per env; a generated one per episode, from the world stream.
  if (world_gen_->varies_per_episode() || e.world.objects().empty()) {
    Rng world_rng(stream_seed(seed_, episode, Stream::kWorld));
    world_gen_->generate(world_rng, e.world, e.layout);
    e.world.finalize();
  }
  e.vehicle_rng.seed(stream_seed(seed_, episode, Stream::kVehicle));
  e.vehicle = VehicleState{};
  e.vehicle.position = e.layout.start;
  e.vehicle.attitude = quat_from_euler(0.0, 0.0, e.layout.start_yaw);
  dynamics_->reset(*e.dynamics_state, e.vehicle, e.vehicle_rng);
  controller_->reset(*e.controller_state, e.vehicle_rng);
  e.command = Command{};
  e.sensor_rng.seed(stream_seed(seed_, episode, Stream::kSensor));
  e.perception.gimbal = GimbalState{};
  if (actuator_ != nullptr) actuator_->reset(*e.actuator_state, e.perception.gimbal, e.sensor_rng);
  for (std::size_t k = 0; k < sensors_.size(); ++k) sensors_[k]->reset(*e.sensor_states[k], e.sensor_rng);
  const MappingContext mctx{&e.world, &e.layout, &e.vehicle};
  for (std::size_t k = 0; k < mappers_.size(); ++k) mappers_[k]->reset(*e.mapper_states[k], mctx, e.sensor_rng);
  perceive(e);  // the first observation of the episode
}

void VecEnv::perceive(Env& e) {
  if (sensors_.empty()) return;
  const SensorContext sctx{&e.world, &e.vehicle, &e.perception.gimbal};
  for (std::size_t k = 0; k < sensors_.size(); ++k) sensors_[k]->render(*e.sensor_states[k], sctx, e.perception, e.sensor_rng);
  const MappingContext mctx{&e.world, &e.layout, &e.vehicle};
  for (std::size_t k = 0; k < mappers_.size(); ++k)
    mappers_[k]->update(*e.mapper_states[k], mctx, e.perception, e.sensor_rng);
}

void VecEnv::step_env(Env& e, std::span<const float> raw) {
  e.outcome = Outcome::kRunning;
  if (!e.active) return;
  ActionContext ctx{&e.vehicle, &robot_, e.perception.gimbal.pitch, e.perception.gimbal.yaw};
  if (filters_.empty()) {
    e.command.velocity = Vec3(raw[0], raw[1], raw[2]);
    e.command.yaw_rate = raw[3];
    e.command.camera_pitch = raw[4];
    e.command.camera_yaw = raw[5];
  }
  for (const ActionFilter* f : filters_) f->apply(ctx, raw, e.command);

  const Vec3 start = e.vehicle.position;
  for (int s = 0; s < substeps_; ++s) {
    const Wrench w = controller_->compute(*e.controller_state, e.vehicle, e.command);
    dynamics_->step(*e.dynamics_state, e.vehicle, w, physics_dt_, e.vehicle_rng);
    if (options_.check_collisions && e.collider->collides(e.world, e.vehicle.pose())) {
      e.crash_substep = s;
      e.outcome = Outcome::kCrash;
      break;
    }
  }
  e.path_length += (e.vehicle.position - start).norm();
  ++e.step;
  if (e.outcome == Outcome::kCrash) return;
  if (actuator_ != nullptr)
    actuator_->step(*e.actuator_state, e.perception.gimbal, e.command.camera_pitch, e.command.camera_yaw, control_dt_);
  perceive(e);
  const double d = (e.layout.goal - e.vehicle.position).norm();
  const bool near = d < options_.termination.success_radius;
  const bool timeout = e.step >= max_steps_;
  if (options_.termination.success_at_timeout_only) {
    if (timeout) e.outcome = near ? Outcome::kSuccess : Outcome::kTimeout;
  } else if (near) {
    e.outcome = Outcome::kSuccess;
  } else if (timeout) {
    e.outcome = Outcome::kTimeout;
  }
}

void VecEnv::step(std::span<const float> raw_actions) {
  if (raw_actions.size() != envs_.size() * 6)
    throw Error("VecEnv::step: expected " + std::to_string(envs_.size() * 6) + " action values, got " +
                std::to_string(raw_actions.size()));
  pool_.parallel_for(num_envs(), [&](int i) {
    step_env(envs_[static_cast<std::size_t>(i)], raw_actions.subspan(static_cast<std::size_t>(i) * 6, 6));
  });
  // Bookkeeping in env order keeps episode numbering independent of the thread count.
  finished_.clear();
  std::vector<std::pair<int, std::uint64_t>> to_reset;
  for (int i = 0; i < num_envs(); ++i) {
    Env& e = envs_[static_cast<std::size_t>(i)];
    if (!e.active || e.outcome == Outcome::kRunning) continue;
    EpisodeResult r;
    r.episode = e.episode;
    r.env = i;
    r.outcome = e.outcome;
    r.steps = e.step;
    r.crash_substep = e.crash_substep;
    r.duration_s = e.step * control_dt_;
    r.path_length_m = e.path_length;
    r.final_goal_distance_m = (e.layout.goal - e.vehicle.position).norm();
    r.final_state = e.vehicle;
    finished_.push_back(r);
    to_reset.emplace_back(i, next_episode_++);
  }
  pool_.parallel_for(static_cast<int>(to_reset.size()), [&](int k) {
    reset_env(envs_[static_cast<std::size_t>(to_reset[static_cast<std::size_t>(k)].first)],
              to_reset[static_cast<std::size_t>(k)].second);
  });
}

bool VecEnv::all_done() const {
  for (const auto& e : envs_)
    if (e.active) return false;
  return true;
}

}  // namespace apnav
