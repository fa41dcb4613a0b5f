#include <algorithm>
#include <mutex>

#include "apnav/plugin/plugin.hpp"

namespace apnav {

Plugin::~Plugin() = default;

namespace {
std::vector<PluginKind>& kinds_table() {
  static std::vector<PluginKind> kinds = {
      {"world", "builds the environment: obstacles, bounds, start and goal"},
      {"dynamics", "integrates the vehicle's rigid-body state over the physics substeps"},
      {"controller", "turns velocity and yaw-rate commands into a body wrench"},
      {"actuator", "moves the camera gimbal toward its setpoints"},
      {"sensor", "renders observations of the world (depth images)"},
      {"mapping", "builds occupancy maps and exploration bookkeeping"},
      {"reward", "one term of the reward"},
      {"action_filter", "transforms the policy's raw action before it is applied"},
      {"encoder", "compresses depth images into the latent vector the policy observes"},
      {"policy", "chooses actions from observations"},
  };
  return kinds;
}
std::mutex& kinds_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

// A copy taken under the lock: register_plugin_kind may grow the table on another thread.
std::vector<PluginKind> plugin_kinds() {
  std::lock_guard lock(kinds_mutex());
  return kinds_table();
}

void register_plugin_kind(std::string name, std::string description) {
  std::lock_guard lock(kinds_mutex());
  auto& k = kinds_table();
  if (std::none_of(k.begin(), k.end(), [&](const PluginKind& x) { return x.name == name; }))
    k.push_back({std::move(name), std::move(description)});
}

bool is_plugin_kind(std::string_view name) {
  std::lock_guard lock(kinds_mutex());
  const auto& k = kinds_table();
  return std::any_of(k.begin(), k.end(), [&](const PluginKind& x) { return x.name == name; });
}

}  // namespace apnav
