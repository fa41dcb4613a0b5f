// The apnav executable: exit codes and messages for good and bad input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "test_support.hpp"

using apnav::test::run_apnav;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {
const std::string kData = APNAV_TEST_DATA;
const std::string kPlugins = APNAV_TEST_PLUGIN_ROOT;
}  // namespace

TEST(Cli, HelpAtEveryLevel) {
  for (const char* args : {"--help", "plugins --help", "config --help", "config show --help", "check --help",
                           "run --help", "train --help", "eval --help", "node --help"}) {
    auto r = run_apnav(args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr("Usage")) << args;
  }
}

TEST(Cli, UnknownVerbOrOptionFails) {
  EXPECT_NE(run_apnav("fly").exit_code, 0);
  EXPECT_NE(run_apnav("plugins --frobnicate").exit_code, 0);
  EXPECT_NE(run_apnav("").exit_code, 0);
}

TEST(Cli, PluginsListsBuiltinsWithConfigKeys) {
  auto r = run_apnav("plugins");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("apnav.policy.hover  [policy]"), HasSubstr("apnav.policy.random"),
                              HasSubstr("scale: number = 1.0, in [0, 1]"), HasSubstr("library: ")));
}

TEST(Cli, PluginsFiltersByNameAndKind) {
  auto r = run_apnav("plugins apnav.policy.hover --brief");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("apnav.policy.hover"), Not(HasSubstr("apnav.policy.random"))));
  EXPECT_NE(run_apnav("plugins apnav.nothing.here").exit_code, 0);
  auto k = run_apnav("plugins --kind teleporter");
  EXPECT_NE(k.exit_code, 0);
  EXPECT_THAT(k.output, HasSubstr("unknown kind"));
}

TEST(Cli, PluginsReportsBadLibrariesAndExitsNonZero) {
  auto r = run_apnav("plugins --library " + kPlugins + "/not_a_library/libtext.so");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, AllOf(HasSubstr("libtext.so"), HasSubstr("not a shared library")));
  auto s = run_apnav("--plugin-path " + kPlugins + "/bad_api plugins --brief");
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_THAT(s.output, AllOf(HasSubstr("apnav.policy.hover"), HasSubstr("API version mismatch")));
}

TEST(Cli, PluginPathAddsOutOfTreePlugins) {
  auto r = run_apnav("--plugin-path " + kPlugins + "/good plugins test.policy.good");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("count: int (required), in [0, 100]"), HasSubstr("kp: number = 1.0")));
}

TEST(Cli, ConfigShowPrintsTheResolvedScenario) {
  auto r = run_apnav("config show " + kData + "/scenarios/ok.yaml --set seed=11 --set env.num_envs=3");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("name: cli_ok"), HasSubstr("seed: 11"), HasSubstr("num_envs: 3"),
                              HasSubstr("scale: 0.5"), HasSubstr("hold_steps: 1")));
}

TEST(Cli, ConfigShowOutputChecksBack) {
  apnav::test::TempDir d;
  auto out = (d.path() / "resolved.yaml").string();
  ASSERT_EQ(run_apnav("config show " + kData + "/scenarios/ok.yaml --out " + out).exit_code, 0);
  auto r = run_apnav("check " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok: scenario 'cli_ok'"));
}

TEST(Cli, TheReferenceTrainingWorldFragmentComposesWithAVariant) {
  // configs/fragments/reference_training_world.yaml over the evaluation corridor of a variant: the
  // reference's 35 boxes, 3 panels and a ceiling, the variant's other settings kept.
  apnav::test::TempDir d;
  d.write("s.yaml", "extends: [" + std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml, " +
                        std::string(APNAV_SOURCE_DIR) + "/configs/fragments/reference_training_world.yaml]\n");
  auto r = run_apnav("config show " + (d.path() / "s.yaml").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("num_obstacles: 35"), HasSubstr("num_panels: 3"), HasSubstr("ceiling: true"),
                              HasSubstr("name: active_grid_nt")));
  auto check = run_apnav("check " + (d.path() / "s.yaml").string());
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

TEST(Cli, BadScenariosFailWithFileLineAndKey) {
  auto range = run_apnav("check " + kData + "/scenarios/bad_range.yaml");
  EXPECT_EQ(range.exit_code, 1);
  EXPECT_THAT(range.output, AllOf(HasSubstr("bad_range.yaml:4:10"), HasSubstr("policy.scale"), HasSubstr("in [0, 1]")));
  auto key = run_apnav("check " + kData + "/scenarios/bad_key.yaml");
  EXPECT_EQ(key.exit_code, 1);
  EXPECT_THAT(key.output, AllOf(HasSubstr("bad_key.yaml:3:13"), HasSubstr("env.num_envz"), HasSubstr("num_envs")));
  auto cycle = run_apnav("check " + kData + "/scenarios/cycle_a.yaml");
  EXPECT_EQ(cycle.exit_code, 1);
  EXPECT_THAT(cycle.output, HasSubstr("cycle"));
  auto missing = run_apnav("check " + kData + "/scenarios/nope.yaml");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("nope.yaml: YAML file not found"));
  auto set = run_apnav("config show " + kData + "/scenarios/ok.yaml --set policy.scale=high");
  EXPECT_EQ(set.exit_code, 1);
  EXPECT_THAT(set.output, AllOf(HasSubstr("--set policy.scale=high"), HasSubstr("expected a number")));
}

TEST(Cli, ErrorsAreOneMessageNotACrash) {
  auto r = run_apnav("check " + kData + "/scenarios/bad_key.yaml");
  EXPECT_THAT(r.output, HasSubstr("apnav: error: "));
  EXPECT_THAT(r.output, Not(HasSubstr("terminate called")));
}

TEST(Cli, NodeSettingsAreStrictAndPrintable) {
  const std::string base = std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml";
  auto r = run_apnav("node policy " + base + " -n policy.rate_hx=5");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("-n policy.rate_hx=5"), HasSubstr("node.policy.rate_hx"), HasSubstr("did you mean 'rate_hz'")));
  r = run_apnav("node policy " + base + " -n policy.trigger=sometimes");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("node.policy.trigger"), HasSubstr("synchronized")));
  r = run_apnav("node sim " + base + " --domain 300");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--domain"));
  r = run_apnav("node policy " + base + " --model /nonexistent/policy.pt");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/policy.pt: no such file"));
  r = run_apnav("node sim " + base + " --print-settings --domain 5 -n topics.odometry=/drone1/odom");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("domain_id: 5"), HasSubstr("odometry: /drone1/odom"), HasSubstr("max_input_age_s: 0.25")));
}

#ifndef APNAV_WITH_TORCH
// A build without LibTorch refuses the commands that need it with a clear message, after CLI11 has
// parsed their options into storage that is still alive (an ASan+UBSan finding: a use after free).
TEST(Cli, CommandsThatNeedLibTorchSaySoInABuildWithoutIt) {
  for (const std::string command : {"policy average a.pt b.pt --out c.pt", "train configs/base.yaml --out x", "dce train d --out r",
                                    "dce encoder README.md --out e.pt"}) {
    auto r = run_apnav(command);
    EXPECT_NE(r.exit_code, 0) << command;
    EXPECT_THAT(r.output, HasSubstr("built without LibTorch")) << command;
  }
}
#else
TEST(Cli, DceEncoderWritesTheEncoderAloneAndNamesABadFile) {
  apnav::test::TempDir d;
  const std::string weights = std::string(APNAV_SOURCE_DIR) + "/models/dce_cpu_v1.pt";
  const auto out = (d.path() / "encoder.pt").string();
  auto r = run_apnav("dce encoder " + weights + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("parameters"));
  EXPECT_LT(std::filesystem::file_size(out), std::filesystem::file_size(weights));
  // The encoder file serves a scenario as the whole one does.
  auto fly = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy hover --steps 2 --envs 1 --set "
                       "'encoder={plugin: apnav.encoder.dce, weights: " + out + "}' --out " + (d.path() / "run").string());
  EXPECT_EQ(fly.exit_code, 0) << fly.output;
  const std::string readme = std::string(APNAV_SOURCE_DIR) + "/README.md";
  r = run_apnav("dce encoder " + readme + " --out " + (d.path() / "x.pt").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr(readme));
  EXPECT_FALSE(std::filesystem::exists(d.path() / "x.pt"));
}

TEST(Cli, PolicyAverageOfTheShippedPolicyWithItselfIsAPolicy) {
  apnav::test::TempDir d;
  const std::string model = std::string(APNAV_SOURCE_DIR) + "/models/policy_active_grid_nt_fast_paper_protocol_full_budget.pt";
  const auto out = (d.path() / "avg.pt").string();
  auto r = run_apnav("policy average " + model + " " + model + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the mean of 2 policies"));
  // It flies as the shipped policy does (the mean of a file with itself is the file).
  const std::string scenario = std::string(APNAV_SOURCE_DIR) + "/configs/shipped/active_grid_nt_fast.yaml";
  auto a = run_apnav("eval --scenarios " + scenario + " --obstacles 10 --episodes 2 --no-progress --out " +
                     (d.path() / "a").string());
  auto b = run_apnav("eval --scenarios " + scenario + " --obstacles 10 --episodes 2 --no-progress --set policy.model=" +
                     out + " --out " + (d.path() / "b").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  auto read_file = [](const std::filesystem::path& f) {
    std::ifstream in(f);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(read_file(d.path() / "a" / "episodes.csv"), read_file(d.path() / "b" / "episodes.csv"));
  r = run_apnav("policy average " + model + " " + (d.path() / "missing.pt").string() + " --out " + out + "2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("missing.pt: policy file not found"));
}

TEST(Cli, TrainRefusesBadSettingsWithTheirKey) {
  apnav::test::TempDir d;
  const std::string base = std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --out " + (d.path() / "run").string();
  auto r = run_apnav("train " + base + " -t ppo.gama=0.9");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("train.ppo.gama"), HasSubstr("did you mean 'gamma'")));
  r = run_apnav("train " + base + " -t num_envs=10 -t ppo.minibatches=4");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("ppo.minibatches (4) must divide num_envs (10)"));
  r = run_apnav("train " + base + " -t mode=impala");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("train.mode"));
  r = run_apnav("train " + base + " -t network.critic=asymmetric");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("train.network.critic"), HasSubstr("shared, privileged")));
  r = run_apnav("train " + base + " --profile-learn 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--profile-learn"));
  r = run_apnav("train " + base + " --resume");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("nothing to resume"));
  r = run_apnav("train " + base + " --resume --init /nonexistent/policy.pt");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("--init /nonexistent/policy.pt is not used"), HasSubstr("nothing to resume")));
  r = run_apnav("train " + base + " --init /nonexistent/policy.pt");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("/nonexistent/policy.pt: policy file not found"));
  // The resolved settings: defaults, the --config file, then -t.
  r = run_apnav("train " + base + " --config " + std::string(APNAV_SOURCE_DIR) +
                "/configs/train/active_grid_nt.yaml -t ppo.gamma=0.9 --print-settings");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("gamma: 0.9\n"), HasSubstr("mode: ppo"), HasSubstr("iterations: 60")));
  // Printing the settings needs no run directory; training does.
  const std::string scenario = std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml";
  r = run_apnav("train " + scenario + " --print-settings");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_apnav("train " + scenario);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--out is required"));
}

TEST(Cli, EveryShippedTrainingConfigResolves) {
  // The recipes' files (configs/train) with their `extends` chains: each one's settings resolve, so a
  // key renamed in the trainer cannot leave a recipe that fails only hours into its script.
  const std::filesystem::path dir = std::filesystem::path(APNAV_SOURCE_DIR) / "configs" / "train";
  const std::string scenario = std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml";
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    auto r = run_apnav("train " + scenario + " --config " + e.path().string() + " --print-settings");
    EXPECT_EQ(r.exit_code, 0) << e.path() << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("mode: ")) << e.path();
  }
  EXPECT_GE(files, 7);
  auto paper = run_apnav("train " + scenario + " --config " + (dir / "active_grid_nt_paper_architecture.yaml").string() +
                         " --print-settings");
  EXPECT_THAT(paper.output, AllOf(HasSubstr("grid_encoder: resnet3d"), HasSubstr("grid_downsample: maxpool"),
                                  HasSubstr("mapping.local_map.free_space=projection")));
}

TEST(Cli, EveryShippedScenarioBindsItsPolicy) {
  // configs/shipped/*.yaml each name a committed model: `check` loads every one and binds it to its
  // scenario (inputs, grid, depth latent), so a scenario pointing at a missing or mismatched file fails.
  const std::filesystem::path dir = std::filesystem::path(APNAV_SOURCE_DIR) / "configs" / "shipped";
  std::string files;
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files += " " + e.path().string(), ++n;
  EXPECT_GE(n, 8);
  auto r = run_apnav("check" + files);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("active_grid_fast_full_budget.yaml: ok"));
}
#endif  // APNAV_WITH_TORCH

// ------------------------------------------------------------------ robots, meshes, worlds
TEST(Cli, CheckRobotsAndMeshWorlds) {
  const std::string src = APNAV_SOURCE_DIR;
  auto r = run_apnav("check " + src + "/robots/apnav_quadrotor.urdf " + src + "/worlds/station_hall.yaml " + src +
                     "/worlds/t_corridor.obj");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("mass 2.94 kg"), HasSubstr("camera_pitch_joint"), HasSubstr("[-60.0, 60.0] deg"),
                              HasSubstr("mesh world 'station_hall'"), HasSubstr("t_corridor.obj: ok")));
}

TEST(Cli, BadRobotsFailWithTheirReason) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"robots/no_inertia.urdf", "has no <inertial>"},
      {"robots/negative_mass.urdf", "negative"},
      {"robots/missing_link.urdf", "camera_yaw_link"},
      {"robots/nothere.urdf", "robot file not found"},
  };
  for (const auto& [file, what] : cases) {
    auto r = run_apnav("check " + kData + "/" + file);
    EXPECT_EQ(r.exit_code, 1) << file;
    EXPECT_THAT(r.output, AllOf(HasSubstr(file), HasSubstr(what))) << r.output;
  }
}

TEST(Cli, BadMeshesAndWorldsFailWithTheirReason) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"worlds/corrupt.stl", "cannot read mesh"},
      {"worlds/empty.obj", "empty.obj"},
      {"worlds/missing_mesh.yaml", "not_there.obj: mesh file not found"},
      {"worlds/empty_scene.yaml", "empty.obj"},
      {"worlds/nothing.gltf", "mesh file not found"},
  };
  for (const auto& [file, what] : cases) {
    auto r = run_apnav("check " + kData + "/" + file);
    EXPECT_EQ(r.exit_code, 1) << file << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(what)) << r.output;
  }
  auto ext = run_apnav("check " + kData + "/scenarios/ok.txt");
  EXPECT_EQ(ext.exit_code, 1);
  EXPECT_THAT(ext.output, HasSubstr("cannot check files of type '.txt'"));
}

TEST(Cli, RunSimulatesAndSavesTheResolvedScenario) {
  apnav::test::TempDir d;
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy random --steps 30 --envs 3 --out " +
                     d.path().string() + " --trajectory " + (d.path() / "traj.csv").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("3 envs x 30 control steps"), HasSubstr("env steps/s")));
  EXPECT_TRUE(std::filesystem::exists(d.path() / "scenario.resolved.yaml"));
  EXPECT_TRUE(std::filesystem::exists(d.path() / "traj.csv"));
  auto bad = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy teleport --steps 3");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("no plugin named 'apnav.policy.teleport'"));
}

TEST(Cli, RunVideoWritesAnMpeg4FileAndReportsBothExplorationMeasures) {
  apnav::test::TempDir d;
  const auto mp4 = d.path() / "ep.mp4";
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml --policy expert --steps 12 "
                     "--envs 1 --set env.episode_timeout_s=1 --video " + mp4.string() + " --out " + d.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("mean explored (the authors' measure)"), HasSubstr("off the direction of flight")));
  ASSERT_TRUE(std::filesystem::exists(mp4));
  EXPECT_GT(std::filesystem::file_size(mp4), 10000u);  // 13 frames of 1120 x 480
  std::ifstream in(mp4, std::ios::binary);
  char head[8] = {};
  in.read(head, 8);
  EXPECT_EQ(std::string(head + 4, 4), "ftyp");  // an ISO media (MP4) file
  auto bad = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --steps 2 --envs 1 --video-env 3 --video " +
                       mp4.string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("--video-env: env 3 does not exist"));
}

TEST(Cli, EpisodeLengthsBeyondAnyStepCountAreRefusedNotTruncated) {
  // Converted to control steps these overflow: every episode would time out after one step.
  for (const std::string v : {".inf", "2.2e8", ".nan"}) {
    auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --steps 1 --envs 1 --set env.episode_timeout_s=" + v);
    EXPECT_EQ(r.exit_code, 1) << v << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("episode_timeout_s")) << v;
  }
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --steps 1 --envs 1 --set env.episode_timeout_s=2.2e8");
  EXPECT_THAT(r.output, HasSubstr("more than the 100,000,000 control steps an episode may have"));
  apnav::test::TempDir d;
  auto e = run_apnav("eval --scenarios static --worlds station_hall --episodes 1 --world-timeout 1e300 --out " + (d.path() / "e").string());
  EXPECT_NE(e.exit_code, 0);
  EXPECT_THAT(e.output, HasSubstr("--world-timeout"));
}

TEST(Cli, RunsTheMachineCannotHoldAreRefusedAtTheStart) {
  apnav::test::TempDir d;
  // A mesh world whose automatic bounds are 601 x 601 x 80 m: its observed-voxel grid at 0.1 m would
  // have 2.9e10 cells. `apnav check` builds the simulation, so it says so too.
  d.write("huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 600 600 0\nv 601 600 0\nv 600 601 80\nf 1 2 3\nf 4 5 6\n");
  d.write("huge.yaml", "name: huge\nmeshes:\n  - {file: huge.obj}\nstart: [1.0, 1.0, 1.0]\ngoal: [5.0, 5.0, 1.0]\n");
  const auto scenario = d.write("scenario.yaml", "extends: " + std::string(APNAV_SOURCE_DIR) +
                                                     "/configs/base.yaml\nname: huge\nworld:\n  plugin: apnav.world.mesh\n  world: huge.yaml\n");
  for (const char* cmd : {"check ", "run --envs 1 --steps 1 "}) {
    auto r = run_apnav(cmd + scenario.string());
    EXPECT_EQ(r.exit_code, 1) << cmd << r.output;
    EXPECT_THAT(r.output, AllOf(HasSubstr("601 x 601 x 80 m: 6010 x 6010 x 800 = 2.89e+10 cells"),
                                HasSubstr("at most 2^31 cells"), HasSubstr("smaller bounds")))
        << cmd;
  }
  // 65,536 envs under a 4 GB address-space limit: refused at once, projected from the first env
  // (under AddressSanitizer without the limit: the machine's memory refuses them too).
  const std::string limit = apnav::test::kAddressSanitizer ? "" : "ulimit -v 4000000; ";
  auto e = apnav::test::run_command(limit + std::string(APNAV_CLI) + " run " + APNAV_SOURCE_DIR +
                                    "/configs/base.yaml --envs 65536 --steps 1");
  EXPECT_EQ(e.exit_code, 1) << e.output;
  EXPECT_THAT(e.output, AllOf(HasSubstr("65536 envs of scenario 'base' (measured on the first) needs"),
                              HasSubstr("this process can allocate"), HasSubstr("lower --envs")));
}

TEST(Cli, CheckRefusesAnEmptyScenarioAndSaysWhatAFragmentLacks) {
  apnav::test::TempDir d;
  d.write("empty.yaml", "");
  auto empty = run_apnav("check " + (d.path() / "empty.yaml").string());
  EXPECT_EQ(empty.exit_code, 1) << empty.output;
  EXPECT_THAT(empty.output, HasSubstr("the scenario is empty"));
  d.write("fragment.yaml", "observation:\n  grid: true\nencoder: {plugin: apnav.encoder.pooled_depth}\n");
  auto fragment = run_apnav("check " + (d.path() / "fragment.yaml").string());
  EXPECT_EQ(fragment.exit_code, 0) << fragment.output;
  EXPECT_THAT(fragment.output, HasSubstr("not runnable on its own: no robot, world, dynamics, controller"));
  auto base = run_apnav("check " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml");
  EXPECT_EQ(base.exit_code, 0) << base.output;
  EXPECT_THAT(base.output, Not(HasSubstr("not runnable")));
}

TEST(Cli, RunTrajectoryOnAFullDiskFailsWithTheFile) {
  // /dev/full accepts the open and fails every write: the rows must not vanish with exit 0.
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy hover --steps 200 --envs 4 --trajectory /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, AllOf(HasSubstr("/dev/full"), HasSubstr("disk full?")));
}

TEST(Cli, RunTrajectoryEndsEachEpisodeWithItsOutcomeAndState) {
  // Episodes of 1 s (10 steps), 3 of them in 2 envs: the episode-end rows carry the outcome and the
  // episode's own last state, and the env left without an episode writes no rows.
  apnav::test::TempDir d;
  const auto csv = (d.path() / "traj.csv").string();
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) +
                     "/configs/base.yaml --policy hover --steps 100 --envs 2 --episodes 3 --set env.episode_timeout_s=1"
                     " --trajectory " + csv + " --out " + d.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto rows = apnav::test::read_csv(csv);
  ASSERT_EQ(rows.size(), 1u + 30u);
  ASSERT_EQ(rows[0].front(), "step");
  ASSERT_EQ(rows[0].back(), "outcome");
  std::vector<std::string> ends;  // "step/env/episode/outcome" of every row not running
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size()) << "row " << i;
    if (rows[i].back() != "running") ends.push_back(rows[i][0] + "/" + rows[i][1] + "/" + rows[i][2] + "/" + rows[i].back());
    EXPECT_NE(rows[i][2], "3") << "row " << i << ": no episode 3 was started";
  }
  EXPECT_THAT(ends, ::testing::ElementsAre("9/0/0/timeout", "9/1/1/timeout", "19/0/2/timeout"));
  // The ending row holds the episode's last state: next to its step 8, not to the next episode's start.
  auto moved = [&](std::size_t a, std::size_t b) {
    double d2 = 0.0;
    for (int k = 3; k < 6; ++k) d2 += std::pow(std::stod(rows[a][k]) - std::stod(rows[b][k]), 2);
    return std::sqrt(d2);
  };
  EXPECT_LT(moved(1 + 2 * 9, 1 + 2 * 8), 0.2);
  EXPECT_GT(moved(1 + 2 * 10, 1 + 2 * 9), 0.2);  // episode 2 starts elsewhere
  EXPECT_EQ(rows[1 + 2 * 10][2], "2");
}

TEST(Cli, WorldExportWritesWorldsThatLoadBack) {
  apnav::test::TempDir d;
  auto r = run_apnav("world export all --out " + d.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto c = run_apnav("check " + (d.path() / "cluttered_corridor.yaml").string() + " " +
                     (d.path() / "t_corridor.yaml").string() + " " + (d.path() / "station_hall.yaml").string());
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(run_apnav("world export atlantis --out " + d.path().string()).exit_code, 0);
}

TEST(Cli, SaveFramesWritesPictures) {
  apnav::test::TempDir d;
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy hover --steps 3 --envs 1 --out " +
                     d.path().string() + " --save-frames " + (d.path() / "frames").string() + " --frame-steps 0,2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"env0_step0000_depth.png", "env0_step0000_grid.png", "env0_step0000_map.png", "env0_step0002_map.png"})
    EXPECT_TRUE(std::filesystem::exists(d.path() / "frames" / f)) << f;
  auto bad = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy hover --steps 1 --envs 1 --out " +
                       d.path().string() + " --save-frames " + d.path().string() + " --frame-envs 5");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("--frame-envs: env 5 does not exist"));
}

TEST(Cli, CheckValidatesAllNineVariants) {
  const std::string v = std::string(APNAV_SOURCE_DIR) + "/configs/variants/";
  std::string files;
  for (const char* n : {"static", "static_fov", "static_grid", "static_grid_fov", "active", "active_fov", "active_grid",
                        "active_grid_fov", "active_grid_nt"})
    files += " " + v + n + ".yaml";
  auto r = run_apnav("check" + files);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n') > 9, true);
  EXPECT_THAT(r.output, HasSubstr("ok: scenario 'active_grid_nt'"));
}

#ifdef APNAV_WITH_TORCH
TEST(Cli, AnInt8EncoderAsTheProcesssFirstLibTorchUserRunsAndExitsCleanly) {
  // Its packed weights are freed at exit through LibTorch's CPU allocator of that moment: allocated
  // before apnav's caching allocator was installed, they aborted the process (double free).
  auto r = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --policy random --steps 5 --envs 2 --set "
                     "'encoder={plugin: apnav.encoder.dce, weights: " + std::string(APNAV_SOURCE_DIR) +
                     "/models/dce_cpu_v1.pt, precision: int8}'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 envs x 5 control steps"));
}

TEST(Cli, TheShippedPolicyScenarioLoadsItsModels) {
  // configs/shipped/active_grid_nt.yaml names models/dce_cpu_v1.pt and models/policy_active_grid_nt.pt;
  // check binds every plugin, so both files are loaded and the policy's inputs match the scenario.
  auto r = run_apnav("check " + std::string(APNAV_SOURCE_DIR) + "/configs/shipped/active_grid_nt.yaml");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  auto run = run_apnav("run " + std::string(APNAV_SOURCE_DIR) + "/configs/shipped/active_grid_nt.yaml --envs 2 --steps 5 --out " +
                       (std::filesystem::temp_directory_path() / "apnav_shipped_run").string());
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

TEST(Cli, ATableIVariantByNameIsEvaluatedWithItsShippedPolicy) {
  // configs/table1/NAME.yaml: the variant as the campaign trained it, with its policy. `check` binds
  // the policy to the scenario, so each shipped model is loaded and its inputs match its variant's.
  const std::filesystem::path dir = std::filesystem::path(APNAV_SOURCE_DIR) / "configs" / "table1";
  std::string present;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string n = e.path().stem().string();
    if (std::filesystem::exists(std::filesystem::path(APNAV_SOURCE_DIR) / "models" / "table1" / ("policy_" + n + "_seed0.pt")))
      present += " " + e.path().string();
  }
  ASSERT_THAT(present, HasSubstr("static.yaml")) << "models/table1/policy_static_seed0.pt is shipped";
  auto check = run_apnav("check" + present);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  // A name is looked up in configs/table1 first: `--scenarios static` is the trained Static.
  apnav::test::TempDir d;
  auto e = run_apnav("eval --scenarios static --obstacles 0 --episodes 2 --envs 2 --threads 1 --no-progress --out " +
                     (d.path() / "e").string());
  ASSERT_EQ(e.exit_code, 0) << e.output;
  std::ifstream in(d.path() / "e" / "summary.json");
  const std::string summary((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(summary, HasSubstr("configs/table1/static.yaml"));
  // A variant whose model is not there (not trained yet, or a wrong path) is refused, naming it.
  d.write("untrained.yaml", "extends: " + (dir / "static.yaml").string() + "\npolicy: {model: policy_not_trained.pt}\n");
  auto missing = run_apnav("check " + (d.path() / "untrained.yaml").string());
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_THAT(missing.output, AllOf(HasSubstr("untrained.yaml:2:"), HasSubstr("policy.model (plugin 'apnav.policy.actor_critic'): "),
                                    HasSubstr("policy_not_trained.pt: policy file not found")));
  // The same for the DCE encoder's weights (the DCE row's depth input).
  d.write("no_dce.yaml", "extends: " + (dir / "active_grid_nt_dce.yaml").string() +
                             "\npolicy: {model: " + (std::filesystem::path(APNAV_SOURCE_DIR) / "models/table1/policy_static_seed0.pt").string() +
                             "}\nencoder: {weights: dce_not_trained.pt}\n");
  auto no_dce = run_apnav("check " + (d.path() / "no_dce.yaml").string());
  EXPECT_EQ(no_dce.exit_code, 1) << no_dce.output;
  EXPECT_THAT(no_dce.output, AllOf(HasSubstr("no_dce.yaml:3:"), HasSubstr("encoder.weights (plugin 'apnav.encoder.dce'): "),
                                   HasSubstr("dce_not_trained.pt")));
}

TEST(Cli, ANetworkPolicysEpisodesDoNotDependOnTheEnvsOrRanks) {
  // LibTorch's kernels round a row differently with the batch's size: the actor-critic infers in
  // chunks of one size, so the episodes, not only their summary, are the same in one process with
  // any --envs and thread counts and over two MPI ranks (the grid network of Active+Grid+n_t). 11
  // envs: one full chunk of 8 and a padded one, the recurrent state of both carried over the steps.
  ASSERT_EQ(apnav::test::run_command("command -v mpirun").exit_code, 0) << "mpirun (openmpi-bin) is required";
  apnav::test::TempDir d;
  const std::string common = " eval --scenarios active_grid_nt --obstacles 30 --episodes 11 --seed 2"
                             " --set env.episode_timeout_s=5 --no-progress --out ";
  auto sorted_rows = [&](const std::string& name) {
    std::ifstream in(d.path() / name / "episodes.csv");
    std::vector<std::string> rows;
    for (std::string line; std::getline(in, line);) rows.push_back(line);
    std::sort(rows.begin(), rows.end());
    return rows;
  };
  auto a = run_apnav(common + (d.path() / "eleven").string() + " --envs 11 --threads 2 --set policy.threads=2");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  auto b = run_apnav(common + (d.path() / "three").string() + " --envs 3 --threads 1 --set policy.threads=1");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  auto c = apnav::test::run_command(apnav::test::mpirun(2) + APNAV_CLI + common + (d.path() / "ranks").string() +
                                    " --envs 4 --threads 1 --set policy.threads=1");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto eleven = sorted_rows("eleven");
  ASSERT_EQ(eleven.size(), 12u);  // the header and 11 episodes
  EXPECT_EQ(eleven, sorted_rows("three"));
  EXPECT_EQ(eleven, sorted_rows("ranks"));
}
#endif

TEST(Scripts, Table1SplitRefusesSummariesWithoutCellsAndSplitsByVariant) {
  // scripts/table1_split.py (scripts/table1_all.sh): a bad summary is named and nothing is written.
  if (apnav::test::run_command("command -v python3").exit_code != 0) GTEST_SKIP() << "python3 is not installed";
  apnav::test::TempDir d;
  const std::string split = "python3 " + std::string(APNAV_SOURCE_DIR) + "/scripts/table1_split.py ";
  const std::string out = (d.path() / "out").string();
  d.write("empty.json", R"({"seed": 0, "cells": []})");
  auto empty = apnav::test::run_command(split + (d.path() / "empty.json").string() + " " + out);
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_THAT(empty.output, AllOf(HasSubstr("empty.json"), HasSubstr("non-empty list 'cells'")));
  d.write("nameless.json", R"({"cells": [{"column": "30"}]})");
  auto nameless = apnav::test::run_command(split + (d.path() / "nameless.json").string() + " " + out);
  EXPECT_EQ(nameless.exit_code, 1);
  EXPECT_THAT(nameless.output, AllOf(HasSubstr("nameless.json"), HasSubstr("cells[0] has no 'variant'")));
  EXPECT_FALSE(std::filesystem::exists(out));
  d.write("two.json", R"({"seed": 0, "cells": [{"variant": "static", "column": "0"}, {"variant": "active", "column": "0"},
                                                {"variant": "static", "column": "30"}]})");
  auto two = apnav::test::run_command(split + (d.path() / "two.json").string() + " " + out);
  ASSERT_EQ(two.exit_code, 0) << two.output;
  std::ifstream in(d.path() / "out" / "static_seed0.json");
  const std::string statics((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(statics, AllOf(HasSubstr("\"30\""), HasSubstr("\"seed\": 0"), Not(HasSubstr("active"))));
  EXPECT_TRUE(std::filesystem::exists(d.path() / "out" / "active_seed0.json"));
}

TEST(Scripts, ParkRunSavesAndRestoresARunsResumablePartAndRefusesWhatItCannotDo) {
  // scripts/park_run.sh (docs/LEARNING.md, "Runs that outlive a machine"), parking in a temporary folder.
  apnav::test::TempDir d;
  const std::string park = "APNAV_PARK_DIR=" + (d.path() / "parked").string() + " bash " + std::string(APNAV_SOURCE_DIR) +
                           "/scripts/park_run.sh ";
  const auto run = d.path() / "runs" / "r1";
  std::filesystem::create_directories(run);
  for (const char* f : {"checkpoint_latest.pt", "scenario.yaml", "train.yaml"}) d.write(std::string("runs/r1/") + f, f);
  auto incomplete = apnav::test::run_command(park + "save " + run.string());
  EXPECT_EQ(incomplete.exit_code, 2);
  EXPECT_THAT(incomplete.output, HasSubstr("r1/metrics.csv: no such file"));
  d.write("runs/r1/metrics.csv", "iteration,env_steps\n1,4096\n2,8192\n");
  auto saved = apnav::test::run_command(park + "save " + run.string());
  ASSERT_EQ(saved.exit_code, 0) << saved.output;
  EXPECT_THAT(saved.output, HasSubstr("at iteration 2"));
  auto over = apnav::test::run_command(park + "restore " + run.string());
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_THAT(over.output, HasSubstr("the run is here already"));
  const auto elsewhere = d.path() / "other" / "r1";
  auto restored = apnav::test::run_command(park + "restore " + elsewhere.string());
  ASSERT_EQ(restored.exit_code, 0) << restored.output;
  std::ifstream in(elsewhere / "checkpoint_latest.pt");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), "checkpoint_latest.pt");
  auto nothing = apnav::test::run_command(park + "restore " + (d.path() / "runs" / "r2").string());
  EXPECT_EQ(nothing.exit_code, 2);
  EXPECT_THAT(nothing.output, HasSubstr("nothing parked for"));
  // A run whose last component says little is parked under a name of its own.
  const auto nested = d.path() / "runs" / "study" / "policy";
  std::filesystem::create_directories(nested);
  for (const char* f : {"checkpoint_latest.pt", "scenario.yaml", "train.yaml", "metrics.csv"})
    std::filesystem::copy_file(run / f, nested / f);
  auto named = apnav::test::run_command(park + "save " + nested.string() + " study");
  ASSERT_EQ(named.exit_code, 0) << named.output;
  EXPECT_TRUE(std::filesystem::exists(d.path() / "parked" / "study" / "checkpoint_latest.pt"));
  EXPECT_FALSE(std::filesystem::exists(d.path() / "parked" / "policy"));
  auto back = apnav::test::run_command(park + "restore " + (d.path() / "again" / "policy").string() + " study");
  ASSERT_EQ(back.exit_code, 0) << back.output;
  EXPECT_TRUE(std::filesystem::exists(d.path() / "again" / "policy" / "train.yaml"));
  auto escape = apnav::test::run_command(park + "save " + nested.string() + " ../up");
  EXPECT_EQ(escape.exit_code, 2);
  EXPECT_THAT(escape.output, HasSubstr("expected one folder name"));
  auto bogus = apnav::test::run_command(park + "stash " + run.string());
  EXPECT_EQ(bogus.exit_code, 2);
  EXPECT_THAT(bogus.output, HasSubstr("expected save or restore"));
}

TEST(Cli, CheckBindsThePluginsToTheRobot) {
  apnav::test::TempDir d;
  d.write("s.yaml", "extends: " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml\n"
                    "camera_actuator: {pitch_joint: camera_tilt_joint}\n");
  auto r = run_apnav("check " + (d.path() / "s.yaml").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, AllOf(HasSubstr("no joint named 'camera_tilt_joint'"), HasSubstr("camera_pitch_joint")));
  auto ok = run_apnav("check " + std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("simulation: ok (observation 84 values + the 21^3 grid)"));
}

TEST(Cli, RunEpisodesRunsUntilTheyAreDoneOrSaysWhatStoppedIt) {
  const std::string base = std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml --envs 4 --episodes 6";
  auto all = run_apnav("run " + base);  // 6 hover episodes of 100 steps on 4 envs: more than 100 steps
  EXPECT_EQ(all.exit_code, 0) << all.output;
  EXPECT_THAT(all.output, HasSubstr("episodes finished: 6 "));
  auto cut = run_apnav("run " + base + " --steps 20");
  EXPECT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_THAT(cut.output, HasSubstr("stopped by --steps 20 after 0 of the 6 episodes asked for"));
}
