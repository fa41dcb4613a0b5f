// ROS 2 type hashes (REP-2011, RIHS01): the SHA-256 of a type's description, which rmw_cyclonedds
// (Iron and later) puts on every endpoint as the user data "typehash=RIHS01_<hex>;". apnav carries
// the descriptions of the ROS 2 types it uses (their .msg fields, ROS names) and hashes them as
// rosidl_generator_type_description does: its JSON of the type and every type it references
// (sorted by name), default values left out, Python's separators ", " and ": ".
#pragma once

#include <string>

namespace apnav::dds {

/// The JSON rosidl hashes for a ROS type ("sensor_msgs/msg/Image"). Throws apnav::Error for a type
/// apnav does not describe.
std::string type_description_json(const std::string& ros_type);

/// "RIHS01_<64 hex digits>" of a ROS type. Throws apnav::Error for a type apnav does not describe.
std::string type_hash(const std::string& ros_type);

/// The endpoint user data rmw gives a topic of DDS type `dds_type` ("sensor_msgs::msg::dds_::Image_"):
/// "typehash=RIHS01_...;"; empty for a type apnav does not describe (rmw then reads a zero hash).
std::string type_hash_user_data(const std::string& dds_type);

}  // namespace apnav::dds
