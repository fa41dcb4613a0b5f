// Helpers for simulation tests: load the shipped plugins and build scenarios from YAML text.
#pragma once

#include <memory>
#include <string>

#include "apnav/config/yaml.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "test_support.hpp"

namespace apnav::test {

inline const std::string kRobot = std::string(APNAV_SOURCE_DIR) + "/robots/apnav_quadrotor.urdf";

inline PluginRegistry& builtin_registry() {
  static PluginRegistry r(PluginRegistry::default_search_path());
  return r;
}

/// A scenario from YAML text (paths relative to the source tree's configs/ directory).
inline Scenario scenario_from(const std::string& yaml) {
  auto tree = config::parse_yaml(yaml, "test-scenario.yaml");
  return Scenario::from_tree(tree, builtin_registry());
}

/// Creates one plugin of interface T from YAML config text.
template <class T>
PluginPtr<T> make_plugin(const std::string& name, const std::string& yaml = "{}") {
  return builtin_registry().create_as<T>(name, config::parse_yaml(yaml, "test-plugin.yaml"), name);
}

/// The robot URDF text with the base mass replaced.
inline std::string robot_with_base_mass(double mass) {
  std::ifstream in(kRobot);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const std::string key = "<mass value=\"2.80\"/>";
  s.replace(s.find(key), key.size(), "<mass value=\"" + std::to_string(mass) + "\"/>");
  return s;
}

}  // namespace apnav::test
