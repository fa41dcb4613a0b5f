// A config that uses every supported field type, shared by the config tests and the test plugin.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "apnav/config/archive.hpp"

namespace apnav::test {

struct Gains {
  double kp = 1.0;
  double kd = 0.1;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("kp", kp, "proportional gain", at_least(0.0));
    a("kd", kd, "derivative gain", at_least(0.0));
  }
};

struct GoodConfig {
  int count = 0;
  double weight = 0.5;
  bool flag = false;
  std::string mode = "paper";
  std::vector<double> levels = {0.0, 10.0};
  std::array<double, 3> offset = {0.0, 0.0, 0.0};
  std::optional<double> limit;
  std::filesystem::path data_file;
  Gains gains;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("count", count, "how many", required, between(0, 100));
    a("weight", weight, "a weight in [0, 1]", between(0.0, 1.0));
    a("flag", flag, "a switch");
    a("mode", mode, "which form", one_of({"paper", "reference"}));
    a("levels", levels, "a list of numbers");
    a("offset", offset, "three numbers");
    a("limit", limit, "optional limit");
    a("data_file", data_file, "a path relative to the scenario file", file_path);
    a("gains", gains, "nested gains");
  }
  std::string validate() const {
    if (gains.kd > gains.kp) return "gains.kd must not exceed gains.kp";
    return {};
  }
};

}  // namespace apnav::test
