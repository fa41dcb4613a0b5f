#include "apnav/dds/dds.hpp"

#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "apnav/data_path.hpp"
#include "apnav/dds/type_hash.hpp"
#include "apnav/error.hpp"

namespace apnav::dds {

dds_entity_t check(dds_entity_t rc, const std::string& what) {
  if (rc < 0) throw Error("DDS: " + what + ": " + dds_strretcode(rc));
  return rc;
}

std::string dds_topic_name(std::string_view t) {
  const std::string shown(t);
  if (t.empty()) throw Error("DDS topic '': a ROS 2 topic name must not be empty");
  if (t.front() == '/') t.remove_prefix(1);
  if (t.empty() || t.back() == '/') throw Error("DDS topic '" + shown + "': must not end with '/'");
  bool token_start = true;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '/') {
      if (token_start) throw Error("DDS topic '" + shown + "': empty name between '/'");
      token_start = true;
      continue;
    }
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
      throw Error("DDS topic '" + shown + "': '" + std::string(1, c) + "' is not allowed in ROS 2 names ([A-Za-z0-9_/])");
    if (token_start && std::isdigit(static_cast<unsigned char>(c)))
      throw Error("DDS topic '" + shown + "': a name must not start with a digit");
    token_start = false;
  }
  return "rt/" + std::string(t);
}

std::string Domain::default_config_file() {
  if (const auto file = find_data_file("cyclonedds-loopback.xml")) return file->string();
  throw Error("DDS: apnav's default configuration cyclonedds-loopback.xml is in none of its data directories (" +
              data_search_path_text() + "); set APNAV_DATA_PATH or pass --dds-config");
}

namespace {

/// The configuration's XML text and where it came from (for messages).
struct ConfigText {
  std::string xml, source;
};

ConfigText read_config(const std::string& config) {
  if (!config.empty() && config.front() == '<') return {config, "the DDS configuration"};
  const std::string file = config.empty() ? Domain::default_config_file() : config;
  std::ifstream in(file);
  if (!in) throw Error(file + ": DDS configuration file not found");
  std::stringstream ss;
  ss << in.rdbuf();
  return {ss.str(), file};
}

// Local ids of instances of their own: above ROS 2's domain range, so no application domain of
// the process is taken; the wire id is the ExternalDomainId.
constexpr int kFirstOwnInstanceId = 233;
constexpr int kOwnInstanceIds = 1024;

// Cyclone 0.10 frees a deleted participant's socket under its receive thread in this mode (docs/DDS.md).
void warn_about_many_sockets(const std::string& xml, const std::string& source) {
  static std::atomic<bool> warned{false};
  static const std::regex many(R"(<\s*ManySocketsMode\s*>\s*many\s*<)", std::regex::icase);
  if (std::regex_search(xml, many) && !warned.exchange(true))
    std::cerr << "apnav: warning: " << source << ": Compatibility/ManySocketsMode many can crash Cyclone DDS 0.10 when a "
              << "participant is deleted while data arrives for it; apnav isolates its depth reader without it (docs/DDS.md)\n";
}

}  // namespace

Domain::Domain(int domain_id, const std::string& config, Instance instance) : domain_id_(domain_id) {
  if (domain_id < 0 || domain_id > 232) throw Error("DDS domain id " + std::to_string(domain_id) + ": expected 0..232 (ROS_DOMAIN_ID range)");
  const auto [xml, source] = read_config(config);
  warn_about_many_sockets(xml, source);
  dds_domainid_t local_id = static_cast<dds_domainid_t>(domain_id);
  if (instance == Instance::shared) {
    domain_ = dds_create_domain(local_id, xml.c_str());
    // An existing domain of this process (another Domain object) is shared; any other failure is an error.
    if (domain_ < 0 && domain_ != DDS_RETCODE_PRECONDITION_NOT_MET)
      throw Error("DDS: cannot create domain " + std::to_string(domain_id) + " with the given configuration: " + dds_strretcode(domain_));
    if (domain_ < 0) domain_ = 0;
  } else {
    // The configuration's own sources come first; the override is appended (a later source wins).
    const std::string own = xml + ",<Discovery><ExternalDomainId>" + std::to_string(domain_id) + "</ExternalDomainId></Discovery>";
    domain_ = DDS_RETCODE_PRECONDITION_NOT_MET;
    for (int id = kFirstOwnInstanceId; id < kFirstOwnInstanceId + kOwnInstanceIds && domain_ == DDS_RETCODE_PRECONDITION_NOT_MET; ++id) {
      local_id = static_cast<dds_domainid_t>(id);
      domain_ = dds_create_domain(local_id, own.c_str());  // PRECONDITION_NOT_MET: that id is taken
    }
    if (domain_ < 0)
      throw Error("DDS: cannot create an instance of its own for domain " + std::to_string(domain_id) +
                  " with the given configuration: " + dds_strretcode(domain_));
  }
  // rmw_cyclonedds' participant user data: the graph groups participants by their enclave.
  dds_qos_t* qos = dds_create_qos();
  static constexpr char kUserData[] = "enclave=/;";
  dds_qset_userdata(qos, kUserData, sizeof kUserData - 1);
  participant_ = dds_create_participant(local_id, qos, nullptr);
  dds_delete_qos(qos);
  if (participant_ < 0 && domain_ > 0) dds_delete(domain_);
  check(participant_, "participant");
}

Domain::~Domain() {
  dds_delete(participant_);
  if (domain_ > 0) dds_delete(domain_);
}

dds_entity_t make_topic(const Domain& d, const dds_topic_descriptor_t* desc, const std::string& ros_topic) {
  return check(dds_create_topic(d.participant(), desc, dds_topic_name(ros_topic).c_str(), nullptr, nullptr), "topic " + ros_topic);
}

dds_qos_t* make_qos(const QosSettings& q, const dds_topic_descriptor_t* type) {
  if (q.depth < 1) throw Error("DDS QoS: history depth must be >= 1, got " + std::to_string(q.depth));
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  // As rmw_cyclonedds: a writer going away does not dispose its instances (writers only; readers ignore it).
  dds_qset_writer_data_lifecycle(qos, false);
  if (type != nullptr) {
    const std::string user_data = type_hash_user_data(type->m_typename);
    if (!user_data.empty()) dds_qset_userdata(qos, user_data.data(), user_data.size());
  }
  return qos;
}

}  // namespace apnav::dds
