// The exported CMake package: install apnav to a prefix, build the example plugin out of tree
// against it, and load that plugin by name with the installed apnav.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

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

namespace {
/// The fenced block of docs/PLUGINS.md that starts with `first_line`, without its fences.
std::string docs_block(const std::string& first_line) {
  std::ifstream in(APNAV_SOURCE_DIR "/docs/PLUGINS.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("\n" + first_line + "\n");
  if (at == std::string::npos) return {};
  const auto end = text.find("\n```", at + 1);
  return text.substr(at + 1, end - at);
}
}  // namespace

TEST(OutOfTreePlugin, TheDocumentedRewardTermRunsFromAMovedInstallAsWritten) {
  // docs/PLUGINS.md's example, its overlay and its command taken from the file itself, against an
  // install that was moved after `cmake --install` (nothing in it may point at the build or the
  // source tree: its data is found beside its library).
  apnav::test::TempDir d;
  const std::string installed = (d.path() / "installed").string(), moved = (d.path() / "moved").string();
  const std::string cmake = APNAV_CMAKE;
  ASSERT_EQ(apnav::test::run_command(cmake + " --install " APNAV_BINARY_DIR " --prefix " + installed).exit_code, 0);
  ASSERT_EQ(apnav::test::run_command("mv " + installed + " " + moved).exit_code, 0);
  auto strings = apnav::test::run_command("strings " + moved + "/bin/apnav | grep -c -e " APNAV_SOURCE_DIR " -e " APNAV_BINARY_DIR);
  // (A sanitizer build embeds its sources' paths for its reports: the check is the normal build's.)
  if (!apnav::test::kAddressSanitizer) EXPECT_EQ(strings.output, "0\n") << "the installed binary names the source or build tree";

  const std::string build = (d.path() / "build").string();
  auto configure = apnav::test::run_command(cmake + " -S " APNAV_SOURCE_DIR "/examples/altitude_reward -B " + build +
                                            " -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=" + moved);
  ASSERT_EQ(configure.exit_code, 0) << configure.output;
  auto compile = apnav::test::run_command(cmake + " --build " + build);
  ASSERT_EQ(compile.exit_code, 0) << compile.output;

  const std::string overlay = docs_block("# with_altitude.yaml");
  ASSERT_THAT(overlay, HasSubstr("extends: configs/base.yaml")) << "docs/PLUGINS.md has no such example";
  d.write("with_altitude.yaml", overlay);
  const std::string shown = docs_block("APNAV_PLUGIN_PATH=$PWD/build apnav run with_altitude.yaml --policy expert --episodes 20");
  ASSERT_FALSE(shown.empty()) << "docs/PLUGINS.md has no such command";
  const std::string command = shown.substr(0, shown.find('\n'));
  auto run = apnav::test::run_command("cd " + d.path().string() + " && env -u APNAV_DATA_PATH PATH=" + moved +
                                      "/bin:$PATH " + command);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The output line the docs show, as printed.
  const auto sample = shown.substr(shown.rfind("mean episode sum per reward term:"));
  EXPECT_THAT(run.output, HasSubstr(sample.substr(0, sample.find('\n')))) << run.output;
}
