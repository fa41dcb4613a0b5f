// A scenario: the robot, the world and the plugin composition of one experiment, loaded from YAML
// (with `extends:` overlays and --set overrides), checked strictly and instantiated from the
// plugin registry.
#pragma once

#include <cmath>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "apnav/config/archive.hpp"
#include "apnav/config/node.hpp"
#include "apnav/error.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/stages.hpp"

namespace apnav {

/// Timing and batching of the vectorised environment.
struct EnvSettings {
  int num_envs = 16;
  int threads = 0;                  ///< 0 = one per core
  double control_rate_hz = 10.0;    ///< policy / camera / mapping rate
  int physics_substeps = 10;        ///< physics steps per control step (100 Hz at the defaults)
  double episode_timeout_s = 10.0;  ///< the paper's 10 s
  double success_radius = 1.0;
  std::string success_rule = "reach";

  template <class A>
  void describe(A& a) {
    using namespace config;
    a("success_radius", success_radius, "success: within this distance of the goal (m)", greater_than(0.0));
    a("success_rule", success_rule,
      "reach: the episode succeeds when the robot comes within success_radius (the paper); at_timeout: "
      "episodes run to the timeout and succeed if the robot is then within it (the reference)",
      one_of({"reach", "at_timeout"}));
    a("num_envs", num_envs, "environments stepped together", between(1, 65536));
    a("threads", threads, "worker threads; 0 = one per core (never more than the cores)", between(0, 1024));
    a("control_rate_hz", control_rate_hz, "control, camera and mapping rate", greater_than(0.0));
    a("physics_substeps", physics_substeps, "physics steps per control step", between(1, 1000));
    a("episode_timeout_s", episode_timeout_s, "episode length before a timeout", greater_than(0.0));
  }
  /// An episode of at most this many control steps (a step count must fit an int, and no episode
  /// of this task is near it).
  static constexpr double kMaxEpisodeSteps = 1e8;
  [[nodiscard]] std::string validate() const {
    const double steps = episode_timeout_s * control_rate_hz;
    if (!std::isfinite(control_rate_hz) || control_rate_hz > 1e5)
      return "control_rate_hz = " + std::to_string(control_rate_hz) + ": expected a finite rate of at most 100000 Hz";
    if (!std::isfinite(steps) || steps > kMaxEpisodeSteps)
      return "episode_timeout_s = " + std::to_string(episode_timeout_s) + " at control_rate_hz = " +
             std::to_string(control_rate_hz) + " is more than the 100,000,000 control steps an episode may have";
    return {};
  }
};

/// What the policy observes besides the vector state (docs/OBSERVATIONS.md).
struct ObservationSettings {
  bool grid = true;
  double position_noise = 0.1;
  double velocity_noise = 0.05;
  double attitude_noise = 0.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("grid", grid, "observe the 21^3 local occupancy grid (the +Grid variants)");
    a("position_noise", position_noise, "position error in the goal terms: U(-value, value) per axis (m); the paper: 0.1",
      at_least(0.0));
    a("velocity_noise", velocity_noise, "linear velocity error: U(-value, value) per axis (m/s); the paper: 0.05",
      at_least(0.0));
    a("attitude_noise", attitude_noise, "roll and pitch error: U(-value, value) (rad); the reference: 0.05",
      at_least(0.0));
  }
};

/// The typed top level of a scenario file. Plugin slots hold {plugin: name, enabled, config...}.
struct ScenarioSpec {
  std::string name = "unnamed";
  std::string description;
  std::uint64_t seed = 0;
  std::filesystem::path robot;
  EnvSettings env;
  std::optional<config::PluginRef> world;
  std::optional<config::PluginRef> dynamics;
  std::optional<config::PluginRef> controller;
  std::optional<config::PluginRef> camera_actuator;
  config::Named<config::PluginRef> sensors;
  config::Named<config::PluginRef> mapping;
  config::Named<config::PluginRef> rewards;
  config::Named<config::PluginRef> action_filters;
  std::optional<config::PluginRef> encoder;
  ObservationSettings observation;
  std::optional<config::PluginRef> policy;

  template <class A>
  void describe(A& a) {
    using namespace config;
    a("name", name, "scenario name (used in tables and run directories)");
    a("description", description, "one line about what this variant is");
    a("seed", seed, "base random seed; every environment and episode derives its own from it");
    a("robot", robot, "robot URDF, relative to the file that names it", file_path);
    a("env", env, "vectorised environment timing");
    // The plugin stages from the stage table (apnav/stages.hpp), in its order; the observation
    // settings keep their place before the policy.
    for (const Stage& st : stages()) {
      if (std::string_view(st.key) == "policy") a("observation", observation, "observation contents and noise");
      if (st.is_list())
        a(st.key, this->*st.many, st.doc);
      else
        a(st.key, this->*st.one, st.doc);
    }
  }
};

/// A plugin created for one slot entry.
struct SlotPlugin {
  std::string key_path;  ///< "rewards.progress"
  std::string slot;      ///< "rewards"
  const PluginInfo* info = nullptr;
  bool enabled = true;
  PluginPtr<Plugin> plugin;
};

class Scenario {
 public:
  /// Reads `file` with its overlays, applies `overrides` ("a.b=value"), parses strictly and creates
  /// every plugin (disabled ones too, so their configs are checked). Throws ConfigError/PluginError.
  static Scenario load(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                       const PluginRegistry& registry);
  /// Same from an already composed tree.
  static Scenario from_tree(const config::Node& tree, const PluginRegistry& registry,
                            std::vector<std::string> files = {});

  [[nodiscard]] const ScenarioSpec& spec() const { return spec_; }
  [[nodiscard]] const std::vector<SlotPlugin>& plugins() const { return plugins_; }
  /// Files read, bases first.
  [[nodiscard]] const std::vector<std::string>& files() const { return files_; }

  /// The enabled plugin at `key_path` ("dynamics", "rewards.progress"), or nullptr.
  [[nodiscard]] Plugin* find(std::string_view key_path) const;

  /// The fully resolved scenario: every key, every plugin's config with its defaults filled in.
  /// Loading it again gives the same scenario.
  [[nodiscard]] config::Node resolved() const;
  /// Writes resolved() as YAML to `path` (creating parent directories), with a header comment.
  void save_resolved(const std::filesystem::path& path) const;

 private:
  ScenarioSpec spec_;
  std::vector<SlotPlugin> plugins_;
  std::vector<std::string> files_;
};

namespace detail {
/// The stage `key`, which must hold plugins of `kind` (a wiring mistake in apnav otherwise: logic_error).
const Stage& checked_stage(std::string_view key, std::string_view kind);
[[noreturn]] void plugin_without_interface(const std::string& key_path, const Plugin& plugin, const char* interface);
}  // namespace detail

/// An enabled plugin of a stage with its key path ("rewards.progress").
template <class T>
struct StageEntry {
  std::string key_path;
  T* plugin;
};

/// The enabled plugins of stage `key` as their interface T, in the scenario's order; a plugin that
/// does not implement T is an error naming it (one-plugin and list stages are checked alike).
template <class T>
std::vector<StageEntry<T>> stage_entries(const Scenario& s, const char* key) {
  const Stage& st = detail::checked_stage(key, T::kKind);
  std::vector<StageEntry<T>> out;
  for (const auto& sp : s.plugins()) {
    if (sp.slot != st.key || !sp.enabled) continue;
    auto* typed = dynamic_cast<T*>(sp.plugin.get());
    if (typed == nullptr) detail::plugin_without_interface(sp.key_path, *sp.plugin, st.interface);
    out.push_back({sp.key_path, typed});
  }
  return out;
}

template <class T>
std::vector<T*> stage_plugins(const Scenario& s, const char* key) {
  std::vector<T*> out;
  for (const auto& e : stage_entries<T>(s, key)) out.push_back(e.plugin);
  return out;
}

/// The plugin of a one-plugin stage, or nullptr when it is unset or disabled; with `needed_by`, its
/// absence is an error saying who needs it.
template <class T>
T* stage_plugin(const Scenario& s, const char* key, const char* needed_by = nullptr) {
  const auto entries = stage_entries<T>(s, key);
  if (entries.empty() && needed_by != nullptr)
    throw ConfigError("scenario '" + s.spec().name + "' has no enabled '" + key + "' plugin, which " + needed_by + " needs");
  return entries.empty() ? nullptr : entries.front().plugin;
}

class Policy;

/// The policy to run: plugin `name` (a bare name such as "expert" means apnav.policy.expert)
/// created into `owned` with `config` (its settings; none: the plugin's defaults), or, when `name`
/// is empty, the scenario's `policy` slot. Throws when neither gives a policy.
Policy& select_policy(const Scenario& scenario, const PluginRegistry& registry, const std::string& name,
                      PluginPtr<Policy>& owned, const config::Node& config = config::Node::map());

}  // namespace apnav
