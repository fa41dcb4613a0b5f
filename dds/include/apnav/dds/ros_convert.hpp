// apnav's typed data <-> ROS 2 messages, with the ROS conventions: REP-103 (units, FLU body and
// optical frames), REP-105 (odometry: pose in "odom", twist in the child frame "base_link"),
// REP-118 (depth: 32FC1 metres with NaN = no measurement, +Inf = beyond range; or 16UC1 millimetres
// with 0 = no measurement). Incoming messages are validated: a malformed one gives an error string
// and leaves the output alone, so a node can count and drop it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "apnav/dds/dds.hpp"
#include "apnav/sim/perception.hpp"
#include "apnav/sim/types.hpp"

namespace apnav::dds {

/// A time stamp from seconds (sim or wall time).
builtin_interfaces_msg_dds__Time_ to_time(double seconds);
double from_time(const builtin_interfaces_msg_dds__Time_& t);

enum class DepthEncoding { k32FC1, k16UC1 };

/// An Image message that owns its strings and pixel buffer (the C struct points into them).
struct ImageMessage {
  std::string frame_id, encoding;
  std::vector<std::uint8_t> data;
  sensor_msgs_msg_dds__Image_ msg{};
};
void to_image(const DepthFrame& frame, double stamp, const std::string& frame_id, DepthEncoding encoding, ImageMessage& out);
/// Fills out.metres (width x height) from a depth image; checks encoding, sizes, step and
/// endianness, and that the image is `width` x `height` when those are > 0.
std::string from_image(const sensor_msgs_msg_dds__Image_& msg, int width, int height, DepthFrame& out);

struct OdometryMessage {
  std::string frame_id, child_frame_id;
  nav_msgs_msg_dds__Odometry_ msg{};
};
/// Pose of base_link in `frame_id` (the world), twist in base_link (REP-105).
void to_odometry(const VehicleState& state, double stamp, const std::string& frame_id, const std::string& child_frame_id,
                 OdometryMessage& out);
/// The vehicle state an odometry message describes (world-frame velocity as VehicleState keeps it).
/// Refuses non-finite values and quaternions far from unit norm.
std::string from_odometry(const nav_msgs_msg_dds__Odometry_& msg, VehicleState& out);

struct JointStateMessage {
  std::string frame_id;
  std::vector<std::string> names;
  std::vector<char*> name_ptrs;
  std::vector<double> position;
  sensor_msgs_msg_dds__JointState_ msg{};
};
void to_joint_state(const std::vector<std::string>& names, const std::vector<double>& position, double stamp,
                    JointStateMessage& out);
/// The positions of the joints `names` (in that order), looked up by name in the message.
std::string from_joint_state(const sensor_msgs_msg_dds__JointState_& msg, const std::vector<std::string>& names,
                             std::vector<double>& position);

struct TwistStampedMessage {
  std::string frame_id;
  geometry_msgs_msg_dds__TwistStamped_ msg{};
};
/// A velocity setpoint: linear velocity in the vehicle frame, yaw rate about z (frame_id names it).
void to_twist(const Vec3& linear, double yaw_rate, double stamp, const std::string& frame_id, TwistStampedMessage& out);
std::string from_twist(const geometry_msgs_msg_dds__TwistStamped_& msg, Vec3& linear, double& yaw_rate);

struct PoseStampedMessage {
  std::string frame_id;
  geometry_msgs_msg_dds__PoseStamped_ msg{};
};
void to_pose_stamped(const Vec3& position, const Quat& orientation, double stamp, const std::string& frame_id,
                     PoseStampedMessage& out);
/// The position of a pose (a goal); refuses non-finite values.
std::string from_pose_stamped(const geometry_msgs_msg_dds__PoseStamped_& msg, Vec3& position);

/// Cell codes of an external local map on the wire.
enum class GridEncoding {
  kApnav,      ///< 0 unknown, 1 free, 2 occupied (apnav's LocalGrid)
  kReference,  ///< 0 unknown, 1 occupied, 2 free (the authors' occupancy node)
};
/// A 21^3 ego-centric grid, C order (x, y, z), from a UInt8MultiArray; refuses other sizes and codes.
std::string from_local_map(const std_msgs_msg_dds__UInt8MultiArray_& msg, GridEncoding encoding, LocalGrid& out);

struct StringMessage {
  std::string text;
  std_msgs_msg_dds__String_ msg{};
};
void to_string_message(const std::string& text, StringMessage& out);

/// Nearest-neighbour resampling of a depth image to `width` x `height` (the reference's
/// "nearest-exact" resize for a camera whose resolution differs from the trained one).
void resize_nearest(const std::vector<float>& in, int in_width, int in_height, int width, int height,
                    std::vector<float>& out);

}  // namespace apnav::dds
