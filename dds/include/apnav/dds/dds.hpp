// A small typed layer over Cyclone DDS's C API for ROS 2 messages: a domain with apnav's
// configuration, and typed writers and readers on ROS 2 topic names ("/odom" travels as "rt/odom",
// as rmw_cyclonedds names it). The message structs are the C types idlc generates from dds/idl/
// (sensor_msgs_msg_dds__Image_ for sensor_msgs/msg/Image ...), so a ROS 2 graph on rmw_cyclonedds
// sees the same type names and wire layout.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "apnav/config/archive.hpp"
#include "builtin_interfaces.h"
#include "geometry_msgs.h"
#include "nav_msgs.h"
#include "sensor_msgs.h"
#include "std_msgs.h"

namespace apnav::dds {

/// The idlc descriptor of each message type apnav speaks.
template <class T>
struct MessageType;
#define APNAV_DDS_MESSAGE(T, ros_name)                                        \
  template <>                                                                 \
  struct MessageType<T> {                                                     \
    static const dds_topic_descriptor_t* descriptor() { return &T##_desc; }   \
    static constexpr const char* kRosName = ros_name;                         \
  };
APNAV_DDS_MESSAGE(builtin_interfaces_msg_dds__Time_, "builtin_interfaces/msg/Time")
APNAV_DDS_MESSAGE(std_msgs_msg_dds__Header_, "std_msgs/msg/Header")
APNAV_DDS_MESSAGE(std_msgs_msg_dds__String_, "std_msgs/msg/String")
APNAV_DDS_MESSAGE(std_msgs_msg_dds__Float64_, "std_msgs/msg/Float64")
APNAV_DDS_MESSAGE(std_msgs_msg_dds__UInt8MultiArray_, "std_msgs/msg/UInt8MultiArray")
APNAV_DDS_MESSAGE(geometry_msgs_msg_dds__PoseStamped_, "geometry_msgs/msg/PoseStamped")
APNAV_DDS_MESSAGE(geometry_msgs_msg_dds__TwistStamped_, "geometry_msgs/msg/TwistStamped")
APNAV_DDS_MESSAGE(sensor_msgs_msg_dds__Image_, "sensor_msgs/msg/Image")
APNAV_DDS_MESSAGE(sensor_msgs_msg_dds__JointState_, "sensor_msgs/msg/JointState")
APNAV_DDS_MESSAGE(nav_msgs_msg_dds__Odometry_, "nav_msgs/msg/Odometry")
#undef APNAV_DDS_MESSAGE

/// QoS of one topic (the ROS 2 profiles: sensor data = best effort, depth 1..5; commands = reliable).
struct QosSettings {
  bool reliable = true;
  int depth = 1;                 ///< keep-last history depth
  bool transient_local = false;  ///< late joiners get the last sample (ROS 2 "transient local")
  template <class A>
  void describe(A& a) {
    a("reliable", reliable, "reliable (true) or best effort (false); a reliable reader does not match a best-effort writer");
    a("depth", depth, "keep-last history depth", config::between(1, 1000));
    a("transient_local", transient_local, "late joiners get the last sample; such a reader needs a transient-local writer");
  }
};

/// The DDS topic name of a ROS 2 topic: "/a/b" -> "rt/a/b". Throws apnav::Error on names ROS 2
/// would refuse (empty, "//", characters outside [A-Za-z0-9_/], a token starting with a digit).
std::string dds_topic_name(std::string_view ros_topic);

/// One domain participant. `config` is Cyclone XML text, a file path, or empty for apnav's default
/// (traffic on the loopback interface only, dds/cyclonedds-loopback.xml).
class Domain {
 public:
  /// Where the participant lives in this process. `shared`: in the process's Cyclone instance of
  /// the domain (its sockets and receive threads serve every participant of the process). `own`: in
  /// an instance of its own (Cyclone's ExternalDomainId: a private local id, the same domain on the
  /// wire), so its traffic has its own sockets and receive threads: a flood of it cannot queue
  /// ahead of the others' (the policy node's depth reader, issue 25).
  enum class Instance { shared, own };
  explicit Domain(int domain_id = 0, const std::string& config = "", Instance instance = Instance::shared);
  ~Domain();
  Domain(const Domain&) = delete;
  Domain& operator=(const Domain&) = delete;
  [[nodiscard]] dds_entity_t participant() const { return participant_; }
  [[nodiscard]] int domain_id() const { return domain_id_; }  ///< the domain on the wire
  /// The default configuration file (installed beside apnav's data).
  static std::string default_config_file();

 private:
  int domain_id_;
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
};

/// Throws apnav::Error naming `what` when `rc` is a DDS error code.
dds_entity_t check(dds_entity_t rc, const std::string& what);

dds_entity_t make_topic(const Domain& d, const dds_topic_descriptor_t* desc, const std::string& ros_topic);
/// The QoS of `q` for an endpoint of type `type`: with rmw's type-hash user data (Iron and later)
/// when apnav describes the type.
dds_qos_t* make_qos(const QosSettings& q, const dds_topic_descriptor_t* type = nullptr);

template <class T>
class Writer {
 public:
  Writer(const Domain& d, const std::string& ros_topic, const QosSettings& q = {}) : topic_name_(ros_topic) {
    const dds_entity_t topic = make_topic(d, MessageType<T>::descriptor(), ros_topic);
    dds_qos_t* qos = make_qos(q, MessageType<T>::descriptor());
    writer_ = dds_create_writer(d.participant(), topic, qos, nullptr);
    dds_delete_qos(qos);
    check(writer_, "writer on " + ros_topic);
  }
  ~Writer() { dds_delete(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  void write(const T& sample) { check(dds_write(writer_, &sample), "write on " + topic_name_); }
  /// The DDS entity (for its GUID in the ROS 2 graph).
  [[nodiscard]] dds_entity_t entity() const { return writer_; }
  /// Readers currently matched (discovery is asynchronous).
  [[nodiscard]] int matched() const {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_, &st);
    return static_cast<int>(st.current_count);
  }

 private:
  std::string topic_name_;
  dds_entity_t writer_ = 0;
};

template <class T>
class Reader {
 public:
  Reader(const Domain& d, const std::string& ros_topic, const QosSettings& q = {}) : topic_name_(ros_topic) {
    const dds_entity_t topic = make_topic(d, MessageType<T>::descriptor(), ros_topic);
    dds_qos_t* qos = make_qos(q, MessageType<T>::descriptor());
    // A listener stamps each arrival on Cyclone's receive thread, so that a node that takes its
    // inputs later (at its next tick) still knows how old they are.
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, &Reader::on_data_available);
    reader_ = dds_create_reader(d.participant(), topic, qos, listener);
    dds_delete_listener(listener);
    dds_delete_qos(qos);
    check(reader_, "reader on " + ros_topic);
    waitset_ = check(dds_create_waitset(d.participant()), "waitset");
    condition_ = check(dds_create_readcondition(reader_, DDS_ANY_STATE), "read condition");
    check(dds_waitset_attach(waitset_, condition_, 0), "waitset attach");
  }
  ~Reader() {
    dds_delete(waitset_);
    dds_delete(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes every available sample (loaned, no copy) and calls fn(sample) for each valid one; returns
  /// how many it handed over.
  int take_all(const std::function<void(const T&)>& fn) {
    constexpr int kBatch = 16;
    int handed = 0;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const int n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i)
        if (infos[i].valid_data) {
          fn(*static_cast<const T*>(samples[i]));
          ++handed;
        }
      dds_return_loan(reader_, samples, n);
      if (n < kBatch) break;
    }
    return handed;
  }
  /// Blocks until data is available or `timeout_s` passes; true when data is there.
  bool wait(double timeout_s) {
    return dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(timeout_s * 1e9)) > 0;
  }
  /// The DDS entity (for its GUID in the ROS 2 graph).
  [[nodiscard]] dds_entity_t entity() const { return reader_; }
  /// The read condition (for a WaitSet over several readers).
  [[nodiscard]] dds_entity_t condition() const { return condition_; }
  [[nodiscard]] int matched() const {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(reader_, &st);
    return static_cast<int>(st.current_count);
  }
  /// Samples DDS knows it lost before they reached this reader (its cumulative sample-lost count).
  [[nodiscard]] std::uint64_t lost() const {
    dds_sample_lost_status_t st{};
    dds_get_sample_lost_status(reader_, &st);
    return st.total_count;
  }
  /// When the last sample arrived (steady clock); the epoch before the first.
  [[nodiscard]] std::chrono::steady_clock::time_point last_arrival() const {
    return std::chrono::steady_clock::time_point(std::chrono::steady_clock::duration(arrival_.load(std::memory_order_acquire)));
  }

 private:
  static void on_data_available(dds_entity_t /*reader*/, void* self) {
    static_cast<Reader*>(self)->arrival_.store(std::chrono::steady_clock::now().time_since_epoch().count(),
                                               std::memory_order_release);
  }
  std::string topic_name_;
  dds_entity_t reader_ = 0, waitset_ = 0, condition_ = 0;
  std::atomic<std::chrono::steady_clock::rep> arrival_{0};
};

/// Waits on several readers at once (a node's inputs).
class WaitSet {
 public:
  // On the library, not a participant: it may wait on readers of several participants (the domain
  // it is given keeps the library initialised).
  explicit WaitSet(const Domain&) : waitset_(check(dds_create_waitset(DDS_CYCLONEDDS_HANDLE), "waitset")) {}
  ~WaitSet() { dds_delete(waitset_); }
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;
  template <class T>
  void attach(const Reader<T>& r) {
    check(dds_waitset_attach(waitset_, r.condition(), 0), "waitset attach");
  }
  /// Blocks until a reader has data or `timeout_s` passes; true when data is there.
  bool wait(double timeout_s) {
    const double t = timeout_s > 0 ? timeout_s : 0.0;
    return dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(t * 1e9)) > 0;
  }

 private:
  dds_entity_t waitset_;
};

}  // namespace apnav::dds
