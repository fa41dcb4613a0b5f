// Batch evaluation: Wilson intervals, paired episodes, reproducibility across threads and MPI
// ranks, interruption and resume, corrupt files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apnav/eval/evaluation.hpp"
#include "apnav/sim/vec_env.hpp"
#include "sim_support.hpp"

using ::testing::HasSubstr;

namespace {
const std::string kSrc = APNAV_SOURCE_DIR;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

apnav::eval::Options small(const std::filesystem::path& out, int threads) {
  apnav::eval::Options o;
  apnav::eval::Grid grid;
  grid.scenarios = {kSrc + "/configs/variants/active.yaml", kSrc + "/configs/variants/static_fov.yaml"};
  grid.policies = {"random"};
  grid.sweep = {"world.num_obstacles", {"10"}, "obstacles"};
  o.cells = apnav::eval::make_cells(grid, apnav::test::builtin_registry());
  o.episodes = 4;
  o.seed = 21;
  o.threads = threads;
  o.envs = 2;
  o.sets = {"env.episode_timeout_s=3"};
  o.pictures = 1;
  o.out = out;
  return o;
}
}  // namespace

TEST(Wilson, MatchesKnownIntervals) {
  auto w = apnav::eval::wilson(0, 10);
  EXPECT_DOUBLE_EQ(w.rate, 0.0);
  EXPECT_NEAR(w.low, 0.0, 1e-12);
  EXPECT_NEAR(w.high, 0.2775, 1e-4);
  w = apnav::eval::wilson(5, 10);
  EXPECT_NEAR(w.low, 0.2366, 1e-4);
  EXPECT_NEAR(w.high, 0.7634, 1e-4);
  w = apnav::eval::wilson(95, 100);
  EXPECT_NEAR(w.low, 0.8882, 1e-4);
  EXPECT_NEAR(w.high, 0.9785, 1e-4);
  w = apnav::eval::wilson(10, 10);
  EXPECT_NEAR(w.low, 0.7225, 1e-4);
  EXPECT_NEAR(w.high, 1.0, 1e-12);
}

TEST(Eval, EpisodesArePairedAcrossVariants) {
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  std::vector<std::unique_ptr<apnav::Scenario>> scenarios;
  for (const char* v : {"static", "active_grid_nt"})
    scenarios.push_back(std::make_unique<apnav::Scenario>(apnav::Scenario::load(
        kSrc + "/configs/variants/" + v + ".yaml", {"seed=5", "world.num_obstacles=10"}, apnav::test::builtin_registry())));
  apnav::VecEnv::Options o;
  o.num_envs = 2;
  o.episode_list = {7, 3};
  apnav::VecEnv a(*scenarios[0], robot, o);
  o.episode_list = {3, 7};
  apnav::VecEnv b(*scenarios[1], robot, o);
  // Episode 7 runs in env 0 of one and env 1 of the other: same world, start and goal.
  for (auto [ia, ib] : {std::pair{0, 1}, std::pair{1, 0}}) {
    const auto& ea = a.env(ia);
    const auto& eb = b.env(ib);
    ASSERT_EQ(ea.episode, eb.episode);
    EXPECT_TRUE(ea.layout.start.isApprox(eb.layout.start));
    EXPECT_TRUE(ea.layout.goal.isApprox(eb.layout.goal));
    EXPECT_DOUBLE_EQ(ea.layout.start_yaw, eb.layout.start_yaw);
    ASSERT_EQ(ea.world.objects().size(), eb.world.objects().size());
    for (std::size_t k = 0; k < ea.world.objects().size(); ++k)
      EXPECT_TRUE(ea.world.objects()[k].T_W_O.isApprox(eb.world.objects()[k].T_W_O));
  }
}

TEST(Eval, SameSummaryWithOneAndTwoThreads) {
  apnav::test::TempDir d;
  auto o1 = small(d.path() / "t1", 1);
  auto o2 = small(d.path() / "t2", 2);
  EXPECT_EQ(apnav::eval::run(o1, apnav::test::builtin_registry()), 8);
  apnav::eval::summarize(o1);
  apnav::eval::run(o2, apnav::test::builtin_registry());
  apnav::eval::summarize(o2);
  EXPECT_EQ(slurp(o1.out / "summary.json"), slurp(o2.out / "summary.json"));
  EXPECT_THAT(slurp(o1.out / "table.md"), HasSubstr("| active |"));
  EXPECT_TRUE(std::filesystem::exists(o1.out / "pictures" / "active_10_ep0000.png"));
  EXPECT_TRUE(std::filesystem::exists(o1.out / "scenarios" / "static_fov_10.yaml"));
}

TEST(Eval, InterruptedThenResumedEqualsUninterrupted) {
  apnav::test::TempDir d;
  auto whole = small(d.path() / "whole", 2);
  apnav::eval::run(whole, apnav::test::builtin_registry());
  apnav::eval::summarize(whole);

  auto part = small(d.path() / "part", 2);
  part.stop_after = 3;  // "killed" after three episodes
  EXPECT_EQ(apnav::eval::run(part, apnav::test::builtin_registry()), 3);
  part.stop_after = -1;
  // Without --resume the directory is refused, not overwritten.
  try {
    apnav::eval::run(part, apnav::test::builtin_registry());
    FAIL();
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("already holds an evaluation"));
  }
  part.resume = true;
  EXPECT_EQ(apnav::eval::run(part, apnav::test::builtin_registry()), 5);
  apnav::eval::summarize(part);
  EXPECT_EQ(slurp(whole.out / "summary.json"), slurp(part.out / "summary.json"));
  // A resume with other parameters is refused.
  part.episodes = 5;
  try {
    apnav::eval::run(part, apnav::test::builtin_registry());
    FAIL();
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'episodes' was 4 and is now 5"));
  }
}

TEST(Eval, CrashesSayWhetherTheirContactWasSeenAndOlderFilesResumeInTheirFormat) {
  apnav::test::TempDir d;
  auto o = small(d.path() / "c", 2);
  o.episodes = 8;
  apnav::eval::run(o, apnav::test::builtin_registry());
  apnav::eval::summarize(o);
  const auto summary = nlohmann::json::parse(slurp(o.out / "summary.json"));
  std::int64_t crashes = 0, located = 0;
  for (const auto& c : summary["cells"]) {
    crashes += c["crash"]["count"].get<std::int64_t>();
    located += c["crash_contact"]["located"].get<std::int64_t>();
    const auto& seen = c["crash_contact"]["seen"];
    EXPECT_LE(seen["count"].get<std::int64_t>(), c["crash_contact"]["located"].get<std::int64_t>());
  }
  ASSERT_GT(crashes, 0) << "random flight among 10 obstacles crashes";
  EXPECT_EQ(located, crashes) << "every crash's contact is located";
  // The same file as a version before the crash columns wrote it: read, resumed in its own format.
  const std::string text = slurp(o.out / "episodes.csv");
  std::istringstream lines(text);
  std::string line, old;
  int kept = 0;
  for (int n = 0; std::getline(lines, line); ++n) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
    if (line.back() == ',') f.push_back("");
    ASSERT_EQ(f.size(), 20u) << line;
    if (n > 0 && ++kept > 5) break;  // the rest "not yet run"
    f.erase(f.begin() + 14, f.begin() + 19);
    for (std::size_t k = 0; k < f.size(); ++k) old += (k ? "," : "") + f[k];
    old += "\n";
  }
  std::ofstream(o.out / "episodes.csv", std::ios::binary | std::ios::trunc) << old;
  o.resume = true;
  EXPECT_EQ(apnav::eval::run(o, apnav::test::builtin_registry()), 16 - 5);
  apnav::eval::summarize(o);
  const std::string resumed = slurp(o.out / "episodes.csv");
  EXPECT_EQ(resumed.substr(0, old.size()), old) << "nothing already written is changed";
  std::istringstream after(resumed);
  int rows = 0;
  while (std::getline(after, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 14) << "the file's own 15 fields: " << line;
  }
  EXPECT_EQ(rows, 17);
  const auto old_summary = nlohmann::json::parse(slurp(o.out / "summary.json"));
  for (const auto& c : old_summary["cells"]) EXPECT_EQ(c["crash_contact"]["located"], 0);
}

TEST(Eval, ACorruptCrashFieldIsReportedAndTheFileKept) {
  apnav::test::TempDir d;
  auto o = small(d.path() / "c", 1);
  o.stop_after = 1;
  apnav::eval::run(o, apnav::test::builtin_registry());
  const auto csv = o.out / "episodes.csv";
  const std::string good = slurp(csv);
  const std::string hist = "0;0;0;0;0;0;0;0;0;0;0;0;0;0;0;0;0;0";
  const std::string head = "active,10,3,crash,5,0.5,0.4,6,-2,0.1,0.1,10,0.2," + hist + ",";
  for (const auto& [row, what] : {std::pair{head + "yes,0.4,30,40,occupied,progress=1", "crash_contact_seen 'yes'"},
                                  std::pair{head + "1,,30,40,occupied,progress=1", "crash_contact_last_seen_s must be given"},
                                  std::pair{head + "0,0.4,30,40,occupied,progress=1", "crash_contact_last_seen_s must be given"},
                                  std::pair{head + "1,-0.4,30,40,occupied,progress=1", "negative"},
                                  std::pair{head + "1,0.4,30,40,solid,progress=1", "crash_contact_own_map 'solid'"}}) {
    std::ofstream(csv, std::ios::binary | std::ios::trunc) << good << row << "\n";
    const std::string before = slurp(csv);
    o.stop_after = -1;
    o.resume = true;
    try {
      apnav::eval::run(o, apnav::test::builtin_registry());
      ADD_FAILURE() << row;
    } catch (const apnav::Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("episodes.csv:3: corrupt episode row")) << row;
      EXPECT_THAT(e.what(), HasSubstr(what)) << row;
    }
    EXPECT_EQ(slurp(csv), before);
  }
}

TEST(Eval, CorruptEpisodesFileIsReportedAndKept) {
  apnav::test::TempDir d;
  auto o = small(d.path() / "c", 1);
  o.stop_after = 2;
  apnav::eval::run(o, apnav::test::builtin_registry());
  const auto csv = o.out / "episodes.csv";
  std::ofstream(csv, std::ios::binary | std::ios::app) << "active,10,9,exploded,1,0,0,0,0,0,\n";
  const std::string before = slurp(csv);
  o.stop_after = -1;
  o.resume = true;
  try {
    apnav::eval::run(o, apnav::test::builtin_registry());
    FAIL();
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("episodes.csv:"));
    EXPECT_THAT(e.what(), HasSubstr("corrupt episode row"));
  }
  EXPECT_EQ(slurp(csv), before);  // nothing overwritten
  // A truncated last line (a run killed mid-write) is reported too.
  std::ofstream(csv, std::ios::binary | std::ios::app) << "active,10,10";
  EXPECT_THROW(apnav::eval::run(o, apnav::test::builtin_registry()), apnav::Error);
}

TEST(Eval, TwoMpiRanksGiveTheSameSummaryAsOneProcess) {
  ASSERT_EQ(apnav::test::run_command("command -v mpirun").exit_code, 0) << "mpirun (openmpi-bin) is required";
  apnav::test::TempDir d;
  const std::string common = " eval --scenarios " + kSrc + "/configs/variants/active.yaml," + kSrc +
                             "/configs/variants/static_fov.yaml --obstacles 10 --episodes 4 --seed 21 --threads 1 --envs 2"
                             " --policy random --set env.episode_timeout_s=3 --no-progress --out ";
  auto one = apnav::test::run_command(std::string(APNAV_CLI) + common + (d.path() / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  auto two = apnav::test::run_command(apnav::test::mpirun(2) + APNAV_CLI + common + (d.path() / "two").string());
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_EQ(slurp(d.path() / "one" / "summary.json"), slurp(d.path() / "two" / "summary.json"));
  EXPECT_THAT(two.output, HasSubstr("| static_fov |"));
}

TEST(Eval, AWorldPluginOfTheUsersOwnIsEvaluatedOverAKeyOfItsOwn) {
  // test.world.pillars (tests/plugins/pillar_world.cpp) is no world apnav ships; its key `pillars`
  // is swept like the corridor's density, and --obstacles (the default) leaves it alone.
  apnav::test::TempDir d;
  const auto scenario = d.path() / "pillars.yaml";
  std::ofstream(scenario) << "extends: " << kSrc << "/configs/base.yaml\nname: pillars\nworld: {plugin: test.world.pillars}\n";
  const std::string cli = std::string(APNAV_CLI) + " --plugin-path " + APNAV_TEST_PLUGIN_ROOT + "/pillars eval --scenarios " +
                          scenario.string() + " --episodes 2 --policy expert --set env.episode_timeout_s=2 --threads 1 --no-progress";
  auto swept = apnav::test::run_command(cli + " --sweep world.pillars=0,3 --out " + (d.path() / "swept").string());
  ASSERT_EQ(swept.exit_code, 0) << swept.output;
  EXPECT_THAT(swept.output, HasSubstr("| world.pillars | 0 | | | 3 | | |"));
  const auto summary = nlohmann::json::parse(slurp(d.path() / "swept" / "summary.json"));
  ASSERT_EQ(summary["cells"].size(), 2u);
  EXPECT_EQ(summary["cells"][1]["column"], "3");
  EXPECT_EQ(summary["cells"][1]["sets"], nlohmann::json::array({"world.pillars=3"}));
  EXPECT_EQ(summary["cells"][1]["episodes"], 2);
  EXPECT_THAT(slurp(d.path() / "swept" / "scenarios" / "pillars_3.yaml"), HasSubstr("pillars: 3"));
  EXPECT_THAT(slurp(d.path() / "swept" / "scenarios" / "pillars_0.yaml"), HasSubstr("pillars: 0"));

  // Default options: the corridor's key is not there, so the scenario is evaluated as it is.
  auto plain = apnav::test::run_command(cli + " --out " + (d.path() / "plain").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_THAT(plain.output, HasSubstr("| # obstacles | default | | |"));
  // Asked for by name, a density the scenario cannot have is an error; so is a key it lacks.
  auto dense = apnav::test::run_command(cli + " --obstacles 10 --out " + (d.path() / "dense").string());
  EXPECT_NE(dense.exit_code, 0);
  EXPECT_THAT(dense.output, HasSubstr("none of the scenarios has the key world.num_obstacles"));
  auto other = apnav::test::run_command(cli + " --sweep world.num_obstacles=1 --out " + (d.path() / "other").string());
  EXPECT_NE(other.exit_code, 0);
  EXPECT_THAT(other.output, HasSubstr("pillars.yaml: sweep of 'world.num_obstacles': the scenario has no such key"));
  auto both = apnav::test::run_command(cli + " --sweep world.pillars=1 --obstacles 3 --out " + (d.path() / "both").string());
  EXPECT_NE(both.exit_code, 0);
  auto bad = apnav::test::run_command(cli + " --sweep world.pillars --out " + (d.path() / "bad").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("expected KEY=V1,V2"));
}

TEST(Eval, AMeshWorldScenarioRunsWithTheDefaultOptions) {
  apnav::test::TempDir d;
  auto r = apnav::test::run_apnav("eval --scenarios station_hall --episodes 1 --policy hover --set env.episode_timeout_s=1 "
                                  "--threads 1 --no-progress --out " + (d.path() / "hall").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("| station_hall | 0.0% | 100.0% | 0.0% |"));
}
