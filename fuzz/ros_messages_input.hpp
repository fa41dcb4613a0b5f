// ROS 2 messages as apnav's nodes receive them (dds/src/ros_convert.cpp's from_* functions): the
// first byte picks the message, the rest fills its fields. What a DDS reader guarantees holds here
// too (a sequence's length is its buffer's); everything else is the sender's to get wrong.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>

#include <string>
#include <string_view>
#include <vector>

#include "apnav/dds/ros_convert.hpp"

namespace apnav::fuzz {

inline void ros_messages_input(std::string_view in) {
  FuzzedDataProvider p(reinterpret_cast<const std::uint8_t*>(in.data()), in.size());
  namespace D = apnav::dds;
  auto stamp = [&] {
    builtin_interfaces_msg_dds__Time_ t{};
    t.sec_ = p.ConsumeIntegral<std::int32_t>();
    t.nanosec_ = p.ConsumeIntegral<std::uint32_t>();
    return t;
  };
  const int kind = p.ConsumeIntegralInRange(0, 5);
  std::string s1 = p.ConsumeRandomLengthString(64), s2 = p.ConsumeRandomLengthString(64);
  switch (kind) {
    case 0: {
      sensor_msgs_msg_dds__Image_ m{};
      m.header_.stamp_ = stamp();
      m.header_.frame_id_ = s1.data();
      m.height_ = p.ConsumeIntegralInRange<std::uint32_t>(0, 70000);
      m.width_ = p.ConsumeIntegralInRange<std::uint32_t>(0, 70000);
      static const char* enc[] = {"32FC1", "16UC1", "mono16", "rgb8", ""};
      m.encoding_ = const_cast<char*>(enc[p.ConsumeIntegralInRange(0, 4)]);
      m.is_bigendian_ = p.ConsumeIntegral<std::uint8_t>() % 3;
      m.step_ = p.ConsumeIntegral<std::uint32_t>();
      std::vector<std::uint8_t> data = p.ConsumeRemainingBytes<std::uint8_t>();
      m.data_._buffer = data.data();
      m.data_._length = m.data_._maximum = static_cast<std::uint32_t>(data.size());
      apnav::DepthFrame f;
      (void)D::from_image(m, p.ConsumeBool() ? 0 : 120, 0, f);
      break;
    }
    case 1: {
      nav_msgs_msg_dds__Odometry_ m{};
      m.header_.stamp_ = stamp();
      m.header_.frame_id_ = s1.data();
      m.child_frame_id_ = s2.data();
      double* fields[] = {&m.pose_.pose_.position_.x_, &m.pose_.pose_.position_.y_, &m.pose_.pose_.position_.z_,
                          &m.pose_.pose_.orientation_.x_, &m.pose_.pose_.orientation_.y_, &m.pose_.pose_.orientation_.z_,
                          &m.pose_.pose_.orientation_.w_, &m.twist_.twist_.linear_.x_, &m.twist_.twist_.linear_.y_,
                          &m.twist_.twist_.linear_.z_, &m.twist_.twist_.angular_.x_, &m.twist_.twist_.angular_.y_,
                          &m.twist_.twist_.angular_.z_};
      for (double* f : fields) *f = p.ConsumeFloatingPoint<double>();
      apnav::VehicleState v;
      (void)D::from_odometry(m, v);
      break;
    }
    case 2: {
      sensor_msgs_msg_dds__JointState_ m{};
      m.header_.stamp_ = stamp();
      std::vector<std::string> names;
      std::vector<char*> name_ptrs;
      for (int i = p.ConsumeIntegralInRange(0, 6); i > 0; --i)
        names.push_back(p.ConsumeBool() ? (p.ConsumeBool() ? "camera_pitch_joint" : "camera_yaw_joint") : p.ConsumeRandomLengthString(24));
      for (auto& n : names) name_ptrs.push_back(n.data());
      std::vector<double> pos;
      for (int i = p.ConsumeIntegralInRange(0, 6); i > 0; --i) pos.push_back(p.ConsumeFloatingPoint<double>());
      m.name_._buffer = name_ptrs.data();
      m.name_._length = m.name_._maximum = static_cast<std::uint32_t>(name_ptrs.size());
      m.position_._buffer = pos.data();
      m.position_._length = m.position_._maximum = static_cast<std::uint32_t>(pos.size());
      std::vector<double> out;
      (void)D::from_joint_state(m, {"camera_pitch_joint", "camera_yaw_joint"}, out);
      break;
    }
    case 3: {
      geometry_msgs_msg_dds__TwistStamped_ m{};
      m.header_.stamp_ = stamp();
      m.twist_.linear_ = {p.ConsumeFloatingPoint<double>(), p.ConsumeFloatingPoint<double>(), p.ConsumeFloatingPoint<double>()};
      m.twist_.angular_.z_ = p.ConsumeFloatingPoint<double>();
      apnav::Vec3 v;
      double yaw_rate = 0;
      (void)D::from_twist(m, v, yaw_rate);
      break;
    }
    case 4: {
      geometry_msgs_msg_dds__PoseStamped_ m{};
      m.header_.stamp_ = stamp();
      m.pose_.position_ = {p.ConsumeFloatingPoint<double>(), p.ConsumeFloatingPoint<double>(), p.ConsumeFloatingPoint<double>()};
      apnav::Vec3 v;
      (void)D::from_pose_stamped(m, v);
      break;
    }
    default: {
      std_msgs_msg_dds__UInt8MultiArray_ m{};
      std::vector<std::uint8_t> data = p.ConsumeRemainingBytes<std::uint8_t>();
      m.data_._buffer = data.data();
      m.data_._length = m.data_._maximum = static_cast<std::uint32_t>(data.size());
      apnav::LocalGrid g;
      (void)D::from_local_map(m, (data.size() % 2) ? D::GridEncoding::kApnav : D::GridEncoding::kReference, g);
      break;
    }
  }
}

}  // namespace apnav::fuzz
