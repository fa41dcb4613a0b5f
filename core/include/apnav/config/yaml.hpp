// YAML <-> config::Node, on yaml-cpp. Parse errors name the file, line and column.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "apnav/config/node.hpp"

namespace apnav::config {

/// Parses one YAML document from a file. Throws ConfigError naming the file (missing, unreadable,
/// syntax error with line/column, or more than one document).
Node load_yaml_file(const std::filesystem::path& path);

/// Parses a YAML document; `source` names it in messages and origins. An empty document is an
/// empty map.
Node parse_yaml(std::string_view text, const std::string& source);

/// Parses one YAML value ("~" stays null), as used for --set values.
Node parse_yaml_value(std::string_view text, const std::string& source);

/// Emits block-style YAML. Scalars that YAML would read back as another type are quoted.
std::string to_yaml(const Node& node);

/// Emits one-line flow-style YAML ({a: 1, b: [1, 2]}), for tables and messages.
std::string to_yaml_flow(const Node& node);

}  // namespace apnav::config
