#include "apnav/sim/onboard.hpp"

#include <algorithm>

#include "apnav/error.hpp"
#include "apnav/sim/observation.hpp"

namespace apnav {

OnboardPipeline::OnboardPipeline(const Scenario& scenario, const RobotModel& robot, Policy& policy)
    : robot_(robot), policy_(policy) {
  const std::string where = "scenario '" + scenario.spec().name + "'";
  const auto sensors = stage_plugins<Sensor>(scenario, "sensors");
  if (sensors.size() > 1) throw ConfigError(where + ": a robot node takes one depth camera; the scenario enables " +
                                            std::to_string(sensors.size()) + " sensors");
  if (!sensors.empty()) {
    sensor_ = sensors.front();
    sensor_->bind(robot);
    if (!sensor_->describe_frame(VehicleState{}, GimbalState{}, frame_))
      throw ConfigError(where + ": sensor plugin '" + sensor_->plugin_name() +
                        "' cannot describe a real camera's frame (it needs describe_frame)");
  }
  for (Mapper* m : stage_plugins<Mapper>(scenario, "mapping")) {
    if (m->needs_world()) continue;  // privileged bookkeeping: no world on a robot
    m->bind(robot);
    mappers_.push_back(m);
    mapper_states_.push_back(m->make_state());
  }
  for (ActionFilter* f : stage_plugins<ActionFilter>(scenario, "action_filters")) {
    f->bind(robot);
    filters_.push_back(f);
  }
  encoder_ = stage_plugin<DepthEncoder>(scenario, "encoder");
  if (encoder_ != nullptr && sensor_ == nullptr) throw ConfigError(where + ": the encoder needs a depth sensor");
  has_actuator_ = stage_plugin<CameraActuator>(scenario, "camera_actuator") != nullptr;
  grid_ = scenario.spec().observation.grid;
  control_dt_ = 1.0 / scenario.spec().env.control_rate_hz;
  success_radius_ = scenario.spec().env.success_radius;
  latent_.assign(static_cast<std::size_t>(encoder_ != nullptr ? encoder_->latent_dim() : 0), 0.0f);
  state_.assign(static_cast<std::size_t>(kStateBaseDim) + latent_.size(), 0.0f);
  policy_.configure(1);
  reset();
}

OnboardPipeline::~OnboardPipeline() = default;

void OnboardPipeline::reset(std::uint64_t seed) {
  const MappingContext ctx{nullptr, nullptr, nullptr, true};
  for (std::size_t k = 0; k < mappers_.size(); ++k) mappers_[k]->reset(*mapper_states_[k], ctx, rng_);
  perception_.local_grid.cells.fill(LocalGrid::kUnknown);
  perception_.has_local_grid = false;
  previous_action_.fill(0.0);
  command_ = Command{};
  rng_.seed(seed);
  policy_.reset(0, seed);
}

const Command& OnboardPipeline::step(const Inputs& in) {
  perception_.gimbal = in.gimbal;
  if (sensor_ != nullptr) {
    const std::size_t pixels = static_cast<std::size_t>(frame_.width) * static_cast<std::size_t>(frame_.height);
    if (in.depth.size() != pixels)
      throw Error("OnboardPipeline: the depth frame has " + std::to_string(in.depth.size()) + " pixels, the camera " +
                  std::to_string(frame_.width) + " x " + std::to_string(frame_.height));
    DepthFrame& f = perception_.depth;
    sensor_->describe_frame(in.vehicle, in.gimbal, f);
    f.metres.assign(in.depth.begin(), in.depth.end());
  }
  if (in.external_grid != nullptr) {
    perception_.local_grid = *in.external_grid;
    perception_.has_local_grid = true;
  } else {
    const MappingContext ctx{nullptr, nullptr, &in.vehicle, true};
    for (std::size_t k = 0; k < mappers_.size(); ++k) mappers_[k]->update(*mapper_states_[k], ctx, perception_, rng_);
  }
  if (encoder_ != nullptr) {
    const DepthFrame* frames[1] = {&perception_.depth};
    encoder_->encode(frames, latent_);
  }
  assemble_state(in.vehicle, in.goal, in.gimbal, previous_action_, latent_, ObservationNoise{}, state_.data());
  ObservationBatch obs;
  obs.num_envs = 1;
  obs.state_dim = static_cast<int>(state_.size());
  obs.state = state_.data();
  if (grid_) {
    obs.grid_cells = LocalGrid::kCells;
    obs.grid = perception_.local_grid.cells.data();
  }
  policy_.act(obs, raw_);
  const ActionContext actx{&in.vehicle, &robot_, in.gimbal.pitch, in.gimbal.yaw, &perception_};
  apply_action_filters(filters_, actx, raw_, command_);
  previous_action_ = command_.as_array();
  return command_;
}

}  // namespace apnav
