// apnav's two DDS nodes (docs/DDS.md). `PolicyNode` flies a trained policy on ROS 2 topics:
// odometry, depth, camera joint states and the goal in; velocity / yaw-rate and camera setpoints
// out, with a watchdog that holds the robot when inputs go stale. `SimNode` is the other side: the
// simulator publishing the robot's sensors on the same topics and applying the commands it gets,
// in lockstep (one control step per command, reproducible) or in real time.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "apnav/dds/dds.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/vec_env.hpp"

namespace apnav::dds {

/// ROS 2 topic names of the nodes' inputs and outputs (relative to NodeSettings::ros_namespace).
struct TopicNames {
  std::string odometry = "/odom";
  std::string depth = "/camera/depth/image_rect_raw";
  std::string camera_joint_states = "/camera_joint_states";
  std::string goal = "/goal";
  std::string local_map;  ///< empty: the policy node maps by itself
  std::string velocity_setpoint = "/apnav/velocity_setpoint";
  std::string camera_setpoint = "/apnav/camera_setpoint";
  std::string status = "/apnav/status";
  template <class A>
  void describe(A& a) {
    a("odometry", odometry, "in: nav_msgs/Odometry, pose in the odometry frame, twist in base_link (REP-105)");
    a("depth", depth, "in: sensor_msgs/Image, 32FC1 metres or 16UC1 millimetres (REP-118)");
    a("camera_joint_states", camera_joint_states, "in: sensor_msgs/JointState with the camera's pitch and yaw joints (rad)");
    a("goal", goal, "in: geometry_msgs/PoseStamped in the odometry frame; a new goal resets the policy's memory");
    a("local_map", local_map, "in (optional): std_msgs/UInt8MultiArray, an external 21^3 local grid; empty: the node maps by itself");
    a("velocity_setpoint", velocity_setpoint, "out: geometry_msgs/TwistStamped, velocity in the yaw-aligned vehicle frame (m/s), yaw rate in angular.z (rad/s)");
    a("camera_setpoint", camera_setpoint, "out: sensor_msgs/JointState, the camera's pitch and yaw setpoints (rad)");
    a("status", status, "out: std_msgs/String, 'active', 'hold: <why>' or 'arrived', on every change");
  }
};

struct NodeQos {
  QosSettings sensors{false, 5, false};  ///< best effort, keep-last 5: ROS 2's sensor-data profile (an oversized image among the last 5 is still seen)
  QosSettings goal{true, 1, false};
  QosSettings commands{true, 10, false};  ///< rmw's default profile: reliable, keep-last 10, volatile
  template <class A>
  void describe(A& a) {
    a("sensors", sensors, "odometry, depth, joint states, local map");
    a("goal", goal, "the goal");
    a("commands", commands, "velocity and camera setpoints, status");
  }
};

struct PolicyNodeSettings {
  double rate_hz = 10.0;
  std::string trigger = "timer";
  // Stale inputs stop the robot within 0.3 s of the last one: the age at which the watchdog acts
  // (at the input's deadline, not the next tick), 5 odometry periods at 20 Hz, plus a margin.
  double max_input_age_s = 0.25;
  std::uint64_t max_image_bytes = 16u << 20;
  bool resize_depth = true;
  std::string local_map_encoding = "reference";
  std::string velocity_frame = "base_link_stabilized";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("rate_hz", rate_hz, "command rate: the policy's control rate (the scenario's control_rate_hz)", between(0.1, 1000.0));
    a("trigger", trigger,
      "timer: act at rate_hz on the latest inputs (a robot); synchronized: act once per depth frame whose odometry and "
      "joint states carry the same stamp (a simulator, lockstep)",
      one_of({"timer", "synchronized"}));
    a("max_input_age_s", max_input_age_s, "inputs that arrived this long ago are stale: zero velocity at that moment, camera held", greater_than(0.0));
    a("max_image_bytes", max_image_bytes, "larger depth images are dropped and counted as oversized", at_least(1.0));
    a("resize_depth", resize_depth, "resample depth images of another size to the scenario camera's (nearest); false: drop them");
    a("local_map_encoding", local_map_encoding, "cell codes of the external local map: reference (0 unknown, 1 occupied, 2 free) or apnav (0, 1 free, 2 occupied)",
      one_of({"reference", "apnav"}));
    a("velocity_frame", velocity_frame, "frame_id of the velocity setpoints");
  }
};

struct SimNodeSettings {
  std::string mode = "lockstep";
  std::string depth_encoding = "32FC1";
  double command_timeout_s = 0.5;
  double resend_after_s = 1.0;
  double give_up_after_s = 60.0;
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string camera_frame = "camera_optical_frame";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("mode", mode, "lockstep: one control step per command, stamped in simulated time; realtime: a step every control period of wall time",
      one_of({"lockstep", "realtime"}));
    a("depth_encoding", depth_encoding, "depth images as 32FC1 (metres) or 16UC1 (millimetres)", one_of({"32FC1", "16UC1"}));
    a("command_timeout_s", command_timeout_s, "realtime: a command older than this is replaced by hovering in place", greater_than(0.0));
    a("resend_after_s", resend_after_s, "lockstep: publish the sensors again when no command came for this long", greater_than(0.0));
    a("give_up_after_s", give_up_after_s, "lockstep: stop with an error when no command came for this long", greater_than(0.0));
    a("odom_frame", odom_frame, "frame_id of odometry and goal");
    a("base_frame", base_frame, "child_frame_id of odometry");
    a("camera_frame", camera_frame, "frame_id of depth images");
  }
};

/// Everything `apnav node` reads from its --config file and -n overrides.
struct NodeSettings {
  int domain_id = 0;
  std::string dds_config;
  std::string ros_namespace;
  std::string ros_distro = "jazzy";
  std::vector<std::string> camera_joints = {"camera_pitch_joint", "camera_yaw_joint"};
  TopicNames topics;
  NodeQos qos;
  PolicyNodeSettings policy;
  SimNodeSettings sim;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("domain_id", domain_id, "DDS domain (ROS_DOMAIN_ID)", between(0, 232));
    a("dds_config", dds_config, "Cyclone DDS XML file or text; empty: apnav's loopback-only configuration");
    a("namespace", ros_namespace, "prefix of every topic (e.g. /drone1); empty: none");
    a("ros_distro", ros_distro,
      "the ROS 2 distribution whose graph lists the node (ros_discovery_info's layout: humble, or iron and after); "
      "none: not announced",
      one_of({"humble", "iron", "jazzy", "kilted", "rolling", "none"}));
    a("camera_joints", camera_joints, "names of the camera's pitch and yaw joints in JointState messages");
    a("topics", topics, "topic names");
    a("qos", qos, "quality of service per topic group");
    a("policy", policy, "apnav node policy");
    a("sim", sim, "apnav node sim");
  }
  std::string validate() const {
    return camera_joints.size() == 2 ? "" : "camera_joints: expected two names (pitch, yaw)";
  }
  /// The full ROS 2 name of `topic` under the namespace.
  [[nodiscard]] std::string topic(const std::string& name) const;
};

/// Why inputs were dropped, per topic.
struct InputCounters {
  std::uint64_t received = 0;
  std::uint64_t malformed = 0;
  std::uint64_t oversized = 0;
  std::uint64_t lost = 0;       ///< lost in transport before they arrived (DDS's sample-lost status)
};

struct PolicyNodeStats {
  std::uint64_t actions = 0;   ///< commands computed by the policy
  std::uint64_t holds = 0;     ///< hold commands (stale or missing inputs, arrived)
  std::uint64_t resets = 0;    ///< new goals
  InputCounters odometry, depth, joints, goal, local_map;
  std::string last_drop_reason;
  std::string status;          ///< the current status text
  double max_step_s = 0.0;     ///< longest policy step (map + encoder + network)
};

class PolicyNode {
 public:
  /// `policy` is the scenario's trained policy (actor-critic); the node owns no plugins.
  PolicyNode(const NodeSettings& settings, const Scenario& scenario, const RobotModel& robot, Policy& policy);
  ~PolicyNode();
  PolicyNode(const PolicyNode&) = delete;
  PolicyNode& operator=(const PolicyNode&) = delete;
  /// Runs until `stop` is set or `duration_s` (wall time) passes.
  void run(const std::atomic<bool>& stop, double duration_s = 1e300);
  [[nodiscard]] PolicyNodeStats stats() const;
  /// Called on every status change (default: a line on stderr).
  std::function<void(const std::string&)> on_status;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SimNodeResult {
  std::vector<EpisodeResult> episodes;
  std::vector<double> latencies_s;  ///< sensors published -> the command for them received
  std::uint64_t steps = 0;
  std::uint64_t resends = 0;        ///< lockstep: sensors published again for want of a command
  std::uint64_t stale_commands = 0; ///< realtime: steps flown without a fresh command
};

class SimNode {
 public:
  struct Options {
    std::int64_t episodes = 1;          ///< stop after this many episodes
    std::uint64_t first_episode = 0;
    std::ostream* trajectory = nullptr; ///< `apnav run --trajectory` rows, if set
  };
  SimNode(const NodeSettings& settings, const Scenario& scenario, const RobotModel& robot, Options options);
  ~SimNode();
  SimNode(const SimNode&) = delete;
  SimNode& operator=(const SimNode&) = delete;
  SimNodeResult run(const std::atomic<bool>& stop);
  /// Called for each finished episode (default: nothing).
  std::function<void(const EpisodeResult&)> on_episode;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Percentile `p` (0..100) of `values` (nearest rank; 0 when empty).
double percentile(std::vector<double> values, double p);

}  // namespace apnav::dds
