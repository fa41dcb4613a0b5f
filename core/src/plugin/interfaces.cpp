// Out-of-line destructors of the plugin interfaces: they anchor each interface's type_info in
// libapnav_core, so the host's dynamic_cast recognises objects created inside plugin libraries.
// Also the one function every host uses to run the action filters.
#include "apnav/plugin/policy.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/plugin/task_plugins.hpp"

namespace apnav {
PluginState::~PluginState() = default;
Policy::~Policy() = default;
WorldGenerator::~WorldGenerator() = default;
Dynamics::~Dynamics() = default;
Controller::~Controller() = default;
ActionFilter::~ActionFilter() = default;

void apply_action_filters(std::span<ActionFilter* const> filters, const ActionContext& context,
                          std::span<const float> raw, Command& command) {
  if (filters.empty()) {
    command.velocity = Vec3(raw[0], raw[1], raw[2]);
    command.yaw_rate = raw[3];
    command.camera_pitch = raw[4];
    command.camera_yaw = raw[5];
  }
  for (const ActionFilter* f : filters) f->apply(context, raw, command);
}
CameraActuator::~CameraActuator() = default;
Sensor::~Sensor() = default;
Mapper::~Mapper() = default;
RewardTerm::~RewardTerm() = default;
DepthEncoder::~DepthEncoder() = default;
}  // namespace apnav
