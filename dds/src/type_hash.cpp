#include "apnav/dds/type_hash.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <map>
#include <set>
#include <vector>

#include "apnav/error.hpp"

namespace apnav::dds {
namespace {

// type_description_interfaces/msg/FieldType.msg: a value type's id; +48 fixed array, +96 bounded
// sequence, +144 unbounded sequence.
enum FieldType : int {
  kNested = 1, kInt32 = 6, kUint32 = 7, kDouble = 11, kUint8 = 3, kString = 17, kBoundedString = 21,
  kArray = 48, kUnboundedSequence = 144,
};

struct Field {
  std::string name;
  int type_id;
  std::string nested;  ///< the nested type's name ("" for basic types)
  int capacity = 0;    ///< fixed arrays
  int string_capacity = 0;
};

// The ROS 2 messages apnav reads and writes, and those they contain, as their .msg files define them.
const std::map<std::string, std::vector<Field>>& descriptions() {
  static const std::map<std::string, std::vector<Field>> d = [] {
    const std::string time = "builtin_interfaces/msg/Time", header = "std_msgs/msg/Header";
    auto doubles = [](std::initializer_list<const char*> names) {
      std::vector<Field> f;
      for (const char* n : names) f.push_back({n, kDouble, ""});
      return f;
    };
    std::map<std::string, std::vector<Field>> m;
    m[time] = {{"sec", kInt32, ""}, {"nanosec", kUint32, ""}};
    m[header] = {{"stamp", kNested, time}, {"frame_id", kString, ""}};
    m["std_msgs/msg/String"] = {{"data", kString, ""}};
    m["std_msgs/msg/Float64"] = {{"data", kDouble, ""}};
    m["std_msgs/msg/MultiArrayDimension"] = {{"label", kString, ""}, {"size", kUint32, ""}, {"stride", kUint32, ""}};
    m["std_msgs/msg/MultiArrayLayout"] = {{"dim", kNested + kUnboundedSequence, "std_msgs/msg/MultiArrayDimension"},
                                          {"data_offset", kUint32, ""}};
    m["std_msgs/msg/UInt8MultiArray"] = {{"layout", kNested, "std_msgs/msg/MultiArrayLayout"},
                                         {"data", kUint8 + kUnboundedSequence, ""}};
    m["geometry_msgs/msg/Point"] = doubles({"x", "y", "z"});
    m["geometry_msgs/msg/Vector3"] = doubles({"x", "y", "z"});
    m["geometry_msgs/msg/Quaternion"] = doubles({"x", "y", "z", "w"});
    m["geometry_msgs/msg/Pose"] = {{"position", kNested, "geometry_msgs/msg/Point"},
                                   {"orientation", kNested, "geometry_msgs/msg/Quaternion"}};
    m["geometry_msgs/msg/PoseWithCovariance"] = {{"pose", kNested, "geometry_msgs/msg/Pose"},
                                                 {"covariance", kDouble + kArray, "", 36}};
    m["geometry_msgs/msg/PoseStamped"] = {{"header", kNested, header}, {"pose", kNested, "geometry_msgs/msg/Pose"}};
    m["geometry_msgs/msg/Twist"] = {{"linear", kNested, "geometry_msgs/msg/Vector3"},
                                    {"angular", kNested, "geometry_msgs/msg/Vector3"}};
    m["geometry_msgs/msg/TwistWithCovariance"] = {{"twist", kNested, "geometry_msgs/msg/Twist"},
                                                  {"covariance", kDouble + kArray, "", 36}};
    m["geometry_msgs/msg/TwistStamped"] = {{"header", kNested, header}, {"twist", kNested, "geometry_msgs/msg/Twist"}};
    m["nav_msgs/msg/Odometry"] = {{"header", kNested, header},
                                  {"child_frame_id", kString, ""},
                                  {"pose", kNested, "geometry_msgs/msg/PoseWithCovariance"},
                                  {"twist", kNested, "geometry_msgs/msg/TwistWithCovariance"}};
    m["sensor_msgs/msg/Image"] = {{"header", kNested, header},  {"height", kUint32, ""},      {"width", kUint32, ""},
                                  {"encoding", kString, ""},    {"is_bigendian", kUint8, ""}, {"step", kUint32, ""},
                                  {"data", kUint8 + kUnboundedSequence, ""}};
    m["sensor_msgs/msg/JointState"] = {{"header", kNested, header},
                                       {"name", kString + kUnboundedSequence, ""},
                                       {"position", kDouble + kUnboundedSequence, ""},
                                       {"velocity", kDouble + kUnboundedSequence, ""},
                                       {"effort", kDouble + kUnboundedSequence, ""}};
    // rmw_dds_common from Iron on (Humble's Gid is char[24] and Humble publishes no type hash).
    m["rmw_dds_common/msg/Gid"] = {{"data", kUint8 + kArray, "", 16}};
    m["rmw_dds_common/msg/NodeEntitiesInfo"] = {{"node_namespace", kBoundedString, "", 0, 256},
                                                {"node_name", kBoundedString, "", 0, 256},
                                                {"reader_gid_seq", kNested + kUnboundedSequence, "rmw_dds_common/msg/Gid"},
                                                {"writer_gid_seq", kNested + kUnboundedSequence, "rmw_dds_common/msg/Gid"}};
    m["rmw_dds_common/msg/ParticipantEntitiesInfo"] = {
        {"gid", kNested, "rmw_dds_common/msg/Gid"},
        {"node_entities_info_seq", kNested + kUnboundedSequence, "rmw_dds_common/msg/NodeEntitiesInfo"}};
    return m;
  }();
  return d;
}

const std::vector<Field>& fields_of(const std::string& ros_type) {
  const auto it = descriptions().find(ros_type);
  if (it == descriptions().end()) throw Error("type hash: apnav has no description of the ROS type '" + ros_type + "'");
  return it->second;
}

// One IndividualTypeDescription as Python's json.dumps(separators=(', ', ': ')) writes it (the
// names are plain ASCII identifiers: nothing to escape).
std::string individual_json(const std::string& name) {
  std::string out = fmt::format("{{\"type_name\": \"{}\", \"fields\": [", name);
  bool first = true;
  for (const Field& f : fields_of(name)) {
    out += fmt::format(
        "{}{{\"name\": \"{}\", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": \"{}\"}}}}",
        first ? "" : ", ", f.name, f.type_id, f.capacity, f.string_capacity, f.nested);
    first = false;
  }
  return out + "]}";
}

}  // namespace

std::string type_description_json(const std::string& ros_type) {
  // Every type reachable from the top one, sorted by name (std::set), as rosidl lists them.
  std::set<std::string> referenced;
  std::vector<std::string> queue;
  for (const Field& f : fields_of(ros_type))
    if (!f.nested.empty()) queue.push_back(f.nested);
  while (!queue.empty()) {
    const std::string t = queue.back();
    queue.pop_back();
    if (!referenced.insert(t).second) continue;
    for (const Field& f : fields_of(t))
      if (!f.nested.empty()) queue.push_back(f.nested);
  }
  std::string out = "{\"type_description\": " + individual_json(ros_type) + ", \"referenced_type_descriptions\": [";
  bool first = true;
  for (const auto& t : referenced) {
    out += (first ? "" : ", ") + individual_json(t);
    first = false;
  }
  return out + "]}";
}

std::string type_hash(const std::string& ros_type) {
  const std::string json = type_description_json(ros_type);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(json.data(), json.size(), digest, &size, EVP_sha256(), nullptr) != 1 || size != 32)
    throw Error("type hash: SHA-256 failed (OpenSSL)");
  std::string hex = "RIHS01_";
  for (unsigned int i = 0; i < size; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

std::string type_hash_user_data(const std::string& dds_type) {
  // "pkg::msg::dds_::Name_" -> "pkg/msg/Name"
  const std::string infix = "::msg::dds_::";
  const auto at = dds_type.find(infix);
  if (at == std::string::npos || dds_type.empty() || dds_type.back() != '_') return {};
  const std::string ros_type =
      dds_type.substr(0, at) + "/msg/" + dds_type.substr(at + infix.size(), dds_type.size() - at - infix.size() - 1);
  if (!descriptions().count(ros_type)) return {};
  return "typehash=" + type_hash(ros_type) + ";";
}

}  // namespace apnav::dds
