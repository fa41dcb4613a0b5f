// The ROS 2 graph's view of an apnav node: rmw_cyclonedds announces each node on the topic
// "ros_discovery_info" (rmw_dds_common/msg/ParticipantEntitiesInfo: the participant's GID, and per
// node its name, namespace and the GIDs of its readers and writers); `ros2 node list` and
// `ros2 topic info -v` read nothing else to name nodes. docs/DDS.md, "The ROS 2 graph".
#pragma once

#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "apnav/dds/dds.hpp"

namespace apnav::dds {

/// The layout of ros_discovery_info a distribution reads: its Gid is 24 bytes on Humble, 16 from
/// Iron on (Iron, Jazzy, Kilted, Rolling). A peer of the other layout matches by name and misreads.
enum class GraphLayout { kHumble, kIron };

/// "humble" -> kHumble; "iron", "jazzy", "kilted", "rolling" -> kIron. Throws apnav::Error otherwise.
GraphLayout graph_layout(const std::string& ros_distro);

/// A DDS entity's GID as rmw_cyclonedds forms it: its 16-byte GUID (dds_get_guid, network order),
/// zero-padded to `size` bytes (24 on Humble, 16 after).
std::vector<std::uint8_t> entity_gid(dds_entity_t entity, std::size_t size);

/// Announces one node of a participant to the ROS 2 graph, with rmw_cyclonedds' QoS for it
/// (reliable, transient local, keep-last 1, no auto-dispose, XCDR1, no type information). Each
/// publish() sends the whole current state, as rmw does on every endpoint created or removed.
class GraphAnnouncer {
 public:
  GraphAnnouncer(const Domain& d, GraphLayout layout, std::string node_name, std::string node_namespace);
  ~GraphAnnouncer();
  GraphAnnouncer(const GraphAnnouncer&) = delete;
  GraphAnnouncer& operator=(const GraphAnnouncer&) = delete;

  void add_reader(dds_entity_t reader) { readers_.push_back(reader); }
  void add_writer(dds_entity_t writer) { writers_.push_back(writer); }
  void publish();

  /// The discovery topic's descriptor for `layout`, under rmw's type name and without type information.
  static const dds_topic_descriptor_t* descriptor(GraphLayout layout);

 private:
  const Domain& domain_;
  GraphLayout layout_;
  std::string name_, namespace_;
  std::vector<dds_entity_t> readers_, writers_;
  dds_entity_t writer_ = 0;
};

/// A node announced with these readers and writers (published once), or none for ros_distro "none".
std::unique_ptr<GraphAnnouncer> announce_node(const Domain& d, const std::string& ros_distro, const std::string& node_name,
                                              const std::string& node_namespace, const std::vector<dds_entity_t>& readers,
                                              const std::vector<dds_entity_t>& writers);

/// The QoS rmw_cyclonedds gives the discovery topic's endpoints (the reader: keep-all).
dds_qos_t* graph_qos(bool reader);

}  // namespace apnav::dds
