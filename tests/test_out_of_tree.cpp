// The exported CMake package: install apnav to a prefix, build the example plugin out of tree
// against it, and load that plugin by name with the installed apnav.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_support.hpp"

using ::testing::HasSubstr;

TEST(OutOfTreePlugin, BuildsAgainstInstalledApnavAndLoadsByName) {
  apnav::test::TempDir d;
  const std::string prefix = (d.path() / "prefix").string();
  const std::string build = (d.path() / "build").string();
  const std::string cmake = APNAV_CMAKE;

  auto install = apnav::test::run_command(cmake + " --install " APNAV_BINARY_DIR " --prefix " + prefix);
  ASSERT_EQ(install.exit_code, 0) << install.output;

  auto configure = apnav::test::run_command(cmake + " -S " APNAV_SOURCE_DIR "/examples/straight_ahead_policy -B " +
                                            build + " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix);
  ASSERT_EQ(configure.exit_code, 0) << configure.output;
  auto compile = apnav::test::run_command(cmake + " --build " + build);
  ASSERT_EQ(compile.exit_code, 0) << compile.output;

  // The installed apnav finds its own built-in plugins and, through APNAV_PLUGIN_PATH, the new one.
  auto listed = apnav::test::run_command("APNAV_PLUGIN_PATH=" + build + " " + prefix +
                                         "/bin/apnav plugins mylab.policy.straight_ahead");
  ASSERT_EQ(listed.exit_code, 0) << listed.output;
  EXPECT_THAT(listed.output, HasSubstr("mylab.policy.straight_ahead  [policy]"));
  EXPECT_THAT(listed.output, HasSubstr("speed: number = 0.5, in [0, 1]"));

  auto builtin = apnav::test::run_command(prefix + "/bin/apnav plugins --brief");
  EXPECT_EQ(builtin.exit_code, 0) << builtin.output;
  EXPECT_THAT(builtin.output, HasSubstr("apnav.policy.hover"));

  // And a scenario can use it.
  d.write("s.yaml", "name: mine\npolicy: {plugin: mylab.policy.straight_ahead, speed: 0.8}\n");
  auto check = apnav::test::run_command("APNAV_PLUGIN_PATH=" + build + " " + prefix + "/bin/apnav check " +
                                        (d.path() / "s.yaml").string());
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST(OutOfTreePlugin, AUserRewardTermSwitchedOnFromAnOverlay) {
  apnav::test::TempDir d;
  const std::string prefix = (d.path() / "prefix").string();
  const std::string build = (d.path() / "build").string();
  const std::string cmake = APNAV_CMAKE;
  ASSERT_EQ(apnav::test::run_command(cmake + " --install " APNAV_BINARY_DIR " --prefix " + prefix).exit_code, 0);
  auto configure = apnav::test::run_command(cmake + " -S " APNAV_SOURCE_DIR "/examples/altitude_reward -B " + build +
                                            " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + prefix);
  ASSERT_EQ(configure.exit_code, 0) << configure.output;
  auto compile = apnav::test::run_command(cmake + " --build " + build);
  ASSERT_EQ(compile.exit_code, 0) << compile.output;

  // An overlay of the shipped base scenario adds the term.
  d.write("with_altitude.yaml", "extends: " APNAV_SOURCE_DIR "/configs/base.yaml\nname: with_altitude\n"
                                "rewards:\n  altitude:\n    plugin: mylab.reward.altitude\n    height: 2.0\n");
  auto run = apnav::test::run_command("APNAV_PLUGIN_PATH=" + build + " " + prefix + "/bin/apnav run " +
                                      (d.path() / "with_altitude.yaml").string() + " --policy expert --episodes 2 --envs 2 "
                                      "--steps 200 --out " + (d.path() / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("altitude -"));  // its per-episode sum is reported, and negative
}
