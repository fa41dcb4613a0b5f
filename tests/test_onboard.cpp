// The robot-side pipeline (apnav node policy's core) against the simulator: fed a simulated env's
// odometry, camera angles, goal and depth pixels, it must build the same local grid, assemble the
// same state vector and produce the same command as the simulator's own loop.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apnav/error.hpp"
#include "apnav/sim/onboard.hpp"
#include "apnav/sim/vec_env.hpp"
#include "probe_policy.hpp"
#include "sim_support.hpp"

using namespace apnav;
using ::testing::HasSubstr;

namespace {

Scenario variant(std::vector<std::string> overrides) {
  const auto exact = test::exact_observation_overrides();
  overrides.insert(overrides.end(), exact.begin(), exact.end());
  return Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml", overrides,
                        test::builtin_registry());
}

}  // namespace

TEST(OnboardPipeline, SeesWhatTheSimulatorShowsAndCommandsWhatItFlies) {
  Scenario sc = variant({"world.num_obstacles=20"});
  RobotModel robot = RobotModel::load(test::kRobot);
  VecEnv::Options o;
  o.num_envs = 1;
  o.threads = 1;
  VecEnv env(sc, robot, o);
  test::ProbePolicy in_sim, onboard_policy;
  in_sim.configure(1);
  OnboardPipeline onboard(sc, robot, onboard_policy);
  EXPECT_TRUE(onboard.needs_depth());
  EXPECT_TRUE(onboard.observes_grid());
  EXPECT_TRUE(onboard.has_camera_actuator());
  std::vector<float> actions(kActionDim);
  int episodes = 0, occupied_seen = 0;
  for (int step = 0; step < 150; ++step) {
    const Env& e = env.env(0);
    if (e.step == 0) onboard.reset();
    OnboardPipeline::Inputs in;
    in.vehicle = e.vehicle;
    in.gimbal = e.perception.gimbal;
    in.goal = e.layout.goal;
    in.depth = e.perception.depth.metres;
    const Command command = onboard.step(in);
    in_sim.act(env.observations(), actions);
    ASSERT_EQ(onboard_policy.last_state, in_sim.last_state) << "state vector differs at step " << step;
    ASSERT_EQ(onboard_policy.last_grid, in_sim.last_grid) << "local grid differs at step " << step;
    for (auto c : in_sim.last_grid) occupied_seen += c == LocalGrid::kOccupied;
    env.step(actions);
    if (env.finished().empty()) {
      const auto flown = env.env(0).action;
      const auto mine = command.as_array();
      for (int k = 0; k < 6; ++k) ASSERT_EQ(mine[static_cast<std::size_t>(k)], flown[static_cast<std::size_t>(k)]) << "step " << step;
    }
    episodes += static_cast<int>(env.finished().size());
  }
  EXPECT_GE(episodes, 1);          // the comparison crossed an episode boundary (map and memory reset)
  EXPECT_GT(occupied_seen, 100);   // and the grids compared held obstacles
}

TEST(OnboardPipeline, LeavesOutTheGroundTruthMapperAndAddsNoSimulatedDrift) {
  // With odometry drift configured, the simulator's map drifts; the robot's takes its odometry as is.
  Scenario sc = Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml",
                               {"mapping.local_map.odometry_drift.position_walk=0.5"}, test::builtin_registry());
  RobotModel robot = RobotModel::load(test::kRobot);
  test::ProbePolicy p;
  OnboardPipeline onboard(sc, robot, p);
  VecEnv::Options o;
  o.num_envs = 1;
  VecEnv env(sc, robot, o);
  const Env& e = env.env(0);
  OnboardPipeline::Inputs in{e.vehicle, e.perception.gimbal, e.layout.goal, e.perception.depth.metres, nullptr};
  onboard.step(in);
  EXPECT_FALSE(onboard.perception().has_exploration);  // ground truth left out
  EXPECT_TRUE(onboard.perception().has_local_grid);
  // The same frame twice from the same pose: without drift the grid does not move.
  const auto first = onboard.perception().local_grid.cells;
  onboard.step(in);
  EXPECT_EQ(onboard.perception().local_grid.cells, first);
}

TEST(OnboardPipeline, RefusesDepthOfTheWrongSize) {
  Scenario sc = variant({});
  RobotModel robot = RobotModel::load(test::kRobot);
  test::ProbePolicy p;
  OnboardPipeline onboard(sc, robot, p);
  std::vector<float> small(10, 1.0f);
  OnboardPipeline::Inputs in;
  in.depth = small;
  try {
    onboard.step(in);
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_THAT(err.what(), HasSubstr("10 pixels"));
  }
}
