// A valid test plugin whose config uses every supported field type.
#include <array>
#include <filesystem>
#include <optional>

#include "apnav/plugin/policy.hpp"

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

class GoodPolicy final : public Policy {
 public:
  using Config = GoodConfig;
  explicit GoodPolicy(const Config& c) : config_(c) {}
  void configure(int) override {}
  void reset(int, std::uint64_t) override {}
  void act(const ObservationBatch&, std::span<float> a) override {
    for (auto& x : a) x = static_cast<float>(config_.weight);
  }

 private:
  Config config_;
};

}  // namespace apnav::test

#ifndef TEST_PLUGIN_NAME
#define TEST_PLUGIN_NAME "test.policy.good"
#endif
APNAV_PLUGIN(apnav::test::GoodPolicy, TEST_PLUGIN_NAME, "test plugin with every config field type")
