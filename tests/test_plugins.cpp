// Plugin loading: valid plugins, every refusal the loader must make, creation with strict configs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "apnav/config/yaml.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/scenario.hpp"
#include "apnav/stages.hpp"
#include "sim_support.hpp"
#include "test_support.hpp"

using apnav::PluginError;
using apnav::PluginRegistry;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {
const std::filesystem::path kRoot = APNAV_TEST_PLUGIN_ROOT;

std::string load_error(const std::filesystem::path& lib) {
  PluginRegistry r;
  try {
    r.load_library(lib);
  } catch (const PluginError& e) {
    return e.what();
  }
  return "(loaded)";
}
}  // namespace

TEST(PluginLoader, LoadsAValidPluginWithItsSchema) {
  PluginRegistry r({kRoot / "good"});
  ASSERT_TRUE(r.rejected().empty());
  const auto& info = r.get("test.policy.good");
  EXPECT_EQ(info.kind, "policy");
  EXPECT_EQ(info.description, "test plugin with every config field type");
  EXPECT_THAT(info.library.string(), HasSubstr("libtest_good.so"));
  ASSERT_GE(info.schema.size(), 9u);
  EXPECT_EQ(info.schema[0].key, "count");
  EXPECT_TRUE(info.schema[0].required);
}

TEST(PluginLoader, RefusesWrongApiVersion) {
  EXPECT_THAT(load_error(kRoot / "bad_api/libtest_bad_api.so"),
              AllOf(HasSubstr("libtest_bad_api.so"), HasSubstr("API version mismatch"), HasSubstr("expected 1"),
                    HasSubstr("found 42")));
}

TEST(PluginLoader, RefusesWrongDescriptorSize) {
  EXPECT_THAT(load_error(kRoot / "bad_size/libtest_bad_size.so"),
              AllOf(HasSubstr("libtest_bad_size.so"), HasSubstr("descriptor size mismatch"),
                    HasSubstr("expected " + std::to_string(sizeof(ApnavPluginDescriptor)))));
}

TEST(PluginLoader, RefusesMissingEntryPoint) {
  EXPECT_THAT(load_error(kRoot / "no_entry/libtest_no_entry.so"),
              AllOf(HasSubstr("libtest_no_entry.so"), HasSubstr("no entry point 'apnav_plugin_descriptor'")));
}

TEST(PluginLoader, RefusesAFileThatIsNotASharedLibrary) {
  EXPECT_THAT(load_error(kRoot / "not_a_library/libtext.so"),
              AllOf(HasSubstr("libtext.so"), HasSubstr("not a shared library")));
  EXPECT_THAT(load_error(kRoot / "missing/libnothing.so"), HasSubstr("not found"));
}

TEST(PluginLoader, RefusesUnknownKind) {
  EXPECT_THAT(load_error(kRoot / "bad_kind/libtest_bad_kind.so"),
              AllOf(HasSubstr("libtest_bad_kind.so"), HasSubstr("unknown kind 'teleporter'"),
                    HasSubstr("expected one of world, dynamics")));
}

TEST(PluginLoader, KindsAreExtendable) {
  apnav::register_plugin_kind("teleporter", "test kind");
  EXPECT_TRUE(apnav::is_plugin_kind("teleporter"));
  EXPECT_EQ(load_error(kRoot / "bad_kind/libtest_bad_kind.so"), "(loaded)");
}

TEST(PluginLoader, RefusesDuplicateNameAndNamesBothLibraries) {
  PluginRegistry r({kRoot / "good", kRoot / "duplicate"});
  ASSERT_EQ(r.plugins().size(), 1u);  // the first on the search path wins
  ASSERT_EQ(r.rejected().size(), 1u);
  EXPECT_THAT(r.rejected()[0].reason, AllOf(HasSubstr("libtest_duplicate.so"), HasSubstr("duplicate plugin name"),
                                            HasSubstr("test.policy.good"), HasSubstr("libtest_good.so")));
  // Loading the same file twice is not a duplicate.
  EXPECT_NO_THROW(PluginRegistry({kRoot / "good", kRoot / "good/libtest_good.so"}));
}

TEST(PluginLoader, ScanRecordsBadLibrariesWithoutThrowing) {
  PluginRegistry r({kRoot / "good", kRoot / "bad_api", kRoot / "not_a_library", kRoot / "does_not_exist"});
  EXPECT_EQ(r.plugins().size(), 1u);
  EXPECT_EQ(r.rejected().size(), 2u);
}

TEST(PluginLoader, UnknownNameListsWhatWasSearchedAndFound) {
  PluginRegistry r({kRoot / "good", kRoot / "bad_api"});
  try {
    (void)r.get("apnav.reward.nope");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("no plugin named 'apnav.reward.nope'"), HasSubstr("test_plugins/good"),
                                HasSubstr("test.policy.good (policy)"), HasSubstr("rejected:"),
                                HasSubstr("APNAV_PLUGIN_PATH")));
  }
}

TEST(PluginLoader, SearchPathReadsTheEnvironmentFirst) {
  setenv("APNAV_PLUGIN_PATH", (kRoot.string() + "/good::" + kRoot.string() + "/bad_api").c_str(), 1);
  auto path = PluginRegistry::default_search_path();
  unsetenv("APNAV_PLUGIN_PATH");
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[0], kRoot / "good");
  EXPECT_EQ(path[1], kRoot / "bad_api");
  EXPECT_EQ(path[2], PluginRegistry::builtin_plugin_dir());
}

TEST(PluginLoader, BuiltinPluginsAreFound) {
  PluginRegistry r(PluginRegistry::default_search_path());
  EXPECT_TRUE(r.rejected().empty());
  EXPECT_NE(r.find("apnav.policy.hover"), nullptr);
  EXPECT_NE(r.find("apnav.policy.random"), nullptr);
}

TEST(PluginCreate, CreatesWithStrictConfigAndResolvedDefaults) {
  PluginRegistry r({kRoot / "good"});
  auto cfg = apnav::config::parse_yaml("count: 2\nweight: 0.25\n", "p.yaml");
  auto policy = r.create_as<apnav::Policy>("test.policy.good", cfg, "policy");
  std::vector<float> actions(6);
  policy->act({1, 0, nullptr, 0, nullptr}, actions);
  EXPECT_FLOAT_EQ(actions[0], 0.25f);
  EXPECT_EQ(policy->plugin_name(), "test.policy.good");
  // Resolved config has every key, defaults included.
  EXPECT_EQ(policy->resolved_config().find("mode")->value(), "paper");
  EXPECT_EQ(policy->resolved_config().find("count")->value(), "2");
}

TEST(PluginCreate, ConfigErrorsCrossTheLibraryBoundary) {
  PluginRegistry r({kRoot / "good"});
  auto cfg = apnav::config::parse_yaml("count: 2\nwieght: 0.25\n", "p.yaml");
  try {
    (void)r.create("test.policy.good", cfg, "policy");
    FAIL();
  } catch (const apnav::ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("p.yaml:2:9"), HasSubstr("policy.wieght"), HasSubstr("did you mean 'weight'")));
  }
}

TEST(Scenario, SlotKindMismatchIsNamed) {
  apnav::test::TempDir d;
  auto f = d.write("s.yaml", "name: t\nrewards:\n  oops:\n    plugin: test.policy.good\n    count: 1\n");
  PluginRegistry r({kRoot / "good"});
  try {
    (void)apnav::Scenario::load(f, {}, r);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("s.yaml:4:5"), HasSubstr("rewards.oops"), HasSubstr("is a policy plugin"),
                                HasSubstr("takes reward plugins")));
  }
}

TEST(Scenario, UnknownPluginNameIsNamedWithItsLine) {
  apnav::test::TempDir d;
  auto f = d.write("s.yaml", "name: t\npolicy: {plugin: apnav.policy.hovr}\n");
  PluginRegistry r(PluginRegistry::default_search_path());
  try {
    (void)apnav::Scenario::load(f, {}, r);
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("s.yaml:2:9"), HasSubstr("policy.plugin"),
                                HasSubstr("no plugin named 'apnav.policy.hovr'"), HasSubstr("apnav.policy.hover")));
  }
}

TEST(Scenario, ResolvedScenarioRoundTrips) {
  apnav::test::TempDir d;
  d.write("base.yaml", "name: base\nseed: 3\npolicy: {plugin: test.policy.good, count: 1}\n");
  auto f = d.write("v.yaml", "extends: base.yaml\nname: variant\nenv: {num_envs: 4}\n");
  PluginRegistry r({kRoot / "good"});
  auto s = apnav::Scenario::load(f, {"policy.weight=0.75"}, r);
  auto resolved = s.resolved();
  EXPECT_EQ(resolved.find("name")->value(), "variant");
  EXPECT_EQ(resolved.find("policy")->find("weight")->value(), "0.75");
  EXPECT_EQ(resolved.find("policy")->find("mode")->value(), "paper");  // plugin default filled in
  auto saved = d.path() / "run/resolved.yaml";
  s.save_resolved(saved);
  auto again = apnav::Scenario::load(saved, {}, r);
  EXPECT_EQ(again.resolved(), resolved);
}

TEST(Scenario, DisabledPluginsAreStillChecked) {
  apnav::test::TempDir d;
  auto f = d.write("s.yaml", "policy: {plugin: test.policy.good, enabled: false, count: 1, mode: bogus}\n");
  PluginRegistry r({kRoot / "good"});
  EXPECT_THROW((void)apnav::Scenario::load(f, {}, r), apnav::ConfigError);
}

TEST(Scenario, TopLevelUnknownKeyIsNamed) {
  apnav::test::TempDir d;
  auto f = d.write("s.yaml", "name: x\nrewrds: {}\n");
  PluginRegistry r;
  try {
    (void)apnav::Scenario::load(f, {}, r);
    FAIL();
  } catch (const apnav::ConfigError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("s.yaml:2:9"), HasSubstr("rewrds"), HasSubstr("did you mean 'rewards'")));
  }
}

// ---------------------------------------------------------------- the stage table
TEST(Stages, TheDocumentedTableIsTheOneApnavPrints) {
  const auto r = apnav::test::run_apnav("plugins --stages");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, apnav::stage_table_markdown());
  std::ifstream in(std::string(APNAV_SOURCE_DIR) + "/docs/PLUGINS.md");
  const std::string docs((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(docs, ::testing::HasSubstr(apnav::stage_table_markdown()))
      << "docs/PLUGINS.md: paste the output of `apnav plugins --stages`";
}

TEST(Stages, DriveTheScenarioKeysAndTheKinds) {
  // Every stage is a scenario key (with its doc) and a built-in kind; a scenario's plugins are
  // created stage by stage in the table's order, a list stage checked like a one-plugin stage.
  apnav::Scenario sc = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml", {}, apnav::test::builtin_registry());
  const auto resolved = sc.resolved();
  std::vector<std::string> kinds;
  for (const auto& k : apnav::plugin_kinds()) kinds.push_back(k.name);
  std::size_t last = 0;
  for (const auto& st : apnav::stages()) {
    EXPECT_THAT(kinds, ::testing::Contains(std::string(st.kind)));
    if (std::string_view(st.key) == "policy") continue;  // base.yaml's is hover, fine either way
    EXPECT_NE(resolved.find(st.key), nullptr) << st.key;
  }
  for (const auto& p : sc.plugins()) {
    const auto* st = apnav::find_stage(p.slot);
    ASSERT_NE(st, nullptr) << p.slot;
    const auto at = static_cast<std::size_t>(st - apnav::stages().data());
    EXPECT_GE(at, last) << p.key_path;
    last = at;
  }
  EXPECT_EQ(apnav::stage_plugins<apnav::RewardTerm>(sc, "rewards").size(), 4u);  // info_gain is disabled
  EXPECT_THROW(apnav::stage_plugins<apnav::RewardTerm>(sc, "sensors"), std::logic_error);
  EXPECT_THAT([&] { apnav::stage_plugin<apnav::CameraActuator>(apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) +
                                                                  "/configs/base.yaml", {"camera_actuator=~"},
                                                                  apnav::test::builtin_registry()),
                                                              "camera_actuator", "the test"); },
              ::testing::ThrowsMessage<apnav::ConfigError>(::testing::HasSubstr("has no enabled 'camera_actuator' plugin, which the test needs")));
  // A plugin of another kind in a list stage is refused with both kinds.
  EXPECT_THAT([] { apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml",
                                         {"rewards.odd={plugin: apnav.sensor.depth_camera}"}, apnav::test::builtin_registry()); },
              ::testing::ThrowsMessage<apnav::PluginError>(::testing::HasSubstr("is a sensor plugin, but 'rewards' takes reward plugins")));
}
