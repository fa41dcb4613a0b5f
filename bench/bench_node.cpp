// bench_node: apnav's DDS nodes on loopback, two processes (docs/PERFORMANCE.md, "DDS nodes").
//
// 1. Latency. This process runs `node sim` in real time at 10 Hz (SimNode); a child process runs
//    `apnav node policy` with trigger synchronized. Per control step: the sensors published (goal,
//    odometry, joint states, depth image) -> the velocity setpoint for that stamp received back.
//    Measured: the shipped policy; the same scenario with the hover policy (the node's work without
//    the network). Baseline, same run: an echo process (this binary with --echo) that answers each
//    depth image with a command of its stamp: DDS transport of the same messages, no processing.
// 2. Rate under a flood. The child runs the shipped policy with trigger timer at 10 Hz; this process
//    feeds it inputs at 20 Hz and receives its commands; measured: with a thread writing the
//    odometry topic, then the depth topic, as fast as it can; baseline: without. Intervals between
//    received commands, and the child's holds (a flood on depth must not stale the odometry).
//
// A one-episode warm-up run comes first and is not reported.
//
//   build/bin/bench_node [--episodes N] [--seconds S] [--watchdog-only | --flood-only]
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "apnav/dds/nodes.hpp"
#include "apnav/dds/ros_convert.hpp"
#include "apnav/plugin/registry.hpp"
#include "process_support.hpp"

using namespace apnav;
namespace D = apnav::dds;
using Clock = std::chrono::steady_clock;

namespace {

const std::string kSource = APNAV_SOURCE_DIR;
const std::string kShipped = kSource + "/configs/shipped/active_grid_nt_fast.yaml";
// The shipped scenario's perception with the base scenario's hover policy.
const std::string kHoverScenario = kSource + "/configs/variants/active_grid_nt.yaml";
const std::vector<std::string> kHoverSets = {"sensors.depth.width=120", "sensors.depth.height=68",
                                             "mapping.local_map.pixel_stride=1", "mapping.ground_truth.pixel_stride=2",
                                             "mapping.reference_map.pixel_stride=2"};

/// The lines of the child's summary (everything after its first "apnav node policy: N commands").
std::string summary(const std::string& log) {
  const auto at = log.find(" commands from the policy");
  if (at == std::string::npos) return log;
  return log.substr(log.rfind('\n', at) + 1);
}

/// --echo NAMESPACE: answer every depth image with a zero command of its stamp, until SIGTERM.
std::atomic<bool> g_stop{false};
extern "C" void on_term(int) { g_stop = true; }

int run_echo(const std::string& ns) {
  std::signal(SIGTERM, on_term);
  D::NodeSettings s;
  s.ros_namespace = ns;
  D::Domain domain(s.domain_id, s.dds_config);
  D::Reader<nav_msgs_msg_dds__Odometry_> odom(domain, s.topic(s.topics.odometry), s.qos.sensors);
  D::Reader<sensor_msgs_msg_dds__JointState_> joints(domain, s.topic(s.topics.camera_joint_states), s.qos.sensors);
  D::Reader<sensor_msgs_msg_dds__Image_> depth(domain, s.topic(s.topics.depth), s.qos.sensors);
  D::Writer<geometry_msgs_msg_dds__TwistStamped_> velocity(domain, s.topic(s.topics.velocity_setpoint), s.qos.commands);
  D::Writer<sensor_msgs_msg_dds__JointState_> camera(domain, s.topic(s.topics.camera_setpoint), s.qos.commands);
  D::WaitSet ws(domain);
  ws.attach(depth);
  D::TwistStampedMessage tm;
  D::JointStateMessage jm;
  while (!g_stop) {
    ws.wait(0.05);
    odom.take_all([](const auto&) {});
    joints.take_all([](const auto&) {});
    depth.take_all([&](const sensor_msgs_msg_dds__Image_& m) {
      D::to_twist(Vec3::Zero(), 0.0, 0.0, "base_link", tm);
      tm.msg.header_.stamp_ = m.header_.stamp_;
      D::to_joint_state(s.camera_joints, {0.0, 0.0}, 0.0, jm);
      jm.msg.header_.stamp_ = m.header_.stamp_;
      velocity.write(tm.msg);
      camera.write(jm.msg);
    });
  }
  return 0;
}

std::string g_self;  // this binary, for the echo child

struct Child {
  Child(const std::string& scenario, const std::vector<std::string>& sets, const std::string& ns, const std::string& trigger,
        const std::string& log)
      : log(log) {
    std::vector<std::string> a = {APNAV_CLI, "node", "policy", scenario, "-n", "namespace=" + ns, "-n", "policy.trigger=" + trigger};
    for (const auto& s : sets) a.insert(a.end(), {"--set", s});
    if (scenario.empty()) a = {g_self, "--echo", ns};
    pid = test::spawn(a, log);
  }
  std::string stop() {
    kill(pid, SIGTERM);
    test::wait_for(pid, 30);
    return summary(test::read_text(log));
  }
  std::string log;
  pid_t pid;
};

struct Latency {
  std::vector<double> s;
  std::uint64_t steps = 0, stale = 0;
  int successes = 0, episodes = 0;
};

Latency measure_latency(const std::string& policy_scenario, const std::vector<std::string>& policy_sets, int episodes,
                        const std::string& tag, std::string& child_summary) {
  PluginRegistry registry(PluginRegistry::default_search_path());
  Scenario scenario = Scenario::load(kShipped, {}, registry);
  RobotModel robot = RobotModel::load(scenario.spec().robot);
  D::NodeSettings s;
  s.ros_namespace = "/bench_" + tag + std::to_string(getpid());
  s.sim.mode = "realtime";
  Child child(policy_scenario, policy_sets, s.ros_namespace, "synchronized", "/tmp/bench_node_" + tag + ".log");
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the child loads its policy and finds the topics
  D::SimNode::Options o;
  o.episodes = episodes;
  D::SimNode sim(s, scenario, robot, o);
  std::atomic<bool> stop{false};
  const auto r = sim.run(stop);
  child_summary = child.stop();
  Latency l;
  l.s = r.latencies_s;
  l.steps = r.steps;
  l.stale = r.stale_commands;
  l.episodes = static_cast<int>(r.episodes.size());
  for (const auto& e : r.episodes) l.successes += e.outcome == Outcome::kSuccess;
  return l;
}

struct Rate {
  std::vector<double> intervals_s;
  std::uint64_t flood_messages = 0;
  double seconds = 0;
};

/// A robot's inputs for a policy node in a child process (shipped policy, trigger timer): goal,
/// odometry (while `odometry_on`), joint states and a 120 x 68 depth image at 20 Hz, and the node's
/// velocity setpoints read back.
struct FedNode {
  explicit FedNode(const std::string& name)
      : ns("/bench_" + name + std::to_string(getpid())),
        child(kShipped, {}, ns, "timer", "/tmp/bench_node_" + name + ".log"),
        domain(s().domain_id, s().dds_config),
        odom(domain, topic(s().topics.odometry), {true, 1, false}),
        depth(domain, topic(s().topics.depth), {true, 1, false}),
        joints(domain, topic(s().topics.camera_joint_states), {true, 1, false}),
        goal(domain, topic(s().topics.goal), {true, 1, true}),
        velocity(domain, topic(s().topics.velocity_setpoint), {true, 100, false}) {
    frame.width = 120;  // the shipped scenario's camera
    frame.height = 68;
    frame.metres.assign(120 * 68, 6.0f);
    vehicle.position = Vec3(0, 0, 1.5);
    feeder = std::thread([this] {
      D::OdometryMessage om;
      D::JointStateMessage jm;
      D::ImageMessage im;
      D::PoseStampedMessage gm;
      D::to_pose_stamped(Vec3(50, 0, 1.5), Quat::Identity(), 1.0, "odom", gm);
      for (int k = 0; feeding; ++k) {
        const double t = 1.0 + 0.05 * k;
        goal.write(gm.msg);
        if (odometry_on) {
          D::to_odometry(vehicle, t, "odom", "base_link", om);
          odom.write(om.msg);
          last_odometry = Clock::now().time_since_epoch().count();
        }
        D::to_joint_state(s().camera_joints, {0.0, 0.0}, t, jm);
        joints.write(jm.msg);
        D::to_image(frame, t, "camera", D::DepthEncoding::k32FC1, im);
        depth.write(im.msg);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  /// Stops feeding; the child's summary.
  std::string stop() {
    feeding = false;
    if (feeder.joinable()) feeder.join();
    return child.stop();
  }
  ~FedNode() {
    feeding = false;
    if (feeder.joinable()) feeder.join();
  }
  static const D::NodeSettings& s() {
    static const D::NodeSettings settings;
    return settings;
  }
  std::string topic(const std::string& name) const {
    D::NodeSettings t;
    t.ros_namespace = ns;
    return t.topic(name);
  }
  /// Waits up to `seconds` for a command whose velocity is (zero) or (not zero); when it arrived.
  Clock::time_point wait_for(bool zero, double seconds) {
    for (auto t0 = Clock::now(); std::chrono::duration<double>(Clock::now() - t0).count() < seconds;) {
      velocity.wait(0.01);
      Clock::time_point got{};
      velocity.take_all([&](const geometry_msgs_msg_dds__TwistStamped_& m) {
        const auto& l = m.twist_.linear_;
        const bool is_zero = l.x_ == 0 && l.y_ == 0 && l.z_ == 0 && m.twist_.angular_.z_ == 0;
        if (is_zero == zero && got == Clock::time_point{}) got = Clock::now();
      });
      if (got != Clock::time_point{}) return got;
    }
    return {};
  }

  std::string ns;
  Child child;
  D::Domain domain;
  D::Writer<nav_msgs_msg_dds__Odometry_> odom;
  D::Writer<sensor_msgs_msg_dds__Image_> depth;
  D::Writer<sensor_msgs_msg_dds__JointState_> joints;
  D::Writer<geometry_msgs_msg_dds__PoseStamped_> goal;
  D::Reader<geometry_msgs_msg_dds__TwistStamped_> velocity;
  DepthFrame frame;
  VehicleState vehicle;
  std::atomic<bool> feeding{true}, odometry_on{true};
  std::atomic<Clock::rep> last_odometry{0};
  std::thread feeder;
};

enum class Flood { kNone, kOdometry, kDepth };

Rate measure_rate(Flood flood, double seconds, std::string& child_summary) {
  FedNode n(flood == Flood::kNone ? "rate" : flood == Flood::kOdometry ? "rate_flood" : "rate_depth_flood");
  std::atomic<bool> flooding{false};
  std::atomic<std::uint64_t> flooded{0};
  std::thread flooder([&] {
    // A second writer on the flooded topic, in this process: the node is in the child.
    D::Writer<nav_msgs_msg_dds__Odometry_> odom(n.domain, n.topic(FedNode::s().topics.odometry), {true, 1, false});
    D::Writer<sensor_msgs_msg_dds__Image_> depth(n.domain, n.topic(FedNode::s().topics.depth), {true, 1, false});
    D::OdometryMessage om;
    D::ImageMessage im;
    while (!flooding && n.feeding) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    for (std::uint64_t i = 0; flooding; ++i) {
      const double t = 1e6 + 1e-6 * static_cast<double>(i);
      if (flood == Flood::kOdometry) {
        D::to_odometry(n.vehicle, t, "odom", "base_link", om);
        odom.write(om.msg);
      } else {
        D::to_image(n.frame, t, "camera", D::DepthEncoding::k32FC1, im);
        depth.write(im.msg);
      }
      ++flooded;
    }
  });
  // Wait until the node flies (its first commands), then measure.
  for (auto t0 = Clock::now(); std::chrono::duration<double>(Clock::now() - t0).count() < 30;) {
    if (n.velocity.take_all([](const auto&) {}) > 3) break;
    n.velocity.wait(0.1);
  }
  flooding = flood != Flood::kNone;
  Rate r;
  const auto t0 = Clock::now();
  Clock::time_point last{};
  while ((r.seconds = std::chrono::duration<double>(Clock::now() - t0).count()) < seconds) {
    n.velocity.wait(0.05);
    const auto now = Clock::now();
    n.velocity.take_all([&](const auto&) {
      if (last != Clock::time_point{}) r.intervals_s.push_back(std::chrono::duration<double>(now - last).count());
      last = now;
    });
  }
  flooding = false;
  n.feeding = false;
  flooder.join();
  r.flood_messages = flooded;
  child_summary = n.stop();
  return r;
}

/// The watchdog over the wire: the node flies on inputs at 20 Hz; the odometry stops; measured: the
/// last odometry written -> the first zero-velocity command received. `runs` times, the odometry
/// restarted between them.
std::vector<double> measure_watchdog(int runs, std::string& child_summary) {
  FedNode n("watchdog");
  std::vector<double> delays;
  for (int r = 0; r < runs; ++r) {
    n.odometry_on = true;
    if (n.wait_for(false, 30) == Clock::time_point{}) break;  // flying again
    // Stop at a varied phase of the node's 10 Hz tick.
    std::this_thread::sleep_for(std::chrono::milliseconds(200 + 37 * r));
    n.odometry_on = false;
    std::this_thread::sleep_for(std::chrono::milliseconds(60));  // the feeder's current step is done
    const Clock::time_point last(Clock::duration(n.last_odometry.load()));
    const Clock::time_point zero = n.wait_for(true, 5);
    if (zero == Clock::time_point{}) break;
    delays.push_back(std::chrono::duration<double>(zero - last).count());
  }
  child_summary = n.stop();
  return delays;
}

}  // namespace

int main(int argc, char** argv) {
  g_self = std::filesystem::canonical("/proc/self/exe").string();
  if (argc == 3 && std::string(argv[1]) == "--echo") return run_echo(argv[2]);
  int episodes = 3, watchdog_runs = 10;
  double seconds = 10;
  bool watchdog_only = false, flood_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--help" || k == "-h") {
      std::cout << "usage: bench_node [--episodes N] [--seconds S] [--watchdog-runs N] [--watchdog-only | --flood-only]\n"
                   "  latency (N episodes per setup), command rate under a flood (S seconds each), and the\n"
                   "  watchdog: the last odometry -> the first zero-velocity command, over the wire\n";
      return 0;
    } else if (k == "--watchdog-only") {
      watchdog_only = true;
    } else if (k == "--flood-only") {
      flood_only = true;
    } else if (has_value && (k == "--episodes" || k == "--seconds" || k == "--watchdog-runs")) {
      const std::string v = argv[++i];
      if (k == "--episodes") episodes = std::atoi(v.c_str());
      else if (k == "--seconds") seconds = std::atof(v.c_str());
      else watchdog_runs = std::atoi(v.c_str());
    } else {
      std::cerr << "bench_node: unknown or incomplete option '" << k << "' (--help)\n";
      return 2;
    }
  }
  auto watchdog = [&] {
    std::string log;
    const auto d = measure_watchdog(watchdog_runs, log);
    std::cout << "watchdog: the last odometry written -> the first zero-velocity command received (shipped policy, "
                 "trigger timer at 10 Hz, max_input_age_s 0.25)\n  "
              << d.size() << " runs:";
    for (double x : d) std::cout << fmt::format(" {:.0f}", 1e3 * x);
    std::cout << fmt::format(" ms; max {:.0f} ms\n", 1e3 * D::percentile(d, 100));
  };
  if (watchdog_only) {
    watchdog();
    return 0;
  }
  auto rates = [&] {
    std::string calm_log, flood_log, depth_log;
    const auto calm = measure_rate(Flood::kNone, seconds, calm_log);
    const auto flood = measure_rate(Flood::kOdometry, seconds, flood_log);
    const auto depth = measure_rate(Flood::kDepth, seconds, depth_log);
    auto rate = [](const char* name, const Rate& r, const char* what) {
      return fmt::format("{}: {:.2f} commands/s, interval p50 {:.1f} ms, p99 {:.1f} ms, max {:.1f} ms; flood {:.0f} {} msgs/s\n",
                         name, static_cast<double>(r.intervals_s.size()) / r.seconds, 1e3 * D::percentile(r.intervals_s, 50),
                         1e3 * D::percentile(r.intervals_s, 99), 1e3 * D::percentile(r.intervals_s, 100),
                         static_cast<double>(r.flood_messages) / r.seconds, what);
    };
    std::cout << "policy node command rate, trigger timer at 10 Hz, inputs at 20 Hz\n"
              << rate("  baseline (no flood)", calm, "no") << "  policy node (calm): " << calm_log
              << rate("  flood on the odometry topic", flood, "odometry") << "  policy node (odometry flood): " << flood_log
              << rate("  flood on the depth topic", depth, "depth") << "  policy node (depth flood): " << depth_log;
  };
  if (flood_only) {
    rates();
    return 0;
  }
  std::string base_log, shipped_log;
  // Warm-up (not reported): the first run in a process pays for first-touch pages and caches.
  (void)measure_latency(kHoverScenario, kHoverSets, 1, "warmup", base_log);
  std::string echo_log;
  const auto echo = measure_latency("", {}, episodes, "echo", echo_log);
  const auto base = measure_latency(kHoverScenario, kHoverSets, episodes, "hover", base_log);
  const auto shipped = measure_latency(kShipped, {}, episodes, "shipped", shipped_log);
  auto line = [](const char* name, const Latency& l) {
    return fmt::format("{}: {} steps, {} samples, latency p50 {:.2f} ms, p99 {:.2f} ms, max {:.2f} ms; {} steps without a "
                       "fresh command; {}/{} episodes reached the goal\n",
                       name, l.steps, l.s.size(), 1e3 * D::percentile(l.s, 50), 1e3 * D::percentile(l.s, 99),
                       1e3 * D::percentile(l.s, 100), l.stale, l.successes, l.episodes);
  };
  std::cout << "sensor publish -> command received, 10 Hz real time, loopback, two processes\n"
            << line("  baseline (echo: DDS transport of the same messages, no processing)", echo)
            << line("  policy node, hover policy (depth conversion, map, encoder, no network)", base)
            << line("  shipped policy (the same + the actor-critic network)", shipped)
            << "  policy node (shipped): " << shipped_log;
  rates();
  watchdog();
  return 0;
}
