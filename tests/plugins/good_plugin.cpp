// A valid test plugin whose config uses every supported field type.
#include <array>
#include <filesystem>
#include <optional>

#include "apnav/plugin/policy.hpp"
#include "sample_config.hpp"

namespace apnav::test {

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
