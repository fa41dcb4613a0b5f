#include "apnav/sim/vec_env.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ostream>

#include "apnav/error.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/memory.hpp"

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

TrajectoryWriter::TrajectoryWriter(std::ostream& out, std::string name) : out_(&out), name_(std::move(name)) {
  *out_ << "step,env,episode,x,y,z,qx,qy,qz,qw,vx,vy,vz,camera_pitch,camera_yaw,cmd_vx,cmd_vy,cmd_vz,cmd_yaw_rate,"
           "cmd_camera_pitch,cmd_camera_yaw,outcome\n";
}

void TrajectoryWriter::attach(VecEnv::Options& options) {
  auto next = std::move(options.on_episode_end);
  options.on_episode_end = [this, next = std::move(next)](const Env& e, const EpisodeResult& r) {
    write_row(r.env, e);
    if (ended_.size() <= static_cast<std::size_t>(r.env)) ended_.resize(static_cast<std::size_t>(r.env) + 1, 0);
    ended_[static_cast<std::size_t>(r.env)] = 1;
    if (next) next(e, r);
  };
}

void TrajectoryWriter::write_step(const VecEnv& env) {
  ended_.resize(static_cast<std::size_t>(env.num_envs()), 0);
  for (int i = 0; i < env.num_envs(); ++i) {
    if (ended_[static_cast<std::size_t>(i)] == 0 && env.env(i).active) write_row(i, env.env(i));
    ended_[static_cast<std::size_t>(i)] = 0;
  }
  check();
  ++step_;
}

void TrajectoryWriter::check() const {
  if (out_->fail())
    throw Error(fmt::format("{}: a write failed at control step {} (disk full?); the rows from there on are missing",
                            name_, step_));
}

void TrajectoryWriter::finish() {
  out_->flush();
  check();
}

void TrajectoryWriter::write_row(int env_index, const Env& e) {
  const auto& v = e.vehicle;
  const auto& g = e.perception.gimbal;
  const auto& a = e.action;
  *out_ << fmt::format(
      "{},{},{},{:.5f},{:.5f},{:.5f},{:.6f},{:.6f},{:.6f},{:.6f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},"
      "{:.5f},{:.5f},{:.5f},{}\n",
      step_, env_index, e.episode, v.position.x(), v.position.y(), v.position.z(), v.attitude.x(), v.attitude.y(),
      v.attitude.z(), v.attitude.w(), v.velocity.x(), v.velocity.y(), v.velocity.z(), g.pitch, g.yaw, a[0], a[1], a[2],
      a[3], a[4], a[5], outcome_name(e.outcome));
}

std::uint64_t stream_seed(std::uint64_t scenario_seed, std::uint64_t episode, Stream stream) {
  return derive_seed(scenario_seed, episode, static_cast<std::uint64_t>(stream));
}

VecEnv::VecEnv(const Scenario& scenario, const RobotModel& robot, Options options)
    : robot_(robot),
      seed_(scenario.spec().seed),
      options_(options),
      pool_(options.threads >= 0 ? options.threads : scenario.spec().env.threads) {
  if (options_.episode_stride == 0) throw Error("VecEnv: episode_stride must be at least 1");
  world_gen_ = stage_plugin<WorldGenerator>(scenario, "world", "the simulator");
  dynamics_ = stage_plugin<Dynamics>(scenario, "dynamics", "the simulator");
  controller_ = stage_plugin<Controller>(scenario, "controller", "the simulator");
  filters_ = stage_plugins<ActionFilter>(scenario, "action_filters");
  actuator_ = stage_plugin<CameraActuator>(scenario, "camera_actuator");
  sensors_ = stage_plugins<Sensor>(scenario, "sensors");
  for (const auto& [key_path, term] : stage_entries<RewardTerm>(scenario, "rewards")) {
    reward_terms_.push_back(term);
    reward_names_.push_back(key_path.substr(std::string("rewards.").size()));
  }
  encoder_ = stage_plugin<DepthEncoder>(scenario, "encoder");
  obs_settings_ = scenario.spec().observation;
  PerceptionProducts read = options_.extra_reads | (obs_settings_.grid ? perception_product::kLocalGrid : 0u);
  for (const RewardTerm* r : reward_terms_) read |= r->reads();
  for (const ActionFilter* f : filters_) read |= f->reads();
  for (const auto& [key_path, m] : stage_entries<Mapper>(scenario, "mapping")) {
    if (options_.skip_unread_mappers && (m->writes() & read) == 0) {
      skipped_mappers_.push_back(key_path);
      mapping_order_.emplace_back(m, -1);
    } else {
      mapping_order_.emplace_back(m, static_cast<int>(mappers_.size()));
      mappers_.push_back(m);
    }
  }
  if (encoder_ != nullptr && sensors_.empty())
    throw ConfigError("scenario '" + scenario.spec().name + "': the encoder needs a depth sensor");
  if (!mappers_.empty() && sensors_.empty())
    throw ConfigError("scenario '" + scenario.spec().name + "': mapping plugins need a sensor to map from");
  dynamics_->bind(robot);
  controller_->bind(robot);
  if (actuator_ != nullptr) actuator_->bind(robot);
  for (Sensor* x : sensors_) x->bind(robot);
  {
    // One depth frame per env (Perception::depth): a second camera would overwrite the first, so it
    // is refused rather than half used.
    std::vector<std::string> cameras;
    DepthFrame probe;
    for (const auto& [key_path, sensor] : stage_entries<Sensor>(scenario, "sensors"))
      if (sensor->describe_frame(VehicleState{}, GimbalState{}, probe)) cameras.push_back(key_path);
    if (cameras.size() > 1)
      throw ConfigError("scenario '" + scenario.spec().name + "': " + cameras[0] + " and " + cameras[1] +
                        " are both depth cameras; apnav's perception holds one depth frame per robot (one camera: "
                        "disable the other with enabled: false)");
  }
  for (Mapper* x : mappers_) x->bind(robot);
  for (ActionFilter* f : filters_) f->bind(robot);

  const EnvSettings& es = scenario.spec().env;
  substeps_ = es.physics_substeps;
  control_dt_ = 1.0 / es.control_rate_hz;
  physics_dt_ = control_dt_ / substeps_;
  max_steps_ = static_cast<int>(std::llround(es.episode_timeout_s / control_dt_));
  success_radius_ = es.success_radius;
  success_at_timeout_ = es.success_rule == "at_timeout";
  const int n = options.num_envs > 0 ? options.num_envs : es.num_envs;
  envs_.resize(static_cast<std::size_t>(n));
  latent_dim_ = encoder_ != nullptr ? encoder_->latent_dim() : 0;
  state_dim_ = kStateBaseDim + latent_dim_;
  obs_state_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(state_dim_), 0.0f);
  if (obs_settings_.grid) obs_grid_.assign(static_cast<std::size_t>(n) * LocalGrid::kCells, 0);
  latents_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(latent_dim_), 0.0f);
  rewards_.assign(static_cast<std::size_t>(n), 0.0f);
  privileged_.resize(static_cast<std::size_t>(n));
  obs_rng_.resize(static_cast<std::size_t>(n));
  // The first env's states are measured and the rest projected from it, so that a count the machine
  // cannot hold is refused at once rather than by std::bad_alloc after minutes of allocating.
  const std::uint64_t resident_before = resident_bytes();
  for (std::size_t i = 0; i < envs_.size(); ++i) {
    Env& e = envs_[i];
    if (i == 1) {
      const std::uint64_t rest = (resident_bytes() - std::min(resident_before, resident_bytes())) *
                                 static_cast<std::uint64_t>(n - 1);
      require_memory(rest, fmt::format("{} envs of scenario '{}' (measured on the first)", n, scenario.spec().name),
                     "lower --envs or env.num_envs");
    }
    e.dynamics_state = dynamics_->make_state();
    e.controller_state = controller_->make_state();
    e.collider = std::make_unique<RobotCollider>(robot);
    if (actuator_ != nullptr) e.actuator_state = actuator_->make_state();
    for (Sensor* x : sensors_) e.sensor_states.push_back(x->make_state());
    for (Mapper* x : mappers_) e.mapper_states.push_back(x->make_state());
    for (RewardTerm* r : reward_terms_) e.reward_states.push_back(r->make_state());
    e.term_values.assign(reward_terms_.size(), 0.0);
    e.term_sums.assign(reward_terms_.size(), 0.0);
    e.frame_poses.reserve(static_cast<std::size_t>(max_steps_) + 1);
  }
  reset();
}

VecEnv::~VecEnv() = default;

std::pair<std::uint64_t, bool> VecEnv::take_episode() {
  const std::uint64_t k = next_episode_;
  next_episode_ += options_.episode_stride;
  if (!options_.episode_list.empty())
    return k < options_.episode_list.size() ? std::pair{options_.episode_list[k], true} : std::pair{k, false};
  return {k, options_.episode_limit < 0 || static_cast<std::int64_t>(k) < options_.episode_limit};
}

void VecEnv::reset() {
  next_episode_ = options_.first_episode;
  finished_.clear();
  std::vector<std::pair<std::uint64_t, bool>> episodes(envs_.size());
  for (auto& ep : episodes) ep = take_episode();
  pool_.parallel_for(num_envs(), [&](int i) {
    const auto& [k, active] = episodes[static_cast<std::size_t>(i)];
    reset_env(envs_[static_cast<std::size_t>(i)], k, active);
  });
  observed_ = false;
}

namespace {
double angle_deg(const Vec3& a, const Vec3& b) {
  const double n = a.norm() * b.norm();
  return n == 0.0 ? 0.0 : std::acos(std::clamp(a.dot(b) / n, -1.0, 1.0)) * 180.0 / kPi;
}
}  // namespace

void CameraAxisStats::add(const Vec3& axis, const Vec3& velocity) {
  if (!(velocity.norm() >= kMinSpeed)) return;
  const double deg = angle_deg(axis, velocity);
  ++steps;
  sum_deg += deg;
  off_axis_steps += deg > kOffAxisDeg ? 1 : 0;
  ++hist[static_cast<std::size_t>(std::clamp(static_cast<int>(deg / kBinDeg), 0, kBins - 1))];
}

void CameraAxisStats::merge(const CameraAxisStats& o) {
  for (std::size_t b = 0; b < hist.size(); ++b) hist[b] += o.hist[b];
  steps += o.steps;
  off_axis_steps += o.off_axis_steps;
  sum_deg += o.sum_deg;
}

void VecEnv::reset_env(Env& e, std::uint64_t episode, bool active) {
  e.episode = episode;
  e.step = 0;
  e.path_length = 0.0;
  e.camera.clear();
  e.frame_poses.clear();
  e.crash_view = CrashView{};
  e.crash_substep = -1;
  e.outcome = Outcome::kRunning;
  e.active = active;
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
  e.action.fill(0.0);
  e.prev_action.fill(0.0);
  e.reward = 0.0;
  e.episode_return = 0.0;
  std::fill(e.term_sums.begin(), e.term_sums.end(), 0.0);
  std::fill(e.term_values.begin(), e.term_values.end(), 0.0);
  for (std::size_t k = 0; k < reward_terms_.size(); ++k) reward_terms_[k]->reset(e.reward_states[k].get());
  e.prev_goal_distance = (e.layout.goal - e.vehicle.position).norm();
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
  e.frame_poses.push_back(e.perception.depth.T_W_C);
  const MappingContext mctx{&e.world, &e.layout, &e.vehicle};
  for (const auto& [m, k] : mapping_order_)
    if (k >= 0)
      m->update(*e.mapper_states[static_cast<std::size_t>(k)], mctx, e.perception, e.sensor_rng);
    else
      m->skip(mctx, e.sensor_rng);
}

bool frame_shows_point(const DepthFrame& camera, const Pose& T_W_C, const RayScene& scene, const Vec3& p) {
  const Vec3 p_C = T_W_C.inverse() * p;
  if (p_C.z() < camera.min_range || p_C.z() > camera.max_range) return false;
  const double u = camera.fx * p_C.x() / p_C.z() + camera.cx, v = camera.fy * p_C.y() / p_C.z() + camera.cy;
  if (u < 0.0 || u >= camera.width || v < 0.0 || v >= camera.height) return false;
  const Vec3 ray = p - T_W_C.translation();
  const double distance = ray.norm();
  const float t = scene.intersect1(T_W_C.translation().cast<float>(), ray.cast<float>(), 1.0f);
  return !(t * distance < distance - CrashView::kSurfaceToleranceM);
}

void VecEnv::view_crash(Env& e) const {
  CrashView& v = e.crash_view;
  const auto contact = e.collider->contact(e.world, e.vehicle.pose());
  if (!contact || e.frame_poses.empty()) return;
  v.located = true;
  v.contact_W = contact->point_W;
  // This step's frames are 0 .. step; the contact came crash_substep + 1 substeps into the step after the last.
  const double contact_s = static_cast<double>(e.frame_poses.size() - 1) * control_dt_ + (e.crash_substep + 1) * physics_dt_;
  for (std::size_t k = e.frame_poses.size(); k-- > 0;)
    if (frame_shows_point(e.perception.depth, e.frame_poses[k], e.world.ray_scene(), v.contact_W)) {
      v.last_seen_s = contact_s - static_cast<double>(k) * control_dt_;
      break;
    }
  if (const RollingVoxelMap* map = e.perception.own_map) {
    const Eigen::Vector3i c = map->cell_of(v.contact_W);
    v.own_map_state = LocalGrid::kUnknown;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          v.own_map_state = std::max<int>(v.own_map_state, map->state(c + Eigen::Vector3i(dx, dy, dz)));
  }
  const Pose& last = e.frame_poses.back();
  v.off_axis_deg = angle_deg(last.linear() * Vec3::UnitZ(), v.contact_W - last.translation());
  v.off_travel_deg = angle_deg(e.vehicle.velocity, contact->normal_W);
}

void VecEnv::step_env(Env& e, std::span<const float> raw, const Command* given) {
  e.outcome = Outcome::kRunning;
  if (!e.active) return;
  if (given != nullptr) {
    e.command = *given;
  } else {
    const ActionContext ctx{&e.vehicle, &robot_, e.perception.gimbal.pitch, e.perception.gimbal.yaw, &e.perception};
    apply_action_filters(filters_, ctx, raw, e.command);
  }

  const Vec3 start = e.vehicle.position;
  for (int s = 0; s < substeps_; ++s) {
    const Wrench w = controller_->compute(*e.controller_state, e.vehicle, e.command);
    dynamics_->step(*e.dynamics_state, e.vehicle, w, physics_dt_, e.vehicle_rng);
    if (options_.check_collisions && e.collider->collides(e.world, e.vehicle.pose())) {
      e.crash_substep = s;
      e.outcome = Outcome::kCrash;
      if (!sensors_.empty()) view_crash(e);
      break;
    }
  }
  e.path_length += (e.vehicle.position - start).norm();
  ++e.step;
  e.action = e.command.as_array();
  if (e.outcome == Outcome::kCrash) {
    e.perception.exploration.new_voxels = 0;  // nothing was seen on the way into the obstacle
    e.perception.exploration_reference.new_voxels = 0;
  } else {
    if (actuator_ != nullptr)
      actuator_->step(*e.actuator_state, e.perception.gimbal, e.command.camera_pitch, e.command.camera_yaw, control_dt_);
    perceive(e);
    if (!sensors_.empty()) e.camera.add(e.perception.depth.T_W_C.linear() * Vec3::UnitZ(), e.vehicle.velocity);
    // The labels exclude each other: crash first, then success, then timeout.
    const double d = (e.layout.goal - e.vehicle.position).norm();
    const bool near = d < success_radius_;
    const bool timeout = e.step >= max_steps_;
    if (success_at_timeout_) {
      if (timeout) e.outcome = near ? Outcome::kSuccess : Outcome::kTimeout;
    } else if (near) {
      e.outcome = Outcome::kSuccess;
    } else if (timeout) {
      e.outcome = Outcome::kTimeout;
    }
  }
  compute_reward(e, e.step == 1);
  e.prev_action = e.action;
}

void VecEnv::compute_reward(Env& e, bool first_step) {
  RewardContext ctx;
  ctx.vehicle = &e.vehicle;
  ctx.layout = &e.layout;
  ctx.perception = &e.perception;
  ctx.goal_distance = (e.layout.goal - e.vehicle.position).norm();
  ctx.previous_goal_distance = e.prev_goal_distance;
  ctx.first_step = first_step;
  ctx.action = e.action;
  ctx.previous_action = e.prev_action;
  ctx.outcome = e.outcome;
  ctx.step = e.step;
  double total = 0.0;
  bool overridden = false;
  RewardValue winner;
  for (std::size_t k = 0; k < reward_terms_.size(); ++k) {
    const RewardValue v = reward_terms_[k]->compute(e.reward_states[k].get(), ctx);
    e.term_values[k] = v.value;
    e.term_sums[k] += v.value;
    if (!v.overrides) {
      total += v.value;
    } else if (!overridden || v.priority > winner.priority) {
      winner = v;
      overridden = true;
    }
  }
  e.reward = overridden ? winner.value : total;
  e.episode_return += e.reward;
  e.prev_goal_distance = ctx.goal_distance;
}

void VecEnv::step(std::span<const float> raw_actions) {
  constexpr auto kDim = static_cast<std::size_t>(kActionDim);
  if (raw_actions.size() != envs_.size() * kDim)
    throw Error("VecEnv::step: expected " + std::to_string(envs_.size() * kDim) + " action values, got " +
                std::to_string(raw_actions.size()));
  pool_.parallel_for(num_envs(), [&](int i) {
    step_env(envs_[static_cast<std::size_t>(i)], raw_actions.subspan(static_cast<std::size_t>(i) * kDim, kDim), nullptr);
  });
  finish_step();
}

void VecEnv::step_commands(std::span<const Command> commands) {
  if (commands.size() != envs_.size())
    throw Error("VecEnv::step_commands: expected " + std::to_string(envs_.size()) + " commands, got " +
                std::to_string(commands.size()));
  pool_.parallel_for(num_envs(), [&](int i) {
    step_env(envs_[static_cast<std::size_t>(i)], {}, &commands[static_cast<std::size_t>(i)]);
  });
  finish_step();
}

void VecEnv::finish_step() {
  // Bookkeeping in env order keeps episode numbering independent of the thread count.
  finished_.clear();
  std::vector<std::pair<int, std::pair<std::uint64_t, bool>>> to_reset;
  for (int i = 0; i < num_envs(); ++i) {
    Env& e = envs_[static_cast<std::size_t>(i)];
    rewards_[static_cast<std::size_t>(i)] = e.active ? static_cast<float>(e.reward) : 0.0f;
    if (!e.active || e.outcome == Outcome::kRunning) continue;
    EpisodeResult r;
    r.episode = e.episode;
    r.env = i;
    r.outcome = e.outcome;
    r.truncated = e.outcome == Outcome::kTimeout || (success_at_timeout_ && e.outcome == Outcome::kSuccess);
    r.steps = e.step;
    r.crash_substep = e.crash_substep;
    r.duration_s = e.step * control_dt_;
    r.path_length_m = e.path_length;
    r.final_goal_distance_m = (e.layout.goal - e.vehicle.position).norm();
    r.final_state = e.vehicle;
    r.episode_return = e.episode_return;
    r.term_sums = e.term_sums;
    r.explored_fraction = e.perception.has_exploration ? e.perception.exploration.explored_fraction() : 0.0;
    r.explored_fraction_reference =
        e.perception.has_exploration_reference ? e.perception.exploration_reference.explored_fraction() : 0.0;
    r.camera = e.camera;
    r.crash_view = e.crash_view;
    if (options_.on_episode_end) options_.on_episode_end(e, r);
    finished_.push_back(r);
    to_reset.emplace_back(i, take_episode());
  }
  pool_.parallel_for(static_cast<int>(to_reset.size()), [&](int k) {
    const auto& [env, next] = to_reset[static_cast<std::size_t>(k)];
    reset_env(envs_[static_cast<std::size_t>(env)], next.first, next.second);
  });
  observed_ = false;
}

void VecEnv::observe() const {
  observed_ = true;
  const int n = num_envs();
  if (encoder_ != nullptr) {
    frames_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) frames_[static_cast<std::size_t>(i)] = &envs_[static_cast<std::size_t>(i)].perception.depth;
    encoder_->encode(frames_, latents_);
  }
  pool_.parallel_for(n, [&](int i) {
    const Env& e = envs_[static_cast<std::size_t>(i)];
    privileged_[static_cast<std::size_t>(i)] = {&e.world, &e.layout, &e.vehicle, &e.perception.gimbal, e.episode, &e.perception};
    float* o = obs_state_.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(state_dim_);
    // Its own stream, seeded from the episode and the step: the noise does not depend on whether
    // or how often observations were asked for.
    Rng& rng = obs_rng_[static_cast<std::size_t>(i)];
    rng.seed(derive_seed(seed_, e.episode, static_cast<std::uint64_t>(Stream::kPolicy) + 16, static_cast<std::uint64_t>(e.step)));
    assemble_state(e.vehicle, e.layout.goal, e.perception.gimbal, e.prev_action,
                   std::span<const float>(latents_.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(latent_dim_),
                                          static_cast<std::size_t>(latent_dim_)),
                   ObservationNoise{&obs_settings_, &rng}, o);
    if (obs_settings_.grid)
      std::copy(e.perception.local_grid.cells.begin(), e.perception.local_grid.cells.end(),
                obs_grid_.begin() + static_cast<std::ptrdiff_t>(i) * LocalGrid::kCells);
  });
}

ObservationBatch VecEnv::observations() const {
  if (!observed_) observe();
  ObservationBatch b;
  b.num_envs = num_envs();
  b.state_dim = state_dim_;
  b.state = obs_state_.data();
  b.grid_cells = obs_settings_.grid ? LocalGrid::kCells : 0;
  b.grid = obs_settings_.grid ? obs_grid_.data() : nullptr;
  b.privileged = privileged_.data();
  return b;
}

bool VecEnv::all_done() const {
  for (const auto& e : envs_)
    if (e.active) return false;
  return true;
}

}  // namespace apnav
