// apnav's DDS nodes. In-process: the policy node's watchdog (stale odometry -> zero velocity, camera
// held; fresh odometry -> the policy again), malformed and oversized inputs counted and dropped, a
// flood of input messages, a new goal resetting the policy. Across processes: `apnav node sim` and
// `apnav node policy` fly the shipped policy on loopback to the goal, and in lockstep the trajectory
// equals `apnav run`'s in-process one for the same seed and policy.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <regex>
#include <thread>

#include "apnav/config/compose.hpp"
#include "apnav/dds/nodes.hpp"
#include "apnav/dds/ros_convert.hpp"
#include "probe_policy.hpp"
#include "process_support.hpp"
#include "sim_support.hpp"

using namespace apnav;
using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace D = apnav::dds;

namespace {

std::string unique_namespace(const std::string& test) { return "/t" + std::to_string(getpid()) + "_" + test; }

/// Polls `done` every 20 ms for at most `timeout_s`; true once it holds.
template <class F>
bool eventually(F done, double timeout_s = 15.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

/// The robot side of a policy node under test: publishes its inputs, reads its commands.
struct FakeRobot {
  FakeRobot(const D::NodeSettings& s, int width, int height)
      : s(s),
        domain(s.domain_id, s.dds_config),
        odom(domain, s.topic(s.topics.odometry), {true, 10, false}),
        depth(domain, s.topic(s.topics.depth), {true, 10, false}),
        joints(domain, s.topic(s.topics.camera_joint_states), {true, 10, false}),
        goal(domain, s.topic(s.topics.goal), {true, 10, false}),
        velocity(domain, s.topic(s.topics.velocity_setpoint), {true, 1, false}),
        camera(domain, s.topic(s.topics.camera_setpoint), {true, 1, false}),
        status(domain, s.topic(s.topics.status), {true, 10, false}) {
    frame.width = width;
    frame.height = height;
    frame.metres.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 4.0f);
    for (std::size_t i = 0; i < frame.metres.size(); i += 7) frame.metres[i] = 1.5f;
    vehicle.position = Vec3(0, 0, 1.5);
    vehicle.velocity = Vec3(0.3, 0, 0);
  }
  void publish_goal(const Vec3& g, double stamp) {
    D::PoseStampedMessage m;
    D::to_pose_stamped(g, Quat::Identity(), stamp, "odom", m);
    goal.write(m.msg);
  }
  void publish_odometry(double stamp) {
    D::OdometryMessage m;
    D::to_odometry(vehicle_now(), stamp, "odom", "base_link", m);
    odom.write(m.msg);
  }
  /// The vehicle, read and moved under a lock: a Feeder publishes it from its own thread.
  VehicleState vehicle_now() {
    std::lock_guard lock(vehicle_mutex);
    return vehicle;
  }
  void move_to(const Vec3& p) {
    std::lock_guard lock(vehicle_mutex);
    vehicle.position = p;
  }
  void publish_camera(double stamp) {
    D::JointStateMessage j;
    D::to_joint_state(s.camera_joints, {kPitch, kYaw}, stamp, j);
    joints.write(j.msg);
    D::ImageMessage im;
    D::to_image(frame, stamp, "camera", D::DepthEncoding::k32FC1, im);
    depth.write(im.msg);
  }
  /// The latest velocity setpoint and camera setpoint received so far.
  void read_commands() {
    velocity.take_all([&](const geometry_msgs_msg_dds__TwistStamped_& m) {
      last_velocity = Vec3(m.twist_.linear_.x_, m.twist_.linear_.y_, m.twist_.linear_.z_);
      ++velocity_count;
    });
    camera.take_all([&](const sensor_msgs_msg_dds__JointState_& m) {
      if (m.position_._length == 2) last_camera = {m.position_._buffer[0], m.position_._buffer[1]};
    });
    status.take_all([&](const std_msgs_msg_dds__String_& m) { statuses.emplace_back(m.data_); });
  }
  static constexpr double kPitch = 0.1, kYaw = -0.2;
  D::NodeSettings s;
  D::Domain domain;
  D::Writer<nav_msgs_msg_dds__Odometry_> odom;
  D::Writer<sensor_msgs_msg_dds__Image_> depth;
  D::Writer<sensor_msgs_msg_dds__JointState_> joints;
  D::Writer<geometry_msgs_msg_dds__PoseStamped_> goal;
  D::Reader<geometry_msgs_msg_dds__TwistStamped_> velocity;
  D::Reader<sensor_msgs_msg_dds__JointState_> camera;
  D::Reader<std_msgs_msg_dds__String_> status;
  DepthFrame frame;
  std::mutex vehicle_mutex;
  VehicleState vehicle;
  Vec3 last_velocity = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  std::array<double, 2> last_camera{};
  int velocity_count = 0;
  std::vector<std::string> statuses;
};

/// A policy node with the probe policy, running on its own thread.
struct NodeUnderTest {
  explicit NodeUnderTest(const std::string& name, std::vector<std::string> node_sets = {})
      : scenario(Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml", {},
                                test::builtin_registry())),
        robot(RobotModel::load(test::kRobot)) {
    settings.ros_namespace = unique_namespace(name);
    settings.qos.sensors.depth = 10;  // every malformed message is read, not overwritten
    for (const auto& kv : node_sets) {
      config::Node tree = config::Writer::write(settings);
      config::apply_override(tree, kv);
      config::Reader::parse(tree, settings, "node");
    }
    node = std::make_unique<D::PolicyNode>(settings, scenario, robot, policy);
    node->on_status = [this](const std::string& s) {
      std::lock_guard lock(mutex);
      statuses.push_back(s);
    };
    thread = std::thread([this] { node->run(stop); });
  }
  ~NodeUnderTest() {
    stop = true;
    thread.join();
  }
  std::string status() {
    std::lock_guard lock(mutex);
    return statuses.empty() ? "" : statuses.back();
  }
  Scenario scenario;
  RobotModel robot;
  D::NodeSettings settings;
  test::ProbePolicy policy;
  std::unique_ptr<D::PolicyNode> node;
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<std::string> statuses;
  std::thread thread;
};

/// Publishes a full set of inputs at 20 Hz while running; odometry only while `odometry_on`.
struct Feeder {
  explicit Feeder(FakeRobot& r) : robot(r) {
    thread = std::thread([this] {
      for (int k = 0; !stop; ++k) {
        const double t = 100.0 + 0.05 * k;
        if (k % 10 == 0) robot.publish_goal(Vec3(8, 0, 1.5), 100.0);
        if (odometry_on) robot.publish_odometry(t);
        robot.publish_camera(t);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  ~Feeder() {
    stop = true;
    thread.join();
  }
  FakeRobot& robot;
  std::atomic<bool> stop{false}, odometry_on{true};
  std::thread thread;
};

}  // namespace

TEST(PolicyNode, WatchdogHoldsWhenOdometryStopsAndReleasesWhenItReturns) {
  NodeUnderTest n("watchdog");
  FakeRobot robot(n.settings, 240, 135);
  {
    Feeder feed(robot);
    ASSERT_TRUE(eventually([&] { return n.status() == "active"; })) << "last status: " << n.status();
    ASSERT_TRUE(eventually([&] {
      robot.read_commands();
      return robot.velocity_count > 2 && robot.last_velocity.norm() > 1e-3;
    })) << "the policy commands no motion";

    feed.odometry_on = false;
    ASSERT_TRUE(eventually([&] { return n.status().rfind("hold: odometry stale", 0) == 0; })) << "last status: " << n.status();
    // Once holding, every command is zero velocity with the camera held at its measured angles.
    robot.read_commands();
    const int before = robot.velocity_count;
    ASSERT_TRUE(eventually([&] {
      robot.read_commands();
      return robot.velocity_count > before;
    }));
    EXPECT_EQ(robot.last_velocity, Vec3::Zero());
    EXPECT_DOUBLE_EQ(robot.last_camera[0], FakeRobot::kPitch);
    EXPECT_DOUBLE_EQ(robot.last_camera[1], FakeRobot::kYaw);
    // The status says it once while the hold lasts (its age in the text changes every tick).
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    robot.read_commands();
    int stale_statuses = 0;
    for (const auto& st : robot.statuses) stale_statuses += st.rfind("hold: odometry stale", 0) == 0;
    EXPECT_EQ(stale_statuses, 1);

    feed.odometry_on = true;
    ASSERT_TRUE(eventually([&] { return n.status() == "active"; })) << "last status: " << n.status();
  }
  // The status topic told the same story.
  ASSERT_TRUE(eventually([&] {
    robot.read_commands();
    return robot.statuses.size() >= 3 && robot.statuses.back() == "active";
  }));
  bool said_stale = false;
  for (const auto& s : robot.statuses) said_stale = said_stale || s.rfind("hold: odometry stale", 0) == 0;
  EXPECT_TRUE(said_stale);
  const auto st = n.node->stats();
  EXPECT_GT(st.holds, 0u);
  EXPECT_GT(st.actions, 0u);
}

TEST(PolicyNode, MalformedAndOversizedMessagesAreCountedAndDropped) {
  // The limit above the 240 x 135 frames (129,600 bytes), the oversized image (160,000) a burst the
  // image reader's socket takes whole: it travels over the network (its own Cyclone instance).
  NodeUnderTest n("malformed", {"policy.max_image_bytes=150000"});
  FakeRobot robot(n.settings, 240, 135);
  Feeder feed(robot);
  ASSERT_TRUE(eventually([&] { return n.status() == "active"; })) << "last status: " << n.status();
  {
    // Odometry with a NaN, and with a quaternion that is not a rotation.
    D::OdometryMessage m;
    D::to_odometry(robot.vehicle_now(), 1.0, "odom", "base_link", m);
    m.msg.pose_.pose_.position_.y_ = std::numeric_limits<double>::quiet_NaN();
    robot.odom.write(m.msg);
    D::to_odometry(robot.vehicle_now(), 1.0, "odom", "base_link", m);
    m.msg.pose_.pose_.orientation_.w_ = 3.0;
    robot.odom.write(m.msg);
    // A colour image, an image whose buffer is shorter than step x height, one over the size limit.
    D::ImageMessage im;
    D::to_image(robot.frame, 1.0, "camera", D::DepthEncoding::k32FC1, im);
    std::string rgb = "rgb8";
    im.msg.encoding_ = rgb.data();
    robot.depth.write(im.msg);
    D::to_image(robot.frame, 1.0, "camera", D::DepthEncoding::k32FC1, im);
    im.msg.data_._length -= 4;
    robot.depth.write(im.msg);
    DepthFrame big;
    big.width = big.height = 200;
    big.metres.assign(200 * 200, 2.0f);
    D::to_image(big, 1.0, "camera", D::DepthEncoding::k32FC1, im);
    robot.depth.write(im.msg);
    // Joint states without the camera's joints; a goal at NaN.
    D::JointStateMessage j;
    D::to_joint_state({"wheel"}, {0.0}, 1.0, j);
    robot.joints.write(j.msg);
    D::PoseStampedMessage g;
    D::to_pose_stamped(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), Quat::Identity(), 1.0, "odom", g);
    robot.goal.write(g.msg);
  }
  ASSERT_TRUE(eventually([&] {
    const auto st = n.node->stats();
    return st.odometry.malformed == 2 && st.depth.malformed == 2 && st.depth.oversized == 1 && st.joints.malformed == 1 &&
           st.goal.malformed == 1;
  })) << "last dropped: " << n.node->stats().last_drop_reason << "; malformed odometry " << n.node->stats().odometry.malformed
         << ", depth " << n.node->stats().depth.malformed << ", oversized depth " << n.node->stats().depth.oversized;
  // Dropped, not used: the node goes on flying on the valid inputs that keep coming.
  const auto acted = n.node->stats().actions;
  ASSERT_TRUE(eventually([&] { return n.node->stats().actions > acted + 3; }));
  EXPECT_EQ(n.status(), "active");
  EXPECT_EQ(n.node->stats().resets, 1u);  // the NaN goal was not a new goal
}

TEST(PolicyNode, KeepsCommandingUnderAFloodOfInputs) {
  NodeUnderTest n("flood");
  FakeRobot robot(n.settings, 240, 135);
  Feeder feed(robot);
  ASSERT_TRUE(eventually([&] { return n.status() == "active"; })) << "last status: " << n.status();
  // Odometry as fast as one thread can write it while the node makes five more commands (the
  // latency benchmark measures the command rate under a flood; here: it goes on commanding).
  const auto acted = n.node->stats().actions;
  // At least 1,000 messages however long they take (a count, not a rate to assert).
  std::atomic<bool> flooding{true};
  std::thread flood([&] {
    for (long i = 0; i < 1000 || flooding; ++i) robot.publish_odometry(200.0 + 1e-5 * static_cast<double>(i));
  });
  const bool kept_on = eventually([&] { return n.node->stats().actions > acted + 5; });
  flooding = false;
  flood.join();
  EXPECT_TRUE(kept_on);
  EXPECT_EQ(n.status(), "active");
  EXPECT_EQ(n.node->stats().odometry.malformed, 0u);
}

TEST(PolicyNode, AFloodOfDepthImagesDoesNotStaleTheOdometry) {
  // Depth images as fast as a thread of this process can write them, from a second writer, while
  // odometry keeps coming at 20 Hz: the node never holds for stale odometry. (Issue 25 saw 8-15 of
  // 144 commands become holds under a flood of 36-43 k images/s from another process; that case,
  // where the flood competes for Cyclone's receive path, is not reproduced by this test.)
  NodeUnderTest n("depth_flood");
  FakeRobot robot(n.settings, 240, 135);
  Feeder feed(robot);
  ASSERT_TRUE(eventually([&] { return n.status() == "active"; })) << "last status: " << n.status();
  const auto holds = n.node->stats().holds, acted = n.node->stats().actions;
  // 1,000 images and at least 20 commands (2 s at 10 Hz), however long either takes (a sanitizer
  // build writes fewer images per second): the node flies through all of it without a hold.
  std::atomic<bool> flooding{true};
  std::thread flood([&] {
    D::Writer<sensor_msgs_msg_dds__Image_> w(robot.domain, n.settings.topic(n.settings.topics.depth), {true, 1, false});
    D::ImageMessage im;
    for (long i = 0; i < 1000 || flooding; ++i) {
      D::to_image(robot.frame, 300.0 + 1e-5 * static_cast<double>(i), "camera", D::DepthEncoding::k32FC1, im);
      w.write(im.msg);
    }
  });
  const bool commanded = eventually([&] { return n.node->stats().actions > acted + 20; });
  flooding = false;
  flood.join();
  EXPECT_TRUE(commanded);
  EXPECT_EQ(n.node->stats().holds, holds) << "last status: " << n.status();
}

// Participants deleted while data flows to them, both ways round: the node while the robot feeds it,
// the robot while the node commands it. With Cyclone 0.10's ManySocketsMode many this was a
// use-after-free of the deleted participant's socket in the receive thread (ASan-built libddsc:
// heap-use-after-free in do_packet, the conn freed by gc_delete_participant); apnav's configuration
// no longer uses it (docs/DDS.md, "Flood isolation").
TEST(PolicyNode, NodesAndPeersTornDownWhileDataFlowsEndCleanly) {
  for (int round = 0; round < 3; ++round) {
    {
      NodeUnderTest n("teardown_node");
      FakeRobot robot(n.settings, 240, 135);
      Feeder feed(robot);
      ASSERT_TRUE(eventually([&] { return n.node->stats().actions > 3; })) << "round " << round << ": " << n.status();
      // The robot and its feeder go first, while the node still commands them.
    }
    {
      D::NodeSettings settings;
      settings.ros_namespace = unique_namespace("teardown_robot");
      FakeRobot robot(settings, 240, 135);
      Feeder feed(robot);
      {
        NodeUnderTest n("teardown_robot");
        ASSERT_TRUE(eventually([&] { return n.node->stats().actions > 3; })) << "round " << round << ": " << n.status();
      }  // the node goes first, while the robot still feeds it
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

TEST(PolicyNode, ANewGoalResetsThePolicysMemory) {
  NodeUnderTest n("goal");
  FakeRobot robot(n.settings, 240, 135);
  Feeder feed(robot);  // republishes the same goal every 0.5 s: no reset
  ASSERT_TRUE(eventually([&] { return n.status() == "active"; })) << "last status: " << n.status();
  ASSERT_TRUE(eventually([&] { return n.node->stats().goal.received >= 3; }));
  EXPECT_EQ(n.node->stats().resets, 1u);
  robot.publish_goal(Vec3(5, 2, 1.5), 100.0);
  ASSERT_TRUE(eventually([&] { return n.node->stats().resets == 2; }));
  // Arriving: within the success radius of the goal the node holds and says so.
  robot.move_to(Vec3(8.2, 0.1, 1.5));
  ASSERT_TRUE(eventually([&] { return n.status() == "arrived"; })) << "last status: " << n.status();
}

TEST(PolicyNode, RefusesAnExternalMapForAScenarioWithoutTheGrid) {
  Scenario sc = Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml", {}, test::builtin_registry());
  RobotModel robot = RobotModel::load(test::kRobot);
  test::ProbePolicy p;
  D::NodeSettings s;
  s.ros_namespace = unique_namespace("map");
  s.topics.local_map = "/local_map";
  try {
    D::PolicyNode node(s, sc, robot, p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("topics.local_map"));
  }
}

// ---------------------------------------------------------------- two processes on loopback
#ifdef APNAV_WITH_TORCH
TEST(NodeIntegration, SimAndPolicyProcessesReachTheGoalAndMatchTheInProcessRun) {
  test::TempDir dir;
  const std::string scenario = std::string(APNAV_SOURCE_DIR) + "/configs/shipped/active_grid_nt_fast.yaml";
  std::vector<std::string> sets = {"--set", "world.num_obstacles=10"};
  for (const auto& o : test::exact_observation_overrides()) sets.insert(sets.end(), {"--set", o});
  const std::string ns = unique_namespace("integration");
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.begin(), APNAV_CLI);
    a.insert(a.end(), sets.begin(), sets.end());
    a.insert(a.end(), {"-n", "namespace=" + ns});
    return a;
  };
  const std::string sim_csv = (dir.path() / "sim.csv").string(), run_csv = (dir.path() / "run.csv").string();
  const pid_t policy = test::spawn(args({"node", "policy", scenario, "-n", "policy.trigger=synchronized"}),
                             (dir.path() / "policy.log").string());
  const pid_t sim = test::spawn(args({"node", "sim", scenario, "--lockstep", "--episodes", "2", "--trajectory", sim_csv}),
                          (dir.path() / "sim.log").string());
  const int sim_rc = test::wait_for(sim, 300);
  kill(policy, SIGTERM);
  const int policy_rc = test::wait_for(policy, 30);
  const std::string sim_log = test::read_text((dir.path() / "sim.log").string());
  const std::string policy_log = test::read_text((dir.path() / "policy.log").string());
  ASSERT_EQ(sim_rc, 0) << sim_log;
  EXPECT_EQ(policy_rc, 0) << policy_log;  // SIGTERM is a clean stop
  EXPECT_THAT(sim_log, HasSubstr("episode 0: success"));
  EXPECT_THAT(sim_log, HasSubstr("episode 1: success"));
  EXPECT_THAT(policy_log, HasSubstr("2 new goals"));

  // The same episodes in one process, `apnav run`, with the same seed and policy.
  std::string cmd = "run " + scenario + " --envs 1 --episodes 2 --steps 1000 --trajectory " + run_csv + " --out " +
                    (dir.path() / "run").string();
  for (const auto& s : sets) cmd += " " + s;
  const auto r = test::run_apnav(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = test::read_csv(sim_csv), b = test::read_csv(run_csv);
  ASSERT_EQ(a.size(), b.size()) << "the lockstep run took another number of steps";
  ASSERT_GT(a.size(), 20u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].size(), b[i].size());
    for (std::size_t k = 0; k < a[i].size(); ++k) {
      if (i == 0 || k < 3 || k + 1 == a[i].size()) {
        EXPECT_EQ(a[i][k], b[i][k]) << "row " << i << " column " << a[0][k];
      } else {
        EXPECT_NEAR(std::stod(a[i][k]), std::stod(b[i][k]), 2e-5) << "row " << i << " column " << a[0][k];
      }
    }
  }
}
#endif

TEST(NodeCli, SimStopsAfterItsDuration) {
  auto r = apnav::test::run_apnav("node sim " + std::string(APNAV_SOURCE_DIR) +
                                  "/configs/base.yaml --realtime --episodes 100 --duration 1 -n namespace=/duration" +
                                  std::to_string(::getpid()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("apnav node sim: 0 episodes"));
}

TEST(NodeIntegration, ADepthFloodFromAnotherProcessStalesNothingAndOversizedImagesAreCounted) {
  // The node in its own process (hover policy: no network needed); this process feeds it at 20 Hz,
  // floods its depth topic from a second writer for 3 s, then sends images over policy.max_image_bytes
  // from a reliable and from a best-effort writer. Without the image participant's own socket, 2 of
  // 4 runs held for stale odometry (all of it arrived, late, behind the images); with it, 0 of 9.
  test::TempDir dir;
  D::NodeSettings s;
  s.ros_namespace = unique_namespace("xflood");
  const std::string log = (dir.path() / "policy.log").string();
  const pid_t node = test::spawn({APNAV_CLI, "node", "policy", std::string(APNAV_SOURCE_DIR) + "/configs/variants/active_grid_nt.yaml",
                                  "--set", "policy={plugin: apnav.policy.hover}", "-n", "namespace=" + s.ros_namespace, "-n",
                                  "policy.max_image_bytes=150000"},
                                 log);
  FakeRobot robot(s, 240, 135);
  Feeder feed(robot);
  ASSERT_TRUE(eventually([&] {
    robot.read_commands();
    return robot.velocity_count > 5;
  }, 30)) << test::read_text(log);
  robot.read_commands();
  robot.statuses.clear();  // from here on, the flood's doing
  // At least 3 s and at least 2,000 images, however long the images take (a sanitizer build, a busy
  // machine): the count is what the flood is, not a rate to assert.
  std::atomic<bool> flooding{true};
  std::thread flood([&] {
    D::Writer<sensor_msgs_msg_dds__Image_> w(robot.domain, s.topic(s.topics.depth), {false, 1, false});
    D::ImageMessage im;
    for (long i = 0; i < 2000 || flooding; ++i) {
      D::to_image(robot.frame, 300.0 + 1e-5 * static_cast<double>(i), "camera", D::DepthEncoding::k32FC1, im);
      w.write(im.msg);
    }
  });
  std::this_thread::sleep_for(std::chrono::seconds(3));
  flooding = false;
  flood.join();
  {
    // 172,800 bytes: over the limit of 150,000 and within any socket's receive buffer.
    DepthFrame big;
    big.width = 320;
    big.height = 135;
    big.metres.assign(320 * 135, 2.0f);
    D::ImageMessage im;
    D::to_image(big, 400.0, "camera", D::DepthEncoding::k32FC1, im);
    D::Writer<sensor_msgs_msg_dds__Image_> best_effort(robot.domain, s.topic(s.topics.depth), {false, 1, false});
    D::Writer<sensor_msgs_msg_dds__Image_> reliable(robot.domain, s.topic(s.topics.depth), {true, 1, false});
    ASSERT_TRUE(eventually([&] { return best_effort.matched() > 0 && reliable.matched() > 0; }));
    for (int k = 0; k < 3; ++k) {
      best_effort.write(im.msg);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    for (int k = 0; k < 3; ++k) {
      reliable.write(im.msg);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  kill(node, SIGTERM);
  EXPECT_EQ(test::wait_for(node, 30), 0);
  const std::string text = test::read_text(log);
  // Odometry never stops here: a hold for stale odometry once the node flew would be the flood's
  // doing (what the node says on its status topic, which changes only with its state).
  robot.read_commands();
  for (const auto& st : robot.statuses) EXPECT_THAT(st, ::testing::Not(HasSubstr("odometry stale"))) << text;
  // Every image here travels best effort (the node's readers are); one may be lost on the way, but
  // those that arrive are counted, whichever writer sent them (before: none, overwritten in a
  // keep-last-1 history before the node's tick took them).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("depth: [0-9]+ received, 0 malformed, ([0-9]+) oversized"))) << text;
  EXPECT_GE(std::stoi(m[1]), 4) << text;
  EXPECT_LE(std::stoi(m[1]), 6) << text;
}
