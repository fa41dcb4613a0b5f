// The scenario's plugin stages in one table, a row each: the scenario key, the plugin kind it holds,
// one plugin or a named list, the C++ interface, and where it runs in a control step. Scenario
// parsing (ScenarioSpec::describe), the kind checks (Scenario::from_tree), the typed wiring of the
// simulator and the robot pipeline (stage_plugin / stage_plugins in scenario.hpp), the built-in
// plugin kinds, `apnav plugins --stages` and the table in docs/PLUGINS.md all read it. A new stage is
// a row here, a member of ScenarioSpec and its interface.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "apnav/config/archive.hpp"

namespace apnav {

struct ScenarioSpec;

struct Stage {
  const char* key;        ///< the scenario key: "sensors"
  const char* kind;       ///< the plugin kind it holds: "sensor"
  const char* interface;  ///< the C++ interface its plugins implement: "apnav::Sensor"
  const char* doc;        ///< the scenario key's description
  const char* kind_doc;   ///< what plugins of the kind do (`apnav plugins`)
  int step;               ///< where it runs in a control step (0: at an episode's start)
  const char* when;       ///< when it runs, in words
  /// The ScenarioSpec member: one plugin (`one`) or a named list (`many`); exactly one is set.
  std::optional<config::PluginRef> ScenarioSpec::*one = nullptr;
  config::Named<config::PluginRef> ScenarioSpec::*many = nullptr;
  [[nodiscard]] bool is_list() const { return many != nullptr; }
};

/// The stages in the order of the scenario's keys.
const std::vector<Stage>& stages();
/// The stage of a scenario key, or nullptr.
const Stage* find_stage(std::string_view key);
/// The stages in the order they run, as a Markdown table (docs/PLUGINS.md, `apnav plugins --stages`).
std::string stage_table_markdown();

}  // namespace apnav
