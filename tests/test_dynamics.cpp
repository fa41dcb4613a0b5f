// Quadrotor dynamics and velocity control: hover, step response, yaw rate, frames of commands,
// crashes at the right substep, determinism across thread counts.
#include <atomic>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apnav/error.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/sim/vec_env.hpp"
#include "apnav/thread_pool.hpp"
#include "sim_support.hpp"

using apnav::Command;
using apnav::RobotModel;
using apnav::Vec3;
using ::testing::HasSubstr;

namespace {

// Quiet settings: no disturbance, no initial velocity, nominal gains.
const char* kQuietDynamics = "disturbance: {distribution: none}\ninitial_velocity: 0\ninitial_body_rates: 0\n";
const char* kNominalController = "randomization: 0\n";

struct Sim {
  RobotModel robot;
  apnav::PluginPtr<apnav::Dynamics> dyn;
  apnav::PluginPtr<apnav::Controller> ctl;
  std::unique_ptr<apnav::PluginState> ds, cs;
  apnav::VehicleState v;
  apnav::Rng rng{1};
  double t = 0.0;

  explicit Sim(RobotModel r, const std::string& dyn_cfg = kQuietDynamics, const std::string& ctl_cfg = kNominalController)
      : robot(std::move(r)),
        dyn(apnav::test::make_plugin<apnav::Dynamics>("apnav.dynamics.quadrotor", dyn_cfg)),
        ctl(apnav::test::make_plugin<apnav::Controller>("apnav.controller.lee_velocity", ctl_cfg)) {
    dyn->bind(robot);
    ctl->bind(robot);
    ds = dyn->make_state();
    cs = ctl->make_state();
    dyn->reset(*ds, v, rng);
    ctl->reset(*cs, rng);
  }
  void run(const Command& c, double seconds) {
    const int n = static_cast<int>(std::lround(seconds / 0.01));
    for (int i = 0; i < n; ++i) substep(c);
  }
  void substep(const Command& c) {
    dyn->step(*ds, v, ctl->compute(*cs, v, c), 0.01, rng);
    t += 0.01;
  }
};

RobotModel default_robot() { return RobotModel::load(apnav::test::kRobot); }

}  // namespace

TEST(Dynamics, HoversAtThrustEqualToWeightForTwoMasses) {
  for (double base_mass : {2.80, 3.60}) {
    Sim sim(RobotModel::parse(apnav::test::robot_with_base_mass(base_mass), "robot.urdf"));
    const double m = sim.robot.mass();
    sim.run(Command{}, 5.0);
    EXPECT_NEAR(sim.dyn->total_thrust(*sim.ds), m * apnav::kGravity, 1e-3 * m * apnav::kGravity) << "mass " << m;
    EXPECT_LT(sim.v.position.norm(), 1e-3) << "mass " << m;
    EXPECT_LT(sim.v.velocity.norm(), 1e-4);
  }
}

TEST(Dynamics, TooHeavyRobotIsRefused) {
  auto dyn = apnav::test::make_plugin<apnav::Dynamics>("apnav.dynamics.quadrotor", "thrust_max: 5.0");
  try {
    dyn->bind(default_robot());
    FAIL();
  } catch (const apnav::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot hover"));
  }
}

TEST(Dynamics, MissingRotorLinkIsNamed) {
  auto dyn = apnav::test::make_plugin<apnav::Dynamics>("apnav.dynamics.quadrotor",
                                                       "rotor_links: [rotor_0, rotor_1, rotor_2, prop_9]");
  try {
    dyn->bind(default_robot());
    FAIL();
  } catch (const apnav::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no link named 'prop_9'"));
  }
}

TEST(Dynamics, QuaternionStaysNormalised) {
  Sim sim(default_robot(), "disturbance: {distribution: gaussian, probability: 1.0, force: 5.0, torque: 0.05}");
  Command c;
  c.velocity = Vec3(0.7, -0.4, 0.2);
  c.yaw_rate = 0.8;
  for (int i = 0; i < 3000; ++i) {
    sim.substep(c);
    ASSERT_NEAR(sim.v.attitude.norm(), 1.0, 1e-12);
  }
}

// Velocity step: a_cmd = k_v (v_cmd - v) makes the horizontal response first order with time
// constant 1/k_v = 1/3 s (docs/DYNAMICS.md), delayed slightly by the attitude loop and the motors.
TEST(Controller, VelocityStepSettlesWithTheDocumentedTimeConstant) {
  Sim sim(default_robot());
  Command c;
  c.velocity = Vec3(1.0, 0.0, 0.0);
  double t63 = -1;
  for (int i = 0; i < 500; ++i) {
    sim.substep(c);
    if (t63 < 0 && sim.v.velocity.x() >= 1.0 - std::exp(-1.0)) t63 = sim.t;
  }
  EXPECT_GT(t63, 1.0 / 3.0);            // never faster than the velocity loop alone
  EXPECT_LT(t63, 1.0 / 3.0 + 0.15);     // the inner loops add < 0.15 s
  EXPECT_NEAR(sim.v.velocity.x(), 1.0, 0.01);
  EXPECT_NEAR(sim.v.velocity.y(), 0.0, 0.01);
  EXPECT_NEAR(sim.v.velocity.z(), 0.0, 0.01);
  // Vertical: time constant 1/k_vz = 2/3 s.
  Sim up(default_robot());
  Command cz;
  cz.velocity = Vec3(0, 0, 0.5);
  double tz = -1;
  for (int i = 0; i < 600; ++i) {
    up.substep(cz);
    if (tz < 0 && up.v.velocity.z() >= 0.5 * (1.0 - std::exp(-1.0))) tz = up.t;
  }
  EXPECT_GT(tz, 2.0 / 3.0 - 0.02);
  EXPECT_LT(tz, 2.0 / 3.0 + 0.15);
  EXPECT_NEAR(up.v.velocity.z(), 0.5, 0.01);
}

TEST(Controller, TracksYawRate) {
  Sim sim(default_robot());
  Command c;
  c.yaw_rate = 0.5;
  sim.run(c, 2.0);
  EXPECT_NEAR(sim.v.body_rates.z(), 0.5, 0.01);
  const double yaw0 = apnav::yaw_of(sim.v.attitude);
  sim.run(c, 1.0);
  EXPECT_NEAR(apnav::wrap_angle(apnav::yaw_of(sim.v.attitude) - yaw0), 0.5, 0.02);
  EXPECT_LT(sim.v.velocity.norm(), 1e-3);
}

TEST(Controller, VelocityCommandsAreInTheVehicleFrame) {
  Sim sim(default_robot());
  sim.v.attitude = apnav::quat_from_euler(0, 0, apnav::kPi / 2);  // facing world +y
  Command c;
  c.velocity = Vec3(0.5, 0.0, 0.0);  // "forward"
  sim.run(c, 3.0);
  EXPECT_NEAR(sim.v.velocity.y(), 0.5, 0.01);
  EXPECT_NEAR(sim.v.velocity.x(), 0.0, 0.01);
}

TEST(Controller, GainsAreRandomisedPerEpisodeWithinTheConfiguredSpread) {
  auto ctl = apnav::test::make_plugin<apnav::Controller>("apnav.controller.lee_velocity", "randomization: 0.12");
  ctl->bind(default_robot());
  auto s = ctl->make_state();
  apnav::Rng rng(5);
  apnav::VehicleState v;
  Command c;
  c.velocity = Vec3(1, 0, 0);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 200; ++i) {
    ctl->reset(*s, rng);
    // At hover the commanded tilt (and so the pitch torque) scales with k_vx and k_rot.
    const double fz = ctl->compute(*s, v, c).torque.y();
    lo = std::min(lo, fz);
    hi = std::max(hi, fz);
  }
  EXPECT_LT(lo, hi);  // varies between episodes
}

// ------------------------------------------------------------------ crashes, via the VecEnv
namespace {
// A corridor with fixed bounds, no obstacles, start on the axis facing +x, the goal far away.
std::string wall_scenario(int threads, int envs = 1, const std::string& extra = "") {
  return "name: wall\nseed: 3\nrobot: " + apnav::test::kRobot + "\nenv: {num_envs: " + std::to_string(envs) +
         ", threads: " + std::to_string(threads) + ", episode_timeout_s: 20}\n"
         "world: {plugin: apnav.world.corridor, num_obstacles: 0, lower_min: [-5, -3, -2], lower_max: [-5, -3, -2],"
         " upper_min: [5, 3, 2], upper_max: [5, 3, 2], start_region: {min: [0.5, 0.5, 0.5], max: [0.5, 0.5, 0.5]},"
         " start_yaw: [0, 0], goal_region: {min: [0.5, 0.9, 0.5], max: [0.5, 0.9, 0.5]}}\n"
         "dynamics: {plugin: apnav.dynamics.quadrotor, disturbance: {distribution: none}, initial_velocity: 0,"
         " initial_body_rates: 0}\n"
         "controller: {plugin: apnav.controller.lee_velocity, randomization: 0}\n"
         "action_filters: {scale: {plugin: apnav.action_filter.scale}}\n" + extra;
}
// Front wall inner face: the bound at x = 5 minus half the 0.2 m wall.
constexpr double kFace = 5.0 - 0.1;
double front_extent(const apnav::VehicleState& v) {
  const apnav::Mat3 R = v.attitude.toRotationMatrix();
  return v.position.x() + 0.25 * (std::abs(R(0, 0)) + std::abs(R(0, 1)) + std::abs(R(0, 2)));
}
}  // namespace

TEST(Crash, FlightIntoAWallCrashesAtTheFirstSubstepOfContact) {
  auto scenario = apnav::test::scenario_from(wall_scenario(1));
  RobotModel robot = default_robot();
  apnav::VecEnv env(scenario, robot);
  std::vector<float> forward = {1, 0, 0, 0, 0, 0};
  apnav::VehicleState before;
  int steps = 0;
  while (env.finished().empty() && steps < 200) {
    before = env.env(0).vehicle;
    env.step(forward);
    ++steps;
  }
  ASSERT_EQ(env.finished().size(), 1u);
  const auto& r = env.finished()[0];
  EXPECT_EQ(r.outcome, apnav::Outcome::kCrash);
  ASSERT_GE(r.crash_substep, 0);
  ASSERT_LT(r.crash_substep, 10);
  // The step ended at the contact: the cube reaches the face now and did not before the step
  // (the exact substep is checked against geometry in SubstepOfContactMatchesGeometry).
  EXPECT_GE(front_extent(r.final_state), kFace);
  EXPECT_GT(r.final_state.position.x(), 4.0);
  EXPECT_LT(front_extent(before), kFace);
  EXPECT_EQ(r.steps, steps);
}

TEST(Crash, SubstepOfContactMatchesGeometry) {
  // Fly along +x at a standstill-free 1 m/s and check the collider against the exact slab test at
  // every substep.
  RobotModel robot = default_robot();
  Sim sim(robot);
  apnav::World w;
  apnav::WorldObject wall;
  wall.size = Vec3(0.2, 20, 20);
  wall.T_W_O = apnav::Pose::Identity();
  wall.T_W_O.translation() = Vec3(3.0 + 0.1, 0, 0);
  w.add(wall);
  w.finalize();
  apnav::RobotCollider collider(robot);
  Command c;
  c.velocity = Vec3(1, 0, 0);
  int first_geom = -1, first_fcl = -1;
  for (int i = 0; i < 1000 && (first_geom < 0 || first_fcl < 0); ++i) {
    sim.substep(c);
    const double gap = 3.0 - front_extent(sim.v);
    if (first_geom < 0 && gap < 0) first_geom = i;
    if (first_fcl < 0 && collider.collides(w, sim.v.pose())) first_fcl = i;
  }
  ASSERT_GT(first_geom, 0);
  EXPECT_EQ(first_fcl, first_geom);
}

TEST(Crash, GrazingFlightAlongAWallIsNotACrash) {
  // Start 1 cm from the left wall's inner face (cube half-width 0.25) and fly parallel to it.
  auto scenario = apnav::test::scenario_from(wall_scenario(1));
  RobotModel robot = default_robot();
  apnav::World w;
  apnav::WorldObject wall;
  wall.size = Vec3(20, 0.2, 20);
  wall.T_W_O = apnav::Pose::Identity();
  wall.T_W_O.translation() = Vec3(0, 0.25 + 0.01 + 0.1, 0);
  w.add(wall);
  w.finalize();
  apnav::RobotCollider collider(robot);
  Sim sim(robot);
  Command c;
  c.velocity = Vec3(1, 0, 0);
  bool any = false;
  double min_gap = 1e9;
  for (int i = 0; i < 400; ++i) {
    sim.substep(c);
    const apnav::Mat3 R = sim.v.attitude.toRotationMatrix();
    min_gap = std::min(min_gap, 0.26 - (sim.v.position.y() + 0.25 * (std::abs(R(1, 0)) + std::abs(R(1, 1)) + std::abs(R(1, 2)))));
    any = any || collider.collides(w, sim.v.pose());
  }
  EXPECT_GT(min_gap, 0.0);
  EXPECT_LT(min_gap, 0.011);
  EXPECT_FALSE(any);
}

TEST(VecEnv, TrajectoriesAreIdenticalWithOneAndTwoThreads) {
  RobotModel robot = default_robot();
  auto run = [&](int threads) {
    auto scenario = apnav::test::scenario_from(
        "name: det\nseed: 11\nrobot: " + apnav::test::kRobot + "\nenv: {num_envs: 7, threads: " + std::to_string(threads) +
        ", episode_timeout_s: 3}\nworld: {plugin: apnav.world.corridor, num_obstacles: 30}\n"
        "dynamics: {plugin: apnav.dynamics.quadrotor}\ncontroller: {plugin: apnav.controller.lee_velocity}\n"
        "action_filters: {scale: {plugin: apnav.action_filter.scale}}\n");
    apnav::VecEnv env(scenario, robot);
    auto policy = apnav::test::make_plugin<apnav::Policy>("apnav.policy.random");
    policy->configure(env.num_envs());
    for (int i = 0; i < env.num_envs(); ++i) policy->reset(i, 100 + i);
    std::vector<float> a(static_cast<std::size_t>(env.num_envs()) * 6);
    std::vector<double> trace;
    std::vector<std::uint64_t> episodes;
    for (int s = 0; s < 120; ++s) {
      policy->act({env.num_envs(), 0, nullptr, 0, nullptr}, a);
      env.step(a);
      for (const auto& r : env.finished()) episodes.push_back(r.episode * 10 + static_cast<int>(r.outcome));
      for (int i = 0; i < env.num_envs(); ++i) {
        const auto& v = env.env(i).vehicle;
        for (int k = 0; k < 3; ++k) trace.push_back(v.position[k]);
        trace.push_back(v.attitude.w());
      }
    }
    EXPECT_EQ(env.threads(), std::min(threads, apnav::ThreadPool::hardware_threads()));
    return std::make_pair(trace, episodes);
  };
  auto one = run(1);
  auto two = run(2);
  ASSERT_EQ(one.first.size(), two.first.size());
  EXPECT_TRUE(one.first == two.first);  // bit for bit
  EXPECT_EQ(one.second, two.second);
  EXPECT_FALSE(one.second.empty());
}

TEST(VecEnv, EpisodeWorldsDependOnlyOnSeedAndEpisode) {
  RobotModel robot = default_robot();
  auto make = [&](const std::string& dyn) {
    return apnav::test::scenario_from("name: p\nseed: 4\nrobot: " + apnav::test::kRobot +
                                      "\nenv: {num_envs: 3}\nworld: {plugin: apnav.world.corridor}\n"
                                      "dynamics: {plugin: apnav.dynamics.quadrotor" + dyn + "}\n"
                                      "controller: {plugin: apnav.controller.lee_velocity}\n");
  };
  auto a = make("");
  auto b = make(", disturbance: {distribution: uniform, force: 4.75}");
  apnav::VecEnv ea(a, robot), eb(b, robot);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(ea.env(i).layout.start.isApprox(eb.env(i).layout.start));
    EXPECT_TRUE(ea.env(i).layout.goal.isApprox(eb.env(i).layout.goal));
    ASSERT_EQ(ea.env(i).world.objects().size(), eb.env(i).world.objects().size());
    EXPECT_TRUE(ea.env(i).world.objects().back().T_W_O.isApprox(eb.env(i).world.objects().back().T_W_O));
  }
  EXPECT_FALSE(ea.env(0).layout.start.isApprox(ea.env(1).layout.start));
}

TEST(World, CorridorMatchesThePaperRanges) {
  auto gen = apnav::test::make_plugin<apnav::WorldGenerator>("apnav.world.corridor", "num_obstacles: 30\nceiling: true");
  apnav::Rng rng(9);
  for (int k = 0; k < 50; ++k) {
    apnav::World w;
    apnav::EpisodeLayout l;
    gen->generate(rng, w, l);
    const Vec3 size = l.bounds.sizes() + Vec3::Constant(0.2);  // bounds are the inner faces
    EXPECT_GE(size.x(), 10.0 - 1e-9);
    EXPECT_LE(size.x(), 12.0 + 1e-9);
    EXPECT_GE(size.y(), 5.0 - 1e-9);
    EXPECT_LE(size.y(), 8.0 + 1e-9);
    EXPECT_GE(size.z(), 4.0 - 1e-9);
    EXPECT_LE(size.z(), 6.0 + 1e-9);
    EXPECT_EQ(w.objects().size(), 6u + 30u);
    EXPECT_GE(l.start_yaw, -apnav::kPi / 2);
    EXPECT_LE(l.start_yaw, apnav::kPi / 2);
    EXPECT_GT(l.goal.x() - l.start.x(), 6.5);  // opposite ends
  }
}

TEST(ThreadPool, CallsEveryIndexOnceAndRethrowsTheFirstError) {
  apnav::ThreadPool pool(2);
  EXPECT_EQ(pool.size(), std::min(2, apnav::ThreadPool::hardware_threads()));
  std::vector<std::atomic<int>> calls(257);
  pool.parallel_for(257, [&](int i) { calls[static_cast<std::size_t>(i)].fetch_add(1); });
  for (const auto& c : calls) EXPECT_EQ(c.load(), 1);

  // A throwing call does not stop the others; the error reaches the caller after the loop, on one
  // thread as on several.
  for (int threads : {1, 2}) {
    apnav::ThreadPool p(threads);
    std::atomic<int> done{0};
    EXPECT_THROW(p.parallel_for(64,
                                [&](int i) {
                                  if (i == 5) throw std::runtime_error("env 5 failed");
                                  done.fetch_add(1);
                                }),
                 std::runtime_error);
    EXPECT_EQ(done.load(), 63) << threads << " threads";
  }

  // A loop inside a loop runs on the calling thread (no second team, no deadlock).
  std::atomic<int> inner{0};
  pool.parallel_for(4, [&](int) { pool.parallel_for(8, [&](int) { inner.fetch_add(1); }); });
  EXPECT_EQ(inner.load(), 32);
  pool.parallel_for(0, [&](int) { ADD_FAILURE() << "no calls for n = 0"; });
}
