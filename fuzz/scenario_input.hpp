// Scenario YAML with `extends`: the input is up to four files separated by lines "--- file ---"
// (main.yaml, b.yaml, c.yaml, d.yaml, so that `extends: b.yaml` composes), then an optional last
// line "--set KEY=VALUE" applied as an override. Everything must end in apnav::Error or succeed.
#pragma once

#include <string>
#include <string_view>

#include "apnav/config/compose.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "fuzz_support.hpp"

namespace apnav::fuzz {

/// One input of the scenario harness (also run on the kept findings by tests/test_fuzz_findings.cpp).
inline void scenario_input(std::string_view in) {
  static const char* names[] = {"main.yaml", "b.yaml", "c.yaml", "d.yaml"};
  std::string override_text;
  if (auto at = in.rfind("\n--set "); at != std::string_view::npos) {
    override_text = std::string(in.substr(at + 7));
    in = in.substr(0, at);
  }
  for (int i = 0; i < 4; ++i) {
    const auto cut = in.find("\n--- file ---\n");
    write_scratch(names[i], in.substr(0, cut));
    in = cut == std::string_view::npos ? std::string_view() : in.substr(cut + 14);
  }
  try {
    apnav::config::Node n = apnav::config::load_composed(scratch() / "main.yaml");
    if (!override_text.empty()) apnav::config::apply_override(n, override_text, "--set");
    // What apnav writes it must read back.
    (void)apnav::config::parse_yaml(apnav::config::to_yaml(n), "written.yaml");
  } catch (const apnav::Error&) {
  }
}

}  // namespace apnav::fuzz
