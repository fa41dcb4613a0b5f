#include "apnav/dds/discovery.hpp"
#include "apnav/dds/type_hash.hpp"

#include <cstring>

#include "apnav/error.hpp"
#include "rmw_dds_common.h"

namespace apnav::dds {
namespace {

constexpr const char* kTopic = "ros_discovery_info";  // no "rt/": rmw avoids the ROS conventions here
constexpr const char* kTypeName = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";

// idlc's descriptor under rmw's type name, its XTypes type information left out: rmw_cyclonedds
// sends none for this topic, and a peer matches it by name.
dds_topic_descriptor_t renamed(const dds_topic_descriptor_t& d) {
  return {d.m_size,
          d.m_align,
          d.m_flagset & ~static_cast<std::uint32_t>(DDS_TOPIC_XTYPES_METADATA),
          d.m_nkeys,
          kTypeName,
          d.m_keys,
          d.m_nops,
          d.m_ops,
          d.m_meta,
          {nullptr, 0},
          {nullptr, 0},
          d.restrict_data_representation};
}

// Fills one layout's sample (Humble's and Iron's C structs differ only in the Gid's size).
template <class Info, class Node, class Gid>
void publish_as(dds_entity_t writer, dds_entity_t participant, const std::string& name, const std::string& ns,
                const std::vector<dds_entity_t>& readers, const std::vector<dds_entity_t>& writers) {
  auto gid = [](dds_entity_t e) {
    Gid g{};
    const auto bytes = entity_gid(e, sizeof g.data_);
    std::memcpy(g.data_, bytes.data(), sizeof g.data_);
    return g;
  };
  std::vector<Gid> rg, wg;
  for (dds_entity_t r : readers) rg.push_back(gid(r));
  for (dds_entity_t w : writers) wg.push_back(gid(w));
  Node node{};
  auto put = [](char* to, std::size_t cap, const std::string& from, const char* what) {
    if (from.size() >= cap) throw Error(std::string("ROS 2 graph: the node ") + what + " '" + from + "' is longer than 256 characters");
    std::memcpy(to, from.c_str(), from.size() + 1);
  };
  put(node.node_namespace_, sizeof node.node_namespace_, ns, "namespace");
  put(node.node_name_, sizeof node.node_name_, name, "name");
  node.reader_gid_seq_._length = node.reader_gid_seq_._maximum = static_cast<std::uint32_t>(rg.size());
  node.reader_gid_seq_._buffer = rg.data();
  node.writer_gid_seq_._length = node.writer_gid_seq_._maximum = static_cast<std::uint32_t>(wg.size());
  node.writer_gid_seq_._buffer = wg.data();
  Info info{};
  info.gid_ = gid(participant);
  info.node_entities_info_seq_._length = info.node_entities_info_seq_._maximum = 1;
  info.node_entities_info_seq_._buffer = &node;
  check(dds_write(writer, &info), "write on ros_discovery_info");
}

}  // namespace

GraphLayout graph_layout(const std::string& d) {
  if (d == "humble") return GraphLayout::kHumble;
  if (d == "iron" || d == "jazzy" || d == "kilted" || d == "rolling") return GraphLayout::kIron;
  throw Error("ros_distro '" + d + "': expected humble, iron, jazzy, kilted or rolling");
}

std::vector<std::uint8_t> entity_gid(dds_entity_t entity, std::size_t size) {
  dds_guid_t guid{};
  check(dds_get_guid(entity, &guid), "the GUID of an entity");
  std::vector<std::uint8_t> out(std::max<std::size_t>(size, sizeof guid.v), 0);
  std::memcpy(out.data(), guid.v, sizeof guid.v);
  out.resize(size);
  return out;
}

const dds_topic_descriptor_t* GraphAnnouncer::descriptor(GraphLayout layout) {
  static const dds_topic_descriptor_t humble = renamed(apnav_rmw_humble_ParticipantEntitiesInfo__desc);
  static const dds_topic_descriptor_t iron = renamed(apnav_rmw_iron_ParticipantEntitiesInfo__desc);
  return layout == GraphLayout::kHumble ? &humble : &iron;
}

dds_qos_t* graph_qos(bool reader) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_INFINITY);
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, reader ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_writer_data_lifecycle(q, false);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

GraphAnnouncer::GraphAnnouncer(const Domain& d, GraphLayout layout, std::string node_name, std::string node_namespace)
    : domain_(d), layout_(layout), name_(std::move(node_name)), namespace_(std::move(node_namespace)) {
  if (name_.empty()) throw Error("ROS 2 graph: a node name must not be empty");
  if (namespace_.empty()) namespace_ = "/";
  const dds_entity_t topic = check(dds_create_topic(d.participant(), descriptor(layout), kTopic, nullptr, nullptr),
                                   "topic ros_discovery_info");
  dds_qos_t* q = graph_qos(false);
  if (layout == GraphLayout::kIron) {  // Iron's rmw puts the type hash on this writer too; Humble's has none
    const std::string user_data = "typehash=" + type_hash("rmw_dds_common/msg/ParticipantEntitiesInfo") + ";";
    dds_qset_userdata(q, user_data.data(), user_data.size());
  }
  writer_ = dds_create_writer(d.participant(), topic, q, nullptr);
  dds_delete_qos(q);
  check(writer_, "writer on ros_discovery_info");
}

GraphAnnouncer::~GraphAnnouncer() { dds_delete(writer_); }

void GraphAnnouncer::publish() {
  if (layout_ == GraphLayout::kHumble)
    publish_as<apnav_rmw_humble_ParticipantEntitiesInfo_, apnav_rmw_humble_NodeEntitiesInfo_, apnav_rmw_humble_Gid_>(
        writer_, domain_.participant(), name_, namespace_, readers_, writers_);
  else
    publish_as<apnav_rmw_iron_ParticipantEntitiesInfo_, apnav_rmw_iron_NodeEntitiesInfo_, apnav_rmw_iron_Gid_>(
        writer_, domain_.participant(), name_, namespace_, readers_, writers_);
}

std::unique_ptr<GraphAnnouncer> announce_node(const Domain& d, const std::string& ros_distro, const std::string& node_name,
                                              const std::string& node_namespace, const std::vector<dds_entity_t>& readers,
                                              const std::vector<dds_entity_t>& writers) {
  if (ros_distro == "none") return nullptr;
  auto g = std::make_unique<GraphAnnouncer>(d, graph_layout(ros_distro), node_name, node_namespace);
  for (dds_entity_t r : readers) g->add_reader(r);
  for (dds_entity_t w : writers) g->add_writer(w);
  g->publish();
  return g;
}

}  // namespace apnav::dds
