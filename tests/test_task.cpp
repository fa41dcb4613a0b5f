// Reward terms (both forms) against hand-computed values, termination labels, the FOV filter on
// constructed frusta, the observation layout against the docs, the variants and the expert.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <regex>

#include "apnav/plugin/policy.hpp"
#include "apnav/rng.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/sim/vec_env.hpp"
#include "sim_support.hpp"

using apnav::LocalGrid;
using apnav::RewardContext;
using apnav::RewardValue;
using apnav::Vec3;
using ::testing::HasSubstr;

namespace {

RewardValue term(const std::string& name, const std::string& cfg, const RewardContext& ctx) {
  auto t = apnav::test::make_plugin<apnav::RewardTerm>(name, cfg);
  auto s = t->make_state();
  t->reset(s.get());
  return t->compute(s.get(), ctx);
}

RewardContext distances(double prev, double now, bool first = false) {
  static apnav::Perception p;
  RewardContext c;
  c.perception = &p;
  c.previous_goal_distance = prev;
  c.goal_distance = now;
  c.first_step = first;
  return c;
}

}  // namespace

TEST(Rewards, ProgressPaperForm) {
  const auto r = term("apnav.reward.progress", "{}", distances(5.0, 4.5));
  EXPECT_NEAR(r.value, 10.0 * 0.5 + 10.0 * std::exp(-4.5 * 4.5), 1e-12);
  EXPECT_FALSE(r.overrides);
  const auto near = term("apnav.reward.progress", "lambda_d: 2\nlambda_e: 3\nalpha: 0.5\n", distances(1.0, 1.2));
  EXPECT_NEAR(near.value, 2.0 * -0.2 + 3.0 * std::exp(-0.5 * 1.44), 1e-12);
  // No distance term on the first step.
  EXPECT_NEAR(term("apnav.reward.progress", "{}", distances(100, 4.5, true)).value, 10.0 * std::exp(-20.25), 1e-12);
}

TEST(Rewards, ProgressReferenceForm) {
  const double g = 5.0 * std::exp(-1.0 * 0.25) + 5.0 * std::exp(-5.0 * 0.25);
  EXPECT_NEAR(term("apnav.reward.progress", "form: reference", distances(1.0, 0.5)).value, 10.0 * 0.5 + g, 1e-12);
  const double g2 = 5.0 * std::exp(-1.0) + 5.0 * std::exp(-5.0);
  EXPECT_NEAR(term("apnav.reward.progress", "form: reference", distances(0.5, 1.0)).value, 20.0 * -0.5 + g2, 1e-12);
}

TEST(Rewards, SmoothnessBothForms) {
  RewardContext c = distances(1, 1);
  c.action = {0.1, -0.2, 0.0, 0.5, 0.3, 0.0};
  c.previous_action = {0.0, 0.0, 0.0, 0.0, 0.0, 0.1};
  EXPECT_NEAR(term("apnav.reward.smoothness", "{}", c).value, -0.01 * (0.1 + 0.2 + 0.5 + 0.3 + 0.1), 1e-12);
  EXPECT_NEAR(term("apnav.reward.smoothness", "lambda_a: [1, 0, 0, 0, 0, 2]", c).value, -(0.1 + 2 * 0.1), 1e-12);
  double ref = 0;
  for (double d : {0.1, -0.2, 0.0, 0.5, 0.3, -0.1}) ref += 0.01 * 0.25 * (std::exp(-5 * d * d) - 1);
  EXPECT_NEAR(term("apnav.reward.smoothness", "form: reference", c).value, ref, 1e-12);
}

TEST(Rewards, InformationGainBothForms) {
  apnav::Perception p;
  p.has_exploration = true;
  p.exploration = {1000, 5000, 100000};
  RewardContext c = distances(1, 1);
  c.perception = &p;
  EXPECT_NEAR(term("apnav.reward.info_gain", "lambda_g: 0.001", c).value, 1.0, 1e-12);
  // Reference: one step late. First step: the reset frame (5000 - 1000 observed before this step).
  auto t = apnav::test::make_plugin<apnav::RewardTerm>("apnav.reward.info_gain", "form: reference");
  auto s = t->make_state();
  t->reset(s.get());
  c.first_step = true;
  EXPECT_NEAR(t->compute(s.get(), c).value, 100.0 * 4000 / 100000, 1e-12);
  c.first_step = false;
  p.exploration = {500, 5500, 100000};
  EXPECT_NEAR(t->compute(s.get(), c).value, 100.0 * 1000 / 100000, 1e-12);  // the previous step's 1000
  EXPECT_NEAR(t->compute(s.get(), c).value, 100.0 * 500 / 100000, 1e-12);
  // Without the ground-truth plugin the term says what it needs.
  apnav::Perception none;
  c.perception = &none;
  EXPECT_THROW(term("apnav.reward.info_gain", "{}", c), apnav::ConfigError);
}

TEST(Rewards, ProximityBothForms) {
  apnav::Perception p;
  p.has_local_grid = true;
  p.local_grid.cells.fill(apnav::LocalGrid::kFree);
  RewardContext c = distances(1, 1);
  c.perception = &p;
  auto at = [&](int i, int j, int k) -> std::uint8_t& {
    return p.local_grid.cells[static_cast<std::size_t>(apnav::LocalGrid::index(10 + i, 10 + j, 10 + k))];
  };
  EXPECT_DOUBLE_EQ(term("apnav.reward.proximity", "{}", c).value, 0.0);
  at(4, 0, 0) = apnav::LocalGrid::kOccupied;  // 0.4 m: inside the sphere
  at(0, -3, 0) = apnav::LocalGrid::kUnknown;  // unknown counts too
  at(3, 3, 0) = apnav::LocalGrid::kOccupied;  // 0.42 m: outside the sphere, inside the cube
  EXPECT_NEAR(term("apnav.reward.proximity", "lambda_p: 0.5", c).value, -0.5 * 2, 1e-12);
  const auto ref = term("apnav.reward.proximity", "form: reference", c);
  EXPECT_TRUE(ref.overrides);
  EXPECT_NEAR(ref.value, -1.0 - 2.0 / 343.0, 1e-12);  // (4,0,0) is outside the 7^3 block
}

TEST(Rewards, BrakingPenalisesClosingFasterThanTheRobotCanStop) {
  apnav::Perception p;
  p.has_local_grid = true;
  p.local_grid.cells.fill(apnav::LocalGrid::kFree);
  apnav::VehicleState v;
  RewardContext c = distances(1, 1);
  c.perception = &p;
  c.vehicle = &v;
  auto at = [&](int i, int j, int k) -> std::uint8_t& {
    return p.local_grid.cells[static_cast<std::size_t>(apnav::LocalGrid::index(10 + i, 10 + j, 10 + k))];
  };
  const std::string cfg = "weight: 2";
  v.velocity = Vec3(1, 0, 0);
  EXPECT_DOUBLE_EQ(term("apnav.reward.braking", cfg, c).value, 0.0);  // nothing mapped
  at(5, 0, 0) = apnav::LocalGrid::kOccupied;
  at(-2, 0, 0) = apnav::LocalGrid::kOccupied;  // behind: the robot moves away from it
  at(0, 4, 0) = apnav::LocalGrid::kUnknown;    // unknown cells do not count
  // 0.5 m ahead: clearance 0.5 - 0.25 (box) - 0.05 (half a cell) = 0.2 m; allowed (0.2 - 0.05) / 0.5 s.
  const auto r = term("apnav.reward.braking", cfg, c);
  EXPECT_FALSE(r.overrides);
  EXPECT_NEAR(r.value, -2.0 * (1.0 - 0.3), 1e-12);
  v.velocity = Vec3(0.2, 0, 0);  // slow enough
  EXPECT_DOUBLE_EQ(term("apnav.reward.braking", cfg, c).value, 0.0);
  v.velocity = Vec3(0, 1, 0);  // passing it sideways
  EXPECT_DOUBLE_EQ(term("apnav.reward.braking", cfg, c).value, 0.0);
  // The grid's axes turned 90 deg in yaw: world +y is the grid's +x, straight at the cell.
  p.local_grid_attitude = apnav::quat_from_euler(0.0, 0.0, apnav::kPi / 2);
  EXPECT_NEAR(term("apnav.reward.braking", cfg, c).value, -2.0 * 0.7, 1e-12);
  EXPECT_NEAR(term("apnav.reward.braking", cfg + "\nstop_time: 0.25\nmargin: 0", c).value, -2.0 * (1.0 - 0.8), 1e-12);
  apnav::Perception none;
  c.perception = &none;
  EXPECT_THROW(term("apnav.reward.braking", cfg, c), apnav::ConfigError);
}

TEST(Rewards, CollisionBothForms) {
  RewardContext c = distances(1, 1);
  c.outcome = apnav::Outcome::kCrash;
  auto paper = term("apnav.reward.collision", "{}", c);
  EXPECT_DOUBLE_EQ(paper.value, -2.0);
  EXPECT_FALSE(paper.overrides);
  auto ref = term("apnav.reward.collision", "form: reference", c);
  EXPECT_TRUE(ref.overrides);
  EXPECT_GT(ref.priority, 1);
  c.outcome = apnav::Outcome::kSuccess;
  EXPECT_DOUBLE_EQ(term("apnav.reward.collision", "success_bonus: 5", c).value, 5.0);
}

namespace {
std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}
std::string wall_task(const std::string& extra) {
  return "name: task\nseed: 3\nrobot: " + apnav::test::kRobot + "\nenv: {num_envs: 1, threads: 1, episode_timeout_s: 3}\n"
         "world: {plugin: apnav.world.corridor, num_obstacles: 0, lower_min: [-5, -3, -2], lower_max: [-5, -3, -2],"
         " upper_min: [5, 3, 2], upper_max: [5, 3, 2], start_region: {min: [0.5, 0.5, 0.5], max: [0.5, 0.5, 0.5]},"
         " start_yaw: [0, 0], goal_region: {min: [0.52, 0.5, 0.5], max: [0.52, 0.5, 0.5]}}\n"
         "dynamics: {plugin: apnav.dynamics.quadrotor, disturbance: {distribution: none}, initial_velocity: 0, initial_body_rates: 0}\n"
         "controller: {plugin: apnav.controller.lee_velocity, randomization: 0}\n"
         "action_filters: {scale: {plugin: apnav.action_filter.scale}}\n" + extra;
}
}  // namespace

TEST(Termination, SuccessOnReachOrOnlyAtTheTimeout) {
  // The goal is 0.2 m from the start: reached at once with the paper's rule...
  auto reach = apnav::test::scenario_from(wall_task(""));
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  apnav::VecEnv a(reach, robot);
  std::vector<float> hover(6, 0.0f);
  a.step(hover);
  ASSERT_EQ(a.finished().size(), 1u);
  EXPECT_EQ(a.finished()[0].outcome, apnav::Outcome::kSuccess);
  EXPECT_EQ(a.finished()[0].steps, 1);
  EXPECT_FALSE(a.finished()[0].truncated) << "an arrival ends the episode: nothing to bootstrap";
  // ...and only at the 3 s timeout with the reference's.
  auto late = apnav::test::scenario_from(
      replaced(wall_task(""), "episode_timeout_s: 3", "episode_timeout_s: 3, success_rule: at_timeout"));
  apnav::VecEnv b(late, robot);
  int steps = 0;
  while (b.finished().empty()) {
    b.step(hover);
    ++steps;
  }
  EXPECT_EQ(steps, 30);
  EXPECT_EQ(b.finished()[0].outcome, apnav::Outcome::kSuccess);
  EXPECT_TRUE(b.finished()[0].truncated) << "a success at the time limit was cut there: learners bootstrap it";
  // A time-out is truncated under either rule.
  auto far = apnav::test::scenario_from(replaced(wall_task(""), "goal_region: {min: [0.52, 0.5, 0.5], max: [0.52, 0.5, 0.5]}",
                                                 "goal_region: {min: [0.9, 0.5, 0.5], max: [0.9, 0.5, 0.5]}"));
  apnav::VecEnv c(far, robot);
  while (c.finished().empty()) c.step(hover);
  EXPECT_EQ(c.finished()[0].outcome, apnav::Outcome::kTimeout);
  EXPECT_TRUE(c.finished()[0].truncated);
}

TEST(Termination, ACrashIsNeverAlsoASuccessAndItsRewardIsTheCrashOverride) {
  // Fly at the front wall with the goal beside the wall: the crash step is labelled crash only.
  auto s = apnav::test::scenario_from(replaced(
      replaced(wall_task("rewards:\n  progress: {plugin: apnav.reward.progress, form: reference}\n"
                         "  collision: {plugin: apnav.reward.collision, form: reference}\n"),
               "goal_region: {min: [0.52, 0.5, 0.5], max: [0.52, 0.5, 0.5]}",
               "goal_region: {min: [0.5, 0.95, 0.5], max: [0.5, 0.95, 0.5]}"),
      "episode_timeout_s: 3", "episode_timeout_s: 30"));
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  apnav::VecEnv env(s, robot);
  std::vector<float> forward = {1, 0, 0, 0, 0, 0};
  while (env.finished().empty()) env.step(forward);
  EXPECT_EQ(env.finished()[0].outcome, apnav::Outcome::kCrash);
  EXPECT_FALSE(env.finished()[0].truncated);
  EXPECT_FLOAT_EQ(env.rewards()[0], -2.0f);  // the override replaces progress
  ASSERT_EQ(env.reward_terms(), (std::vector<std::string>{"progress", "collision"}));
  EXPECT_LT(env.finished()[0].term_sums[0], 0.0);  // flying away from the goal, logged though overridden
  EXPECT_DOUBLE_EQ(env.finished()[0].term_sums[1], -2.0);
}

TEST(CrashView, AWallFlownAtIsSeenAndOneBackedIntoIsNot) {
  // The camera looks along +x (no actuator: the mount's direction). Flying at the front wall (x = 5)
  // its contact (a corner of the 0.5 m collision box) is in the frames until it comes nearer than the image's edge and the
  // depth's minimum range; backing into the rear wall (x = -5) it is in none.
  const std::string camera = "sensors: {depth: {plugin: apnav.sensor.depth_camera}}\n"
                             "mapping: {local_map: {plugin: apnav.mapping.local_map}}\n";
  auto crash_into = [&](float vx) {
    auto s = apnav::test::scenario_from(replaced(replaced(wall_task(camera), "goal_region: {min: [0.52, 0.5, 0.5], max: [0.52, 0.5, 0.5]}",
                                                          "goal_region: {min: [0.5, 0.95, 0.5], max: [0.5, 0.95, 0.5]}"),
                                                 "episode_timeout_s: 3", "episode_timeout_s: 30"));
    apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
    apnav::VecEnv env(s, robot);
    std::vector<float> action = {vx, 0, 0, 0, 0, 0};
    while (env.finished().empty()) env.step(action);
    EXPECT_EQ(env.finished()[0].outcome, apnav::Outcome::kCrash);
    return env.finished()[0].crash_view;
  };
  const apnav::CrashView ahead = crash_into(1.0f);
  ASSERT_TRUE(ahead.located);
  EXPECT_NEAR(ahead.contact_W.x(), 5.0, 0.1);  // on the wall
  EXPECT_TRUE(ahead.seen());
  EXPECT_GT(ahead.last_seen_s, 0.0);
  EXPECT_LT(ahead.last_seen_s, 1.0) << "shown until less than a second before the contact";
  EXPECT_LT(ahead.off_axis_deg, 90.0);
  EXPECT_LT(ahead.off_travel_deg, 20.0) << "flown straight at the wall";
  EXPECT_EQ(ahead.own_map_state, apnav::LocalGrid::kOccupied) << "the robot's map holds the wall it saw";
  const apnav::CrashView behind = crash_into(-1.0f);
  ASSERT_TRUE(behind.located);
  EXPECT_NEAR(behind.contact_W.x(), -5.0, 0.1);
  EXPECT_FALSE(behind.seen());
  EXPECT_GT(behind.off_axis_deg, 120.0);
  EXPECT_EQ(behind.own_map_state, apnav::LocalGrid::kUnknown);
  EXPECT_LT(behind.off_travel_deg, 20.0);
}

TEST(CrashView, TheContactIsOnTheTouchedFaceAndAHiddenFaceIsNotShown) {
  // Two slabs across the x axis, 0.2 m thick: at x = 2, 2 m wide, and at x = 4, 6 m wide.
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  apnav::World world;
  for (double x : {2.0, 4.0}) {
    apnav::WorldObject slab;
    slab.size = Vec3(0.2, x == 2.0 ? 2.0 : 6.0, 2.0);
    slab.T_W_O = apnav::Pose(Eigen::Translation3d(x, 0.0, 0.0));
    world.add(slab);
  }
  world.finalize();
  apnav::RobotCollider collider(robot);
  EXPECT_FALSE(collider.contact(world, apnav::Pose(Eigen::Translation3d(0.0, 0.0, 0.0))).has_value());
  const auto on_far = collider.contact(world, apnav::Pose(Eigen::Translation3d(3.75, 0.0, 0.0)));
  ASSERT_TRUE(on_far.has_value());
  EXPECT_NEAR(on_far->point_W.x(), 3.92, 0.04) << "at the far slab's face towards the robot";
  EXPECT_NEAR(on_far->normal_W.x(), 1.0, 1e-6) << "into the slab";
  const auto from_behind = collider.contact(world, apnav::Pose(Eigen::Translation3d(4.25, 0.0, 0.0)));
  ASSERT_TRUE(from_behind.has_value());
  EXPECT_NEAR(from_behind->normal_W.x(), -1.0, 1e-6);
  // A 90-degree camera looking along +x (optical z = world x) from the origin.
  apnav::DepthFrame camera;
  camera.width = camera.height = 64;
  camera.fx = camera.fy = 32.0f;
  camera.cx = camera.cy = 32.0f;
  camera.min_range = 0.2f;
  camera.max_range = 10.0f;
  apnav::Pose T_W_C = apnav::Pose::Identity();
  T_W_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical x right (-y), y down (-z), z forward (+x)
  const auto& rays = world.ray_scene();
  EXPECT_TRUE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(1.9, 0.3, 0.0))) << "the near face";
  EXPECT_FALSE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(3.9, 0.3, 0.0))) << "hidden by the near slab";
  EXPECT_FALSE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(2.1, 0.3, 0.0))) << "the near slab's back";
  EXPECT_TRUE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(3.9, 2.5, 0.0))) << "the far face beside the near slab";
  EXPECT_FALSE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(1.9, 2.5, 0.0))) << "outside the image (52 deg off)";
  EXPECT_FALSE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(-1.9, 0.0, 0.0))) << "behind the camera";
  camera.max_range = 3.0f;
  EXPECT_FALSE(apnav::frame_shows_point(camera, T_W_C, rays, Vec3(3.9, 2.5, 0.0))) << "beyond the range";
}

TEST(FovFilter, KeepsVelocityInsideTheFrustum) {
  auto f = apnav::test::make_plugin<apnav::ActionFilter>("apnav.action_filter.fov");
  const double h = 43.5 * apnav::kPi / 180, v = 28.1 * apnav::kPi / 180;
  apnav::ActionContext ctx;
  std::vector<float> raw(6, 0.0f);
  auto run = [&](const Vec3& cmd, double pitch, double yaw) {
    ctx.camera_pitch = pitch;
    ctx.camera_yaw = yaw;
    apnav::Command c;
    c.velocity = cmd;
    f->apply(ctx, raw, c);
    return c.velocity;
  };
  // Inside: unchanged.
  EXPECT_TRUE(run(Vec3(0.8, 0.1, 0.0), 0, 0).isApprox(Vec3(0.8, 0.1, 0.0), 1e-12));
  // Sideways: turned to the left edge, speed kept.
  const Vec3 left = run(Vec3(0, 1, 0), 0, 0);
  EXPECT_NEAR(left.norm(), 1.0, 1e-12);
  EXPECT_NEAR(std::atan2(left.y(), left.x()), h, 1e-9);
  // Camera yawed 45 deg left: a sideways command is 1.5 deg outside, turned to the edge.
  const Vec3 l2 = run(Vec3(0, 1, 0), 0, apnav::kPi / 4);
  EXPECT_NEAR(std::atan2(l2.y(), l2.x()), apnav::kPi / 4 + h, 1e-9);
  // Camera pitched 30 deg down: straight up is clamped to 28.1 deg above the camera axis.
  const Vec3 up = run(Vec3(0, 0, 1), apnav::kPi / 6, 0);
  EXPECT_NEAR(std::atan2(up.z(), std::hypot(up.x(), up.y())), v - apnav::kPi / 6, 1e-9);
  EXPECT_NEAR(up.norm(), 1.0, 1e-12);
  // Backwards folds to an edge, never behind the camera.
  const Vec3 back = run(Vec3(-1, 0, 0), 0, 0);
  EXPECT_GT(back.x(), 0.0);
}

namespace {
// A local grid with occupied cells where `occupied(i, j, k)` says, at 0.1 m per cell, level.
apnav::Perception grid_where(const std::function<bool(int, int, int)>& occupied, std::uint8_t elsewhere = LocalGrid::kFree) {
  apnav::Perception p;
  p.has_local_grid = true;
  p.local_grid_resolution = 0.1;
  for (int i = 0; i < LocalGrid::kSide; ++i)
    for (int j = 0; j < LocalGrid::kSide; ++j)
      for (int k = 0; k < LocalGrid::kSide; ++k)
        p.local_grid.cells[static_cast<std::size_t>(LocalGrid::index(i, j, k))] = occupied(i, j, k) ? LocalGrid::kOccupied : elsewhere;
  return p;
}
}  // namespace

TEST(ClearanceFilter, BoundsTheSpeedTowardOccupiedCellsAndKeepsTheRest) {
  auto f = apnav::test::make_plugin<apnav::ActionFilter>("apnav.action_filter.clearance", "margin: 0.1\ndeceleration: 2.0\n");
  const apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);  // a 0.5 m collision cube
  f->bind(robot);
  EXPECT_EQ(f->reads(), apnav::perception_product::kLocalGrid);
  std::vector<float> raw(6, 0.0f);
  auto through = [&](const apnav::ActionFilter& filter, const apnav::Perception& p, const Vec3& v) {
    apnav::ActionContext ctx;
    ctx.perception = &p;
    apnav::Command c;
    c.velocity = v;
    c.yaw_rate = 0.3;
    filter.apply(ctx, raw, c);
    EXPECT_DOUBLE_EQ(c.yaw_rate, 0.3) << "only the velocity is bounded";
    return c.velocity;
  };
  auto filtered = [&](const apnav::Perception& p, const Vec3& v) { return through(*f, p, v); };
  constexpr int C = LocalGrid::kCenter;
  // A wall of cells 6 cells ahead: their cubes begin at x = 0.55 m, 0.3 m from the box's face at 0.25.
  const auto wall6 = grid_where([&](int i, int, int) { return i == C + 6; });
  const double allowed = std::sqrt(2.0 * 2.0 * (0.3 - 0.1));
  const Vec3 ahead = filtered(wall6, Vec3(1.5, 0, 0));
  EXPECT_NEAR(ahead.x(), allowed, 1e-9) << "the speed from which 2 m/s^2 stops 0.1 m short";
  EXPECT_NEAR(ahead.y(), 0.0, 1e-12);
  EXPECT_NEAR(ahead.z(), 0.0, 1e-12);
  EXPECT_TRUE(filtered(wall6, Vec3(0.3, 0, 0)).isApprox(Vec3(0.3, 0, 0), 1e-12)) << "slow enough: unchanged";
  EXPECT_TRUE(filtered(wall6, Vec3(-1.0, 0.4, 0.2)).isApprox(Vec3(-1.0, 0.4, 0.2), 1e-12)) << "away: unchanged";
  const Vec3 slide = filtered(wall6, Vec3(1.0, 0.8, 0));
  EXPECT_NEAR(slide.x(), allowed, 1e-9);
  EXPECT_NEAR(slide.y(), 0.8, 1e-12) << "the speed along the wall is kept";
  // At the margin (4 cells ahead: 0.1 m): no speed toward it, a slide along it kept.
  const auto wall4 = grid_where([&](int i, int, int) { return i == C + 4; });
  EXPECT_NEAR(filtered(wall4, Vec3(1.0, 0.5, 0)).x(), 0.0, 1e-6);
  EXPECT_NEAR(filtered(wall4, Vec3(1.0, 0.5, 0)).y(), 0.5, 1e-12);
  // A corner (walls ahead and to the left): both components bounded, a retreat kept.
  const auto corner = grid_where([&](int i, int j, int) { return i == C + 6 || j == C + 6; });
  const Vec3 into = filtered(corner, Vec3(1.0, 1.0, 0.0));
  EXPECT_NEAR(into.x(), allowed, 1e-9);
  EXPECT_NEAR(into.y(), allowed, 1e-9);
  EXPECT_TRUE(filtered(corner, Vec3(-1.0, -1.0, 0.0)).isApprox(Vec3(-1.0, -1.0, 0.0), 1e-12));
  // The floor 0.1 m below the box: no descent; level flight goes on.
  const auto floor = grid_where([&](int, int, int k) { return k == C - 4; });
  const Vec3 descent = filtered(floor, Vec3(0.3, 0, -1.0));
  EXPECT_NEAR(descent.z(), 0.0, 1e-6);
  EXPECT_NEAR(descent.x(), 0.3, 1e-12);
  // Cells beyond `influence` are ignored: a wall 1.0 m ahead bounds 3 m/s, not with influence 0.9.
  const auto far = grid_where([&](int i, int, int) { return i == C + 10; });
  EXPECT_NEAR(filtered(far, Vec3(3.0, 0, 0)).x(), std::sqrt(2.0 * 2.0 * (0.7 - 0.1)), 1e-9);
  auto near_only = apnav::test::make_plugin<apnav::ActionFilter>("apnav.action_filter.clearance", "influence: 0.9\n");
  near_only->bind(robot);
  EXPECT_DOUBLE_EQ(through(*near_only, far, Vec3(3.0, 0, 0)).x(), 3.0);
  // Unknown cells are free by default and occupied when asked.
  const auto unknown = grid_where([](int, int, int) { return false; }, LocalGrid::kUnknown);
  EXPECT_TRUE(filtered(unknown, Vec3(1.5, 0, 0)).isApprox(Vec3(1.5, 0, 0), 1e-12));
  auto cautious = apnav::test::make_plugin<apnav::ActionFilter>("apnav.action_filter.clearance", "unknown_is_occupied: true\n");
  cautious->bind(robot);
  EXPECT_LT(through(*cautious, unknown, Vec3(1.5, 0, 0)).x(), 1e-12);
}

TEST(ClearanceFilter, WithoutALocalGridItSaysWhatItNeeds) {
  auto f = apnav::test::make_plugin<apnav::ActionFilter>("apnav.action_filter.clearance");
  f->bind(apnav::RobotModel::load(apnav::test::kRobot));
  apnav::Perception none;
  apnav::ActionContext ctx;
  ctx.perception = &none;
  std::vector<float> raw(6, 0.0f);
  apnav::Command c;
  EXPECT_THAT([&] { f->apply(ctx, raw, c); },
              ::testing::ThrowsMessage<apnav::ConfigError>(HasSubstr("apnav.mapping.local_map")));
  EXPECT_THAT([] { (void)apnav::test::make_plugin<apnav::ActionFilter>("apnav.action_filter.clearance", "deceleration: 0\n"); },
              ::testing::Throws<apnav::ConfigError>());
}

TEST(ClearanceFilter, AFlightAtAWallStopsShortOfItInsteadOfCrashing) {
  // wall_task's front wall is 5 m ahead; full speed at it crashes without the filter (the
  // Termination test above) and stops short of it with it, seen by the camera and mapped.
  const std::string perceive = "sensors: {depth: {plugin: apnav.sensor.depth_camera}}\n"
                               "mapping: {local_map: {plugin: apnav.mapping.local_map}}\n";
  auto fly = [&](bool filter) {
    std::string task = replaced(replaced(wall_task(perceive), "goal_region: {min: [0.52, 0.5, 0.5], max: [0.52, 0.5, 0.5]}",
                                         "goal_region: {min: [0.5, 0.95, 0.5], max: [0.5, 0.95, 0.5]}"),
                                "episode_timeout_s: 3", "episode_timeout_s: 15");
    if (filter)
      task = replaced(task, "action_filters: {scale: {plugin: apnav.action_filter.scale}}",
                      "action_filters: {scale: {plugin: apnav.action_filter.scale}, clearance: {plugin: apnav.action_filter.clearance}}");
    auto s = apnav::test::scenario_from(task);
    apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
    apnav::VecEnv env(s, robot);
    std::vector<float> forward = {1, 0, 0, 0, 0, 0};
    double closest = 1e9;
    while (env.finished().empty()) {
      env.step(forward);
      closest = std::min(closest, 5.0 - 0.25 - env.observations().privileged[0].vehicle->position.x());
    }
    return std::make_pair(env.finished()[0], closest);
  };
  const auto [unfiltered, unfiltered_gap] = fly(false);
  EXPECT_EQ(unfiltered.outcome, apnav::Outcome::kCrash);
  const auto [filtered, gap] = fly(true);
  EXPECT_EQ(filtered.outcome, apnav::Outcome::kTimeout) << "held in front of the wall until the episode's end";
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, 0.6) << "it came near before it stopped";
}

TEST(Task, ObservationLayoutMatchesTheDocs) {
  std::ifstream docs(std::string(APNAV_SOURCE_DIR) + "/docs/TASK.md");
  std::stringstream ss;
  ss << docs.rdbuf();
  const std::string text = ss.str();
  const std::regex row(R"(\| (\d+) \| ([a-z_]+) \| (\d+) \| ([^|]+) \|)");
  std::vector<apnav::ObservationField> documented;
  std::vector<int> indices;
  for (std::sregex_iterator it(text.begin(), text.end(), row), end; it != end; ++it) {
    indices.push_back(std::stoi((*it)[1]));
    std::string meaning = (*it)[4];
    meaning.erase(meaning.find_last_not_of(' ') + 1);
    documented.push_back({(*it)[2], std::stoi((*it)[3]), meaning});
  }
  const auto layout = apnav::observation_layout(64);
  ASSERT_EQ(documented.size(), layout.size());
  int index = 0;
  for (std::size_t k = 0; k < layout.size(); ++k) {
    EXPECT_EQ(documented[k].name, layout[k].name);
    EXPECT_EQ(documented[k].size, layout[k].size) << layout[k].name;
    EXPECT_EQ(documented[k].meaning, layout[k].meaning) << layout[k].name;
    EXPECT_EQ(indices[k], index) << layout[k].name;
    index += layout[k].size;
  }
  EXPECT_EQ(index, apnav::kStateBaseDim + 64);
}

TEST(Task, ObservationValuesForAKnownState) {
  auto s = apnav::test::scenario_from(
      replaced(wall_task("sensors: {depth: {plugin: apnav.sensor.depth_camera, noise: false}}\n"
                         "encoder: {plugin: apnav.encoder.pooled_depth}\n"
                         "observation: {position_noise: 0, velocity_noise: 0, grid: true}\n"
                         "mapping: {local_map: {plugin: apnav.mapping.local_map}}\n"),
               "start_yaw: [0, 0]", "start_yaw: [1.5707963267948966, 1.5707963267948966]"));
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  apnav::VecEnv env(s, robot);
  const auto obs = env.observations();
  ASSERT_EQ(obs.state_dim, 84);
  ASSERT_NE(obs.grid, nullptr);
  // Goal 0.2 m along world +x; the robot faces +y, so the goal is to its right: vehicle -y.
  EXPECT_NEAR(obs.state[0], 0.0, 1e-5);
  EXPECT_NEAR(obs.state[1], -1.0, 1e-5);
  EXPECT_NEAR(obs.state[3], 0.2, 1e-5);
  for (int k = 20; k < 84; ++k) {
    EXPECT_GE(obs.state[k], 0.0f);
    EXPECT_LE(obs.state[k], 1.0f);
  }
}

TEST(Variants, NineVariantsComposeTheRightPlugins) {
  struct Expect {
    const char* name;
    bool static_camera, grid, fov, nt;
  };
  for (const Expect& e : {Expect{"static", true, false, false, false}, Expect{"static_fov", true, false, true, false},
                          Expect{"static_grid", true, true, false, false}, Expect{"static_grid_fov", true, true, true, false},
                          Expect{"active", false, false, false, false}, Expect{"active_fov", false, false, true, false},
                          Expect{"active_grid", false, true, false, false}, Expect{"active_grid_fov", false, true, true, false},
                          Expect{"active_grid_nt", false, true, false, true}}) {
    auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/variants/" + e.name + ".yaml", {},
                                   apnav::test::builtin_registry());
    EXPECT_EQ(s.spec().name, e.name);
    auto r = s.resolved();
    EXPECT_EQ(r.find("camera_actuator")->find("mode")->value(), e.static_camera ? "static" : "active") << e.name;
    EXPECT_EQ(r.find("observation")->find("grid")->value(), e.grid ? "true" : "false") << e.name;
    EXPECT_EQ(s.find("action_filters.fov") != nullptr, e.fov) << e.name;
    EXPECT_EQ(s.find("rewards.info_gain") != nullptr, e.nt) << e.name;
  }
}

TEST(Expert, ReachesTheGoalInSeededCorridors) {
  auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml",
                                 {"env.num_envs=3", "world.num_obstacles=20"}, apnav::test::builtin_registry());
  apnav::RobotModel robot = apnav::RobotModel::load(s.spec().robot);
  apnav::VecEnv::Options o;
  o.episode_limit = 3;
  apnav::VecEnv env(s, robot, o);
  auto expert = apnav::test::make_plugin<apnav::Policy>("apnav.policy.expert");
  expert->configure(env.num_envs());
  std::vector<float> a(static_cast<std::size_t>(env.num_envs()) * 6);
  int success = 0, crash = 0;
  for (int step = 0; step < 200 && !env.all_done(); ++step) {
    expert->act(env.observations(), a);
    env.step(a);
    for (const auto& r : env.finished()) {
      success += r.outcome == apnav::Outcome::kSuccess;
      crash += r.outcome == apnav::Outcome::kCrash;
    }
  }
  EXPECT_EQ(success, 3);
  EXPECT_EQ(crash, 0);
}

TEST(Expert, TheExploringCameraSeesMoreOnTheSamePaths) {
  // The same three seeded episodes flown with the camera along the path and with `camera: explore`:
  // both reach every goal, and the exploring camera leaves more of the corridor observed (both
  // measures) and spends more of its time looking away from the direction of flight.
  struct Totals {
    int success = 0;
    double explored = 0, explored_reference = 0, off_axis = 0;
  };
  auto fly = [](const std::string& camera) {
    auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/variants/active.yaml",
                                   {"env.num_envs=3", "world.num_obstacles=20", "sensors.depth.width=120",
                                    "sensors.depth.height=68"},
                                   apnav::test::builtin_registry());
    apnav::RobotModel robot = apnav::RobotModel::load(s.spec().robot);
    apnav::VecEnv::Options o;
    o.episode_limit = 3;
    apnav::VecEnv env(s, robot, o);
    auto expert = apnav::test::make_plugin<apnav::Policy>("apnav.policy.expert", "camera: " + camera + "\n");
    expert->configure(env.num_envs());
    std::vector<float> a(static_cast<std::size_t>(env.num_envs()) * 6);
    Totals t;
    for (int step = 0; step < 200 && !env.all_done(); ++step) {
      expert->act(env.observations(), a);
      env.step(a);
      for (const auto& r : env.finished()) {
        t.success += r.outcome == apnav::Outcome::kSuccess;
        t.explored += r.explored_fraction;
        t.explored_reference += r.explored_fraction_reference;
        t.off_axis += r.camera.off_axis_share();
      }
    }
    return t;
  };
  const Totals path = fly("path"), explore = fly("explore");
  EXPECT_EQ(path.success, 3);
  EXPECT_EQ(explore.success, 3);
  EXPECT_GT(explore.explored, 1.2 * path.explored);
  EXPECT_GT(explore.explored_reference, 1.1 * path.explored_reference);
  EXPECT_GT(explore.off_axis, path.off_axis + 0.3);
}

namespace {
/// The variant at 10 obstacles with `sets`, stepped for 40 steps with and without leaving out the
/// maps nothing reads: returns the mappers left out; expects every observation and reward equal.
std::vector<std::string> skipped_and_same(const std::string& variant, const std::vector<std::string>& sets,
                                          apnav::PerceptionProducts extra_reads = apnav::perception_product::kNone) {
  auto& reg = apnav::test::builtin_registry();
  std::vector<std::string> all = sets;
  all.push_back("world.num_obstacles=10");
  auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/variants/" + variant + ".yaml", all, reg);
  apnav::RobotModel robot = apnav::RobotModel::load(s.spec().robot);
  apnav::VecEnv::Options o;
  o.num_envs = 3;
  o.threads = 1;
  apnav::VecEnv full(s, robot, o);
  o.skip_unread_mappers = true;
  o.extra_reads = extra_reads;
  apnav::VecEnv lean(s, robot, o);
  EXPECT_TRUE(full.skipped_mappers().empty());
  apnav::Rng rng(5);
  std::vector<float> a(3 * apnav::kActionDim);
  for (int t = 0; t < 40; ++t) {
    for (float& x : a) x = static_cast<float>(rng.uniform(-1.0, 1.0));
    const auto of = full.observations(), ol = lean.observations();
    EXPECT_TRUE(std::equal(of.state, of.state + 3 * of.state_dim, ol.state)) << variant << " step " << t;
    if (of.grid != nullptr) EXPECT_TRUE(std::equal(of.grid, of.grid + 3 * of.grid_cells, ol.grid)) << variant << " step " << t;
    full.step(a);
    lean.step(a);
    EXPECT_EQ(full.rewards(), lean.rewards()) << variant << " step " << t;
  }
  return lean.skipped_mappers();
}
}  // namespace

TEST(VecEnv, TrainingLeavesOutTheMapsNothingReadsAndNothingElseChanges) {
  using V = std::vector<std::string>;
  // No n_t: both exploration measures are for evaluations only; the local map feeds the grid and
  // the proximity term.
  EXPECT_EQ(skipped_and_same("active_grid", {}), (V{"mapping.ground_truth", "mapping.reference_map"}));
  // n_t on apnav's ground truth, or on the authors' map: the other measure alone goes.
  EXPECT_EQ(skipped_and_same("active_grid_nt", {}), (V{"mapping.reference_map"}));
  EXPECT_EQ(skipped_and_same("active_grid_nt", {"rewards.info_gain.map=reference"}), (V{"mapping.ground_truth"}));
  // An expert that reads the ground truth's seen voxels keeps it.
  EXPECT_EQ(skipped_and_same("active_grid", {}, apnav::perception_product::kObserved), (V{"mapping.reference_map"}));
  // No grid and no term that reads it: the local map goes too, yet its odometry drift still draws
  // from the sensors' stream (Mapper::skip), so the depth noise, and with it the depth code in the
  // state, stays the same frame after frame.
  EXPECT_EQ(skipped_and_same("static", {"rewards.proximity.enabled=false"}),
            (V{"mapping.local_map", "mapping.ground_truth", "mapping.reference_map"}));
  // ...unless an action filter reads its grid (ActionFilter::reads).
  EXPECT_EQ(skipped_and_same("static", {"rewards.proximity.enabled=false",
                                        "action_filters.clearance={plugin: apnav.action_filter.clearance}"}),
            (V{"mapping.ground_truth", "mapping.reference_map"}));
}

TEST(VecEnv, ASecondDepthCameraIsRefusedNotHalfUsed) {
  // Perception holds one depth frame: two cameras would overwrite each other (issue 24), so the
  // scenario is refused with both names; disabling one is the way out.
  const std::string base = std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml";
  const std::vector<std::string> two = {"sensors.rear={plugin: apnav.sensor.depth_camera}"};
  apnav::Scenario sc = apnav::Scenario::load(base, two, apnav::test::builtin_registry());
  apnav::RobotModel robot = apnav::RobotModel::load(sc.spec().robot);
  apnav::VecEnv::Options o;
  o.num_envs = 1;
  o.threads = 1;
  EXPECT_THAT([&] { apnav::VecEnv env(sc, robot, o); },
              ::testing::ThrowsMessage<apnav::ConfigError>(::testing::AllOf(
                  ::testing::HasSubstr("sensors.depth and sensors.rear are both depth cameras"), ::testing::HasSubstr("enabled: false"))));
  std::vector<std::string> one = two;
  one.push_back("sensors.rear.enabled=false");
  apnav::Scenario ok = apnav::Scenario::load(base, one, apnav::test::builtin_registry());
  apnav::VecEnv env(ok, robot, o);
  EXPECT_EQ(env.num_envs(), 1);
}
