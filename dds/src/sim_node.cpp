// apnav node sim: the simulator behind the policy node's topics (docs/DDS.md).
#include <fmt/format.h>

#include <chrono>
#include <deque>
#include <memory>
#include <thread>

#include "apnav/dds/discovery.hpp"
#include "apnav/dds/nodes.hpp"
#include "apnav/dds/ros_convert.hpp"
#include "apnav/error.hpp"
#include "node_support.hpp"

namespace apnav::dds {

namespace {
/// Simulated time starts at 1 s: ROS reads a zero stamp as "no time".
constexpr double kSimEpoch = 1.0;
}  // namespace

struct SimNode::Impl {
  Impl(const NodeSettings& s, const Scenario& scenario, const RobotModel& robot, Options o)
      : s(s),
        options(o),
        trajectory(make_trajectory(o)),
        env(scenario, robot, env_options(o, trajectory)),
        domain(s.domain_id, s.dds_config),
        // The sensor writers are reliable: they match best-effort and reliable readers alike.
        odom(domain, s.topic(s.topics.odometry), QosSettings{true, s.qos.sensors.depth, false}),
        depth(domain, s.topic(s.topics.depth), QosSettings{true, s.qos.sensors.depth, false}),
        joints(domain, s.topic(s.topics.camera_joint_states), QosSettings{true, s.qos.sensors.depth, false}),
        goal(domain, s.topic(s.topics.goal), QosSettings{true, s.qos.goal.depth, true}),
        velocity(domain, s.topic(s.topics.velocity_setpoint), s.qos.commands),
        camera(domain, s.topic(s.topics.camera_setpoint), s.qos.commands),
        waitset(domain),
        encoding(s.sim.depth_encoding == "16UC1" ? DepthEncoding::k16UC1 : DepthEncoding::k32FC1),
        has_depth(!env.env(0).perception.depth.metres.empty()) {
    waitset.attach(velocity);
    waitset.attach(camera);
    graph = announce_node(domain, s.ros_distro, "apnav_sim", s.ros_namespace, {velocity.entity(), camera.entity()},
                          {odom.entity(), depth.entity(), joints.entity(), goal.entity()});
  }

  static std::unique_ptr<TrajectoryWriter> make_trajectory(const Options& o) {
    return o.trajectory == nullptr ? nullptr : std::make_unique<TrajectoryWriter>(*o.trajectory, "the simulator node's trajectory");
  }

  static VecEnv::Options env_options(const Options& o, const std::unique_ptr<TrajectoryWriter>& trajectory) {
    VecEnv::Options v;
    v.num_envs = 1;
    v.threads = 1;
    v.first_episode = o.first_episode;
    v.episode_limit = static_cast<std::int64_t>(o.first_episode) + o.episodes;
    if (trajectory) trajectory->attach(v);
    return v;
  }

  void publish_sensors(const Stamp& stamp) {
    const Env& e = env.env(0);
    if (e.step == 0) episode_stamp = stamp;
    // The goal first: a policy node acting on this step's sensors already holds it.
    to_pose_stamped(e.layout.goal, Quat::Identity(), 0.0, s.sim.odom_frame, goal_msg);
    goal_msg.msg.header_.stamp_ = episode_stamp;
    goal.write(goal_msg.msg);
    to_odometry(e.vehicle, 0.0, s.sim.odom_frame, s.sim.base_frame, odom_msg);
    odom_msg.msg.header_.stamp_ = stamp;
    to_joint_state(s.camera_joints, {e.perception.gimbal.pitch, e.perception.gimbal.yaw}, 0.0, joint_msg);
    joint_msg.msg.header_.stamp_ = stamp;
    odom.write(odom_msg.msg);
    joints.write(joint_msg.msg);
    if (has_depth) {
      to_image(e.perception.depth, 0.0, s.sim.camera_frame, encoding, image_msg);
      image_msg.msg.header_.stamp_ = stamp;
      depth.write(image_msg.msg);
    }
    published.emplace_back(stamp, Clock::now());
    if (published.size() > 64) published.pop_front();
  }

  /// Takes the pending commands; records the latency of the first command for each published stamp.
  void drain(Clock::time_point now) {
    velocity.take_all([&](const geometry_msgs_msg_dds__TwistStamped_& m) {
      Vec3 v;
      double yaw_rate = 0;
      if (!from_twist(m, v, yaw_rate).empty()) return;  // not a command this simulator can fly
      twist_in = {true, m.header_.stamp_, now, v, yaw_rate};
      for (auto& [stamp, sent] : published)
        if (same(stamp, m.header_.stamp_) && sent != Clock::time_point{}) {
          result.latencies_s.push_back(since(sent, now));
          sent = Clock::time_point{};  // counted
        }
    });
    camera.take_all([&](const sensor_msgs_msg_dds__JointState_& m) {
      if (!from_joint_state(m, s.camera_joints, joint_positions).empty()) return;
      camera_in = {true, m.header_.stamp_, now, Vec3(joint_positions[0], joint_positions[1], 0.0), 0.0};
    });
  }

  Command command_from_inputs() const {
    Command c;
    c.velocity = twist_in.v;
    c.yaw_rate = twist_in.yaw_rate;
    const GimbalState& g = env.env(0).perception.gimbal;
    c.camera_pitch = camera_in.have ? camera_in.v.x() : g.pitch;
    c.camera_yaw = camera_in.have ? camera_in.v.y() : g.yaw;
    return c;
  }

  void advance(const Command& c) {
    env.step_commands(std::span<const Command>(&c, 1));
    ++result.steps;
    if (trajectory) trajectory->write_step(env);
    for (const auto& r : env.finished()) {
      result.episodes.push_back(r);
      if (on_episode) on_episode(r);
    }
  }

  void run_lockstep(const std::atomic<bool>& stop) {
    const bool needs_camera = env.has_camera_actuator();
    // Let discovery find the policy node first: sensors published before it would be lost.
    for (const auto t0 = Clock::now(); !stop.load() && since(t0, Clock::now()) < s.sim.give_up_after_s;) {
      if (velocity.matched() > 0 && odom.matched() > 0 && (!has_depth || depth.matched() > 0)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (std::uint64_t k = 0; !env.all_done() && !stop.load(); ++k) {
      const Stamp stamp = to_time(kSimEpoch + static_cast<double>(k) * env.control_dt());
      publish_sensors(stamp);
      auto sent = Clock::now();
      const auto asked = sent;
      for (;;) {
        if (stop.load()) return;
        waitset.wait(0.05);
        const auto now = Clock::now();
        drain(now);
        const bool have_twist = twist_in.have && same(twist_in.stamp, stamp);
        const bool have_camera = !needs_camera || (camera_in.have && same(camera_in.stamp, stamp));
        if (have_twist && have_camera) break;
        if (since(asked, now) > s.sim.give_up_after_s)
          throw Error(fmt::format("apnav node sim: no command for step {} within {:.0f} s (sim.give_up_after_s): is "
                                  "'apnav node policy' running with policy.trigger: synchronized on domain {}{}?",
                                  k, s.sim.give_up_after_s, s.domain_id,
                                  s.ros_namespace.empty() ? "" : ", namespace " + s.ros_namespace));
        if (since(sent, now) > s.sim.resend_after_s) {
          publish_sensors(stamp);  // a lost sample, or a policy node that joined late
          sent = now;
          ++result.resends;
        }
      }
      advance(command_from_inputs());
    }
  }

  void run_realtime(const std::atomic<bool>& stop) {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(env.control_dt()));
    auto next = Clock::now();
    for (std::uint64_t k = 0; !env.all_done() && !stop.load(); ++k) {
      publish_sensors(to_time(wall_seconds()));
      next += period;
      for (auto now = Clock::now(); now < next && !stop.load(); now = Clock::now()) {
        waitset.wait(since(now, next));
        drain(Clock::now());
      }
      const auto now = Clock::now();
      Command c;
      if (twist_in.have && since(twist_in.received, now) <= s.sim.command_timeout_s) {
        c = command_from_inputs();
      } else {
        // The autopilot's offboard timeout: hover in place, camera where it is.
        const GimbalState& g = env.env(0).perception.gimbal;
        c.camera_pitch = g.pitch;
        c.camera_yaw = g.yaw;
        ++result.stale_commands;
      }
      advance(c);
      if (now > next + period) next = now;  // fell behind: do not burst
    }
  }

  struct Input {
    bool have = false;
    Stamp stamp{};
    Clock::time_point received{};
    Vec3 v = Vec3::Zero();
    double yaw_rate = 0.0;
  };

  NodeSettings s;
  Options options;
  std::unique_ptr<TrajectoryWriter> trajectory;  // before env, whose episode-end hook writes to it
  VecEnv env;
  Domain domain;
  Writer<nav_msgs_msg_dds__Odometry_> odom;
  Writer<sensor_msgs_msg_dds__Image_> depth;
  Writer<sensor_msgs_msg_dds__JointState_> joints;
  Writer<geometry_msgs_msg_dds__PoseStamped_> goal;
  Reader<geometry_msgs_msg_dds__TwistStamped_> velocity;
  Reader<sensor_msgs_msg_dds__JointState_> camera;
  WaitSet waitset;
  std::unique_ptr<GraphAnnouncer> graph;  // the node in the ROS 2 graph (ros_discovery_info)
  DepthEncoding encoding;
  bool has_depth;
  Stamp episode_stamp{};
  std::deque<std::pair<Stamp, Clock::time_point>> published;
  Input twist_in, camera_in;
  std::vector<double> joint_positions;
  OdometryMessage odom_msg;
  JointStateMessage joint_msg;
  ImageMessage image_msg;
  PoseStampedMessage goal_msg;
  SimNodeResult result;
  std::function<void(const EpisodeResult&)> on_episode;
};

SimNode::SimNode(const NodeSettings& settings, const Scenario& scenario, const RobotModel& robot, Options options)
    : impl_(std::make_unique<Impl>(settings, scenario, robot, options)) {}

SimNode::~SimNode() = default;

SimNodeResult SimNode::run(const std::atomic<bool>& stop) {
  impl_->on_episode = on_episode;
  if (impl_->s.sim.mode == "realtime") impl_->run_realtime(stop);
  else impl_->run_lockstep(stop);
  return impl_->result;
}

}  // namespace apnav::dds
