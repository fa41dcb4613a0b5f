// apnav node policy: the trained policy on ROS 2 topics (docs/DDS.md).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <mutex>
#include <thread>

#include "apnav/dds/discovery.hpp"
#include "apnav/dds/nodes.hpp"
#include "apnav/dds/ros_convert.hpp"
#include "apnav/error.hpp"
#include "apnav/sim/onboard.hpp"
#include "node_support.hpp"

namespace apnav::dds {

std::string NodeSettings::topic(const std::string& name) const {
  if (ros_namespace.empty()) return name;
  std::string ns = ros_namespace;
  if (ns.front() != '/') ns.insert(ns.begin(), '/');
  while (ns.size() > 1 && ns.back() == '/') ns.pop_back();
  return ns + (name.empty() || name.front() != '/' ? "/" : "") + name;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

struct PolicyNode::Impl {
  template <class T>
  struct Latest {
    bool have = false;
    T value{};
    Stamp stamp{};
    Clock::time_point received{};
  };

  Impl(const NodeSettings& s, const Scenario& scenario, const RobotModel& robot, Policy& policy)
      : s(s),
        pipeline(scenario, robot, policy),
        domain(s.domain_id, s.dds_config),
        image_domain(s.domain_id, s.dds_config, Domain::Instance::own),
        odom(domain, s.topic(s.topics.odometry), s.qos.sensors),
        depth(image_domain, s.topic(s.topics.depth), s.qos.sensors),
        joints(domain, s.topic(s.topics.camera_joint_states), s.qos.sensors),
        goal(domain, s.topic(s.topics.goal), s.qos.goal),
        velocity(domain, s.topic(s.topics.velocity_setpoint), s.qos.commands),
        camera(domain, s.topic(s.topics.camera_setpoint), s.qos.commands),
        status(domain, s.topic(s.topics.status), s.qos.commands),
        waitset(domain) {
    if (!s.topics.local_map.empty()) {
      if (!pipeline.observes_grid())
        throw ConfigError("topics.local_map: scenario '" + scenario.spec().name + "' does not observe a local grid");
      local_map = std::make_unique<Reader<std_msgs_msg_dds__UInt8MultiArray_>>(domain, s.topic(s.topics.local_map), s.qos.sensors);
      waitset.attach(*local_map);
    } else if (pipeline.observes_grid() && !pipeline.maps_itself()) {
      throw ConfigError("scenario '" + scenario.spec().name +
                        "' observes a local grid but enables no mapping plugin; set topics.local_map to an external map");
    }
    waitset.attach(odom);
    waitset.attach(depth);
    waitset.attach(joints);
    waitset.attach(goal);
    std::vector<dds_entity_t> readers{odom.entity(), joints.entity(), goal.entity()};
    if (local_map) readers.push_back(local_map->entity());
    graph = announce_node(domain, s.ros_distro, "apnav_policy", s.ros_namespace, readers,
                          {velocity.entity(), camera.entity(), status.entity()});
    // A ROS 2 node lives in one participant: the image reader's participant is a node of its own.
    image_graph = announce_node(image_domain, s.ros_distro, "apnav_policy_images", s.ros_namespace, {depth.entity()}, {});
  }

  void drop(InputCounters& c, bool oversized, const std::string& reason) {
    (oversized ? c.oversized : c.malformed)++;
    stats.last_drop_reason = reason;
  }

  /// When a reader's newest sample arrived: its listener's stamp, not the time it is taken.
  template <class R>
  static Clock::time_point arrival(const R& reader, Clock::time_point now) {
    const Clock::time_point t = reader.last_arrival();
    return t == Clock::time_point{} || t > now ? now : t;
  }

  /// When the first input the node acts on goes stale (the watchdog's deadline); max() when none can.
  Clock::time_point stale_at() const {
    const auto age = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.policy.max_input_age_s));
    Clock::time_point t = Clock::time_point::max();
    auto consider = [&](const auto& in) {
      if (in.have) t = std::min(t, in.received + age);
    };
    consider(odom_in);
    if (pipeline.needs_depth()) consider(depth_in);
    if (pipeline.has_camera_actuator()) consider(joints_in);
    if (local_map) consider(map_in);
    return t;
  }

  void drain(Clock::time_point now) {
    std::lock_guard lock(mutex);
    odom.take_all([&](const nav_msgs_msg_dds__Odometry_& m) {
      ++stats.odometry.received;
      VehicleState v;
      if (auto err = from_odometry(m, v); !err.empty()) return drop(stats.odometry, false, "odometry: " + err);
      odom_in = {true, v, m.header_.stamp_, arrival(odom, now)};
    });
    depth.take_all([&](const sensor_msgs_msg_dds__Image_& m) {
      ++stats.depth.received;
      if (m.data_._length > s.policy.max_image_bytes)
        return drop(stats.depth, true, fmt::format("depth: {} bytes exceed policy.max_image_bytes ({})", m.data_._length,
                                                   s.policy.max_image_bytes));
      if (auto err = from_image(m, 0, 0, frame); !err.empty()) return drop(stats.depth, false, "depth: " + err);
      const int w = pipeline.depth_width(), h = pipeline.depth_height();
      if (frame.width != w || frame.height != h) {
        if (!s.policy.resize_depth)
          return drop(stats.depth, false, fmt::format("depth: {} x {} image, the scenario camera is {} x {} (policy.resize_depth is off)",
                                                      frame.width, frame.height, w, h));
        resize_nearest(frame.metres, frame.width, frame.height, w, h, depth_in.value);
      } else {
        depth_in.value.swap(frame.metres);
      }
      depth_in.have = true;
      depth_in.stamp = m.header_.stamp_;
      depth_in.received = arrival(depth, now);
    });
    joints.take_all([&](const sensor_msgs_msg_dds__JointState_& m) {
      ++stats.joints.received;
      if (auto err = from_joint_state(m, s.camera_joints, joint_positions); !err.empty())
        return drop(stats.joints, false, "camera joint states: " + err);
      joints_in = {true, GimbalState{joint_positions[0], joint_positions[1]}, m.header_.stamp_, arrival(joints, now)};
    });
    goal.take_all([&](const geometry_msgs_msg_dds__PoseStamped_& m) {
      ++stats.goal.received;
      Vec3 p;
      if (auto err = from_pose_stamped(m, p); !err.empty()) return drop(stats.goal, false, "goal: " + err);
      // A goal that differs in place or stamp starts a new episode (the reference resets on every
      // /target message; a simulator republishing the same goal must not reset the memory).
      if (!goal_in.have || (p - goal_in.value).norm() > 1e-6 || !same(m.header_.stamp_, goal_in.stamp)) new_goal = true;
      goal_in = {true, p, m.header_.stamp_, now};
    });
    if (local_map)
      local_map->take_all([&](const std_msgs_msg_dds__UInt8MultiArray_& m) {
        ++stats.local_map.received;
        const auto enc = s.policy.local_map_encoding == "apnav" ? GridEncoding::kApnav : GridEncoding::kReference;
        if (auto err = from_local_map(m, enc, map_in.value); !err.empty()) return drop(stats.local_map, false, "local map: " + err);
        map_in.have = true;
        map_in.received = arrival(*local_map, now);
      });
  }

  /// Why the node cannot act now ("" when it can).
  std::string not_ready(Clock::time_point now) const {
    const double max_age = s.policy.max_input_age_s;
    auto check = [&](const auto& in, const char* name) -> std::string {
      if (!in.have) return fmt::format("no {} yet", name);
      const double age = since(in.received, now);
      return age >= max_age ? fmt::format("{} stale ({:.2f} s old)", name, age) : std::string();
    };
    if (auto r = check(odom_in, "odometry"); !r.empty()) return r;
    if (pipeline.needs_depth())
      if (auto r = check(depth_in, "depth image"); !r.empty()) return r;
    if (pipeline.has_camera_actuator())
      if (auto r = check(joints_in, "camera joint states"); !r.empty()) return r;
    if (local_map)
      if (auto r = check(map_in, "local map"); !r.empty()) return r;
    if (!goal_in.have) return "no goal yet";
    return {};
  }

  void publish(const Vec3& v, double yaw_rate, double pitch, double yaw, const Stamp& stamp) {
    to_twist(v, yaw_rate, 0.0, s.policy.velocity_frame, twist_msg);
    twist_msg.msg.header_.stamp_ = stamp;
    to_joint_state(s.camera_joints, {pitch, yaw}, 0.0, joint_msg);
    joint_msg.msg.header_.stamp_ = stamp;
    velocity.write(twist_msg.msg);
    camera.write(joint_msg.msg);
    last_publish = Clock::now();
  }

  void set_status(const std::string& text) {
    // Published when the state changes, not when only its detail does: "hold: odometry stale (0.31 s
    // old)" and "(0.41 s old)" are one state, else a holding node would republish at its tick rate.
    auto state = [](const std::string& t) { return t.substr(0, t.find(" (")); };
    {
      std::lock_guard lock(mutex);
      if (state(text) == state(stats.status)) return;
      stats.status = text;
    }
    to_string_message(text, status_msg);
    status.write(status_msg.msg);
    if (on_status) on_status(text);
  }

  void hold(const std::string& why, Clock::time_point now) {
    // The camera holds where it is (or at its last setpoint when its angles are not known).
    const bool angles = joints_in.have && since(joints_in.received, now) <= s.policy.max_input_age_s;
    const double pitch = angles ? joints_in.value.pitch : last_camera[0];
    const double yaw = angles ? joints_in.value.yaw : last_camera[1];
    publish(Vec3::Zero(), 0.0, pitch, yaw, to_time(wall_seconds()));
    {
      std::lock_guard lock(mutex);
      ++stats.holds;
    }
    set_status(why == "arrived" ? why : "hold: " + why);
    commanding = false;
  }

  void act(Clock::time_point now) {
    if (auto why = not_ready(now); !why.empty()) return hold(why, now);
    if (new_goal) {
      pipeline.reset();
      new_goal = false;
      std::lock_guard lock(mutex);
      ++stats.resets;
    }
    if ((goal_in.value - odom_in.value.position).norm() < pipeline.success_radius()) return hold("arrived", now);
    OnboardPipeline::Inputs in;
    in.vehicle = odom_in.value;
    in.gimbal = pipeline.has_camera_actuator() ? joints_in.value : GimbalState{};
    in.goal = goal_in.value;
    in.depth = depth_in.value;
    in.external_grid = local_map ? &map_in.value : nullptr;
    const auto t0 = Clock::now();
    const Command& c = pipeline.step(in);
    const double took = since(t0, Clock::now());
    last_camera = {c.camera_pitch, c.camera_yaw};
    publish(c.velocity, c.yaw_rate, c.camera_pitch, c.camera_yaw, odom_in.stamp);
    {
      std::lock_guard lock(mutex);
      ++stats.actions;
      stats.max_step_s = std::max(stats.max_step_s, took);
    }
    acted_stamp = odom_in.stamp;
    acted_once = true;
    commanding = true;
    set_status("active");
  }

  /// synchronized trigger: a depth frame, odometry and joint states of one stamp not acted on yet.
  bool synchronized_set_ready() const {
    if (!odom_in.have) return false;
    if (acted_once && same(odom_in.stamp, acted_stamp)) return false;
    if (pipeline.needs_depth() && !(depth_in.have && same(depth_in.stamp, odom_in.stamp))) return false;
    if (pipeline.has_camera_actuator() && !(joints_in.have && same(joints_in.stamp, odom_in.stamp))) return false;
    return true;
  }

  void run(const std::atomic<bool>& stop, double duration_s) {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / s.policy.rate_hz));
    const auto start = Clock::now();
    const bool synchronized = s.policy.trigger == "synchronized";
    const double period_s = 1.0 / s.policy.rate_hz;
    auto next_tick = start + period;
    last_publish = start;
    while (!stop.load() && since(start, Clock::now()) < duration_s) {
      // Wake at the next tick, when a commanded motion's inputs go stale (the watchdog acts then,
      // not at the next tick), and at least every 50 ms to watch the stop flag.
      const auto wake = std::min({next_tick, Clock::now() + std::chrono::milliseconds(50),
                                  commanding ? stale_at() : Clock::time_point::max()});
      if (synchronized) {
        waitset.wait(std::max(0.0, since(Clock::now(), wake)));
      } else {
        // A timer node reads its inputs once per tick: a flood of input messages costs it nothing.
        std::this_thread::sleep_until(wake);
      }
      auto now = Clock::now();
      drain(now);
      if (commanding && now >= stale_at()) {
        // Watchdog: the last command moves the robot on inputs that are now too old.
        if (auto why = not_ready(now); !why.empty()) hold(why, now);
      }
      if (synchronized) {
        if (synchronized_set_ready()) {
          drain(now);  // a goal published just before this step's sensors
          act(now);
          next_tick = Clock::now() + period;
        } else if (now >= next_tick) {
          // Watchdog: nothing to act on for a period; hold if the inputs are stale.
          if (auto why = not_ready(now); !why.empty() && since(last_publish, now) >= period_s) hold(why, now);
          next_tick = now + period;
        }
      } else if (now >= next_tick) {
        act(now);
        next_tick += period;
        if (next_tick < now) next_tick = now + period;  // overran: skip, do not burst
      }
    }
  }

  NodeSettings s;
  OnboardPipeline pipeline;
  Domain domain;
  // Depth images on a participant in a Cyclone instance of its own (the same domain on the wire): its
  // own sockets and receive threads, so a flood of images cannot queue ahead of the odometry (issue 25).
  Domain image_domain;
  Reader<nav_msgs_msg_dds__Odometry_> odom;
  Reader<sensor_msgs_msg_dds__Image_> depth;
  Reader<sensor_msgs_msg_dds__JointState_> joints;
  Reader<geometry_msgs_msg_dds__PoseStamped_> goal;
  std::unique_ptr<Reader<std_msgs_msg_dds__UInt8MultiArray_>> local_map;
  Writer<geometry_msgs_msg_dds__TwistStamped_> velocity;
  Writer<sensor_msgs_msg_dds__JointState_> camera;
  Writer<std_msgs_msg_dds__String_> status;
  WaitSet waitset;
  std::unique_ptr<GraphAnnouncer> graph, image_graph;  // the nodes in the ROS 2 graph (ros_discovery_info)

  Latest<VehicleState> odom_in;
  Latest<std::vector<float>> depth_in;
  Latest<GimbalState> joints_in;
  Latest<Vec3> goal_in;
  Latest<LocalGrid> map_in;
  bool new_goal = false;
  Stamp acted_stamp{};
  bool acted_once = false;
  bool commanding = false;  // the last command was a motion (not a hold): the watchdog watches it
  std::array<double, 2> last_camera{};
  Clock::time_point last_publish{};
  DepthFrame frame;                     // conversion buffer
  std::vector<double> joint_positions;  // conversion buffer
  TwistStampedMessage twist_msg;
  JointStateMessage joint_msg;
  StringMessage status_msg;
  std::function<void(const std::string&)> on_status;
  mutable std::mutex mutex;  // guards stats
  PolicyNodeStats stats;
};

PolicyNode::PolicyNode(const NodeSettings& settings, const Scenario& scenario, const RobotModel& robot, Policy& policy)
    : impl_(std::make_unique<Impl>(settings, scenario, robot, policy)) {
  on_status = [](const std::string& text) { std::cerr << "apnav node policy: " << text << "\n"; };
}

PolicyNode::~PolicyNode() = default;

void PolicyNode::run(const std::atomic<bool>& stop, double duration_s) {
  impl_->on_status = on_status;
  impl_->run(stop, duration_s);
}

PolicyNodeStats PolicyNode::stats() const {
  std::lock_guard lock(impl_->mutex);
  PolicyNodeStats st = impl_->stats;
  st.odometry.lost = impl_->odom.lost();
  st.depth.lost = impl_->depth.lost();
  st.joints.lost = impl_->joints.lost();
  st.goal.lost = impl_->goal.lost();
  if (impl_->local_map) st.local_map.lost = impl_->local_map->lost();
  return st;
}

}  // namespace apnav::dds
