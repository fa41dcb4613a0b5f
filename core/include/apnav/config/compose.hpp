// Scenario composition on the config tree: `extends:` overlays and `--set key.path=value` overrides.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "apnav/config/node.hpp"

namespace apnav::config {

/// Loads a scenario file and every file it `extends:` (a path or a list of paths, relative to the
/// file that names them; a relative one found nowhere there is looked up in apnav's data directories,
/// so `extends: configs/base.yaml` works from anywhere). Bases are merged in the order listed, then the file itself on top
/// (merge_into semantics). A cycle is a ConfigError showing the chain. `files` receives every
/// file read, bases first.
Node load_composed(const std::filesystem::path& file, std::vector<std::string>* files = nullptr);

/// Applies one override "a.b.c=value"; the value is parsed as YAML ("[1, 2]", "true", "0.5").
/// Missing intermediate maps are created. Throws ConfigError naming the override on bad syntax or
/// when a path component is not a map.
/// `option` names the command-line option the assignment came from, for error messages.
void apply_override(Node& root, std::string_view assignment, std::string_view option = "--set");

/// load_composed() then each override in order.
Node load_scenario_tree(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                        std::vector<std::string>* files = nullptr);

}  // namespace apnav::config
