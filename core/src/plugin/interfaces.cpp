// Out-of-line destructors of the plugin interfaces: they anchor each interface's type_info in
// libapnav_core, so the host's dynamic_cast recognises objects created inside plugin libraries.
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
CameraActuator::~CameraActuator() = default;
Sensor::~Sensor() = default;
Mapper::~Mapper() = default;
RewardTerm::~RewardTerm() = default;
DepthEncoder::~DepthEncoder() = default;
}  // namespace apnav
