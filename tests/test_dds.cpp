// The ROS 2 message types over Cyclone DDS: each round-trips through a writer and a reader (the
// sample is serialised to CDR and back), type and topic names follow rmw_cyclonedds, and bad topic
// names, configurations and domain ids are refused with a clear message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <chrono>
#include <fstream>
#include <thread>
#include <iterator>
#include <cstdlib>
#include <limits>
#include <cstring>
#include <string>
#include <vector>

#include "apnav/dds/dds.hpp"
#include "apnav/dds/discovery.hpp"
#include "rmw_dds_common.h"
#include "apnav/dds/ros_convert.hpp"
#include "apnav/dds/type_hash.hpp"
#include "apnav/error.hpp"

using ::testing::HasSubstr;
namespace D = apnav::dds;

namespace {

D::Domain& domain() {
  static D::Domain d(0);
  return d;
}

/// Writes `sample` on `topic` and returns what a reader of the same topic takes.
template <class T, class Check>
void round_trip(const std::string& topic, const T& sample, Check check) {
  D::Reader<T> reader(domain(), topic, {true, 4, false});
  D::Writer<T> writer(domain(), topic, {true, 4, false});
  writer.write(sample);
  int got = 0;
  for (int tries = 0; tries < 50 && got == 0; ++tries) {
    reader.wait(0.1);
    got += reader.take_all([&](const T& s) { check(s); });
  }
  EXPECT_EQ(got, 1) << topic;
}

char* cstr(const std::string& s) { return const_cast<char*>(s.c_str()); }

std_msgs_msg_dds__Header_ header(const std::string& frame) {
  std_msgs_msg_dds__Header_ h{};
  h.stamp_.sec_ = 1700000000;
  h.stamp_.nanosec_ = 123456789;
  h.frame_id_ = cstr(frame);
  return h;
}

void expect_header(const std_msgs_msg_dds__Header_& h, const std::string& frame) {
  EXPECT_EQ(h.stamp_.sec_, 1700000000);
  EXPECT_EQ(h.stamp_.nanosec_, 123456789u);
  EXPECT_STREQ(h.frame_id_, frame.c_str());
}

}  // namespace

TEST(DdsMessages, TypeNamesAreThoseOfRos2) {
  EXPECT_STREQ(D::MessageType<sensor_msgs_msg_dds__Image_>::descriptor()->m_typename, "sensor_msgs::msg::dds_::Image_");
  EXPECT_STREQ(D::MessageType<nav_msgs_msg_dds__Odometry_>::descriptor()->m_typename, "nav_msgs::msg::dds_::Odometry_");
  EXPECT_STREQ(D::MessageType<std_msgs_msg_dds__UInt8MultiArray_>::descriptor()->m_typename,
               "std_msgs::msg::dds_::UInt8MultiArray_");
  EXPECT_EQ(D::dds_topic_name("/camera/depth/image_rect_raw"), "rt/camera/depth/image_rect_raw");
  EXPECT_EQ(D::dds_topic_name("odom"), "rt/odom");
}

TEST(DdsMessages, BadTopicNamesDomainsAndConfigsAreRefused) {
  EXPECT_THAT([] { D::dds_topic_name("/a//b"); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("empty name between")));
  EXPECT_THAT([] { D::dds_topic_name("/a b"); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("' ' is not allowed")));
  EXPECT_THAT([] { D::dds_topic_name("/9lives"); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("must not start with a digit")));
  EXPECT_THAT([] { D::dds_topic_name(""); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("must not be empty")));
  EXPECT_THAT([] { D::Domain d(500); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("expected 0..232")));
  EXPECT_THAT([] { D::Domain d(7, "/nonexistent/cyclone.xml"); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("/nonexistent/cyclone.xml: DDS configuration file not found")));
  EXPECT_THAT([] { D::Domain d(8, "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General></Domain></CycloneDDS>"); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("cannot create domain 8")));
  EXPECT_THAT([] { D::Domain d(8, "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General></Domain></CycloneDDS>",
                               D::Domain::Instance::own); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("cannot create an instance of its own for domain 8")));
  EXPECT_THAT([] { D::make_qos({true, 0, false}); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("depth must be >= 1")));
}

TEST(DdsMessages, ImageRoundTrips) {
  const std::string frame = "camera_depth_optical_frame", enc = "32FC1";
  std::vector<float> depth = {0.5f, 1.0f, 2.5f, -1.0f, 9.75f, 3.0f};
  sensor_msgs_msg_dds__Image_ m{};
  m.header_ = header(frame);
  m.height_ = 2;
  m.width_ = 3;
  m.encoding_ = cstr(enc);
  m.is_bigendian_ = 0;
  m.step_ = 3 * 4;
  m.data_._length = m.data_._maximum = static_cast<std::uint32_t>(depth.size() * 4);
  m.data_._buffer = reinterpret_cast<std::uint8_t*>(depth.data());
  round_trip("/camera/depth", m, [&](const sensor_msgs_msg_dds__Image_& s) {
    expect_header(s.header_, frame);
    EXPECT_EQ(s.height_, 2u);
    EXPECT_EQ(s.width_, 3u);
    EXPECT_STREQ(s.encoding_, "32FC1");
    EXPECT_EQ(s.step_, 12u);
    ASSERT_EQ(s.data_._length, 24u);
    EXPECT_EQ(std::memcmp(s.data_._buffer, depth.data(), 24), 0);
  });
}

TEST(DdsMessages, JointStateRoundTrips) {
  const std::string frame = "base_link", pitch = "camera_pitch_joint", yaw = "camera_yaw_joint";
  char* names[] = {cstr(pitch), cstr(yaw)};
  double pos[] = {0.25, -0.5}, vel[] = {0.1, 0.2};
  sensor_msgs_msg_dds__JointState_ m{};
  m.header_ = header(frame);
  m.name_._length = m.name_._maximum = 2;
  m.name_._buffer = names;
  m.position_._length = m.position_._maximum = 2;
  m.position_._buffer = pos;
  m.velocity_._length = m.velocity_._maximum = 2;
  m.velocity_._buffer = vel;
  round_trip("/camera_joint_states", m, [&](const sensor_msgs_msg_dds__JointState_& s) {
    expect_header(s.header_, frame);
    ASSERT_EQ(s.name_._length, 2u);
    EXPECT_STREQ(s.name_._buffer[0], "camera_pitch_joint");
    EXPECT_STREQ(s.name_._buffer[1], "camera_yaw_joint");
    ASSERT_EQ(s.position_._length, 2u);
    EXPECT_DOUBLE_EQ(s.position_._buffer[1], -0.5);
    ASSERT_EQ(s.velocity_._length, 2u);
    EXPECT_DOUBLE_EQ(s.velocity_._buffer[0], 0.1);
    EXPECT_EQ(s.effort_._length, 0u);
  });
}

TEST(DdsMessages, OdometryRoundTrips) {
  const std::string frame = "odom", child = "base_link";
  nav_msgs_msg_dds__Odometry_ m{};
  m.header_ = header(frame);
  m.child_frame_id_ = cstr(child);
  m.pose_.pose_.position_ = {1.0, 2.0, 3.0};
  m.pose_.pose_.orientation_ = {0.0, 0.0, 0.70710678, 0.70710678};
  for (int i = 0; i < 36; ++i) m.pose_.covariance_[i] = i;
  m.twist_.twist_.linear_ = {0.5, -0.25, 0.125};
  m.twist_.twist_.angular_ = {0.0, 0.0, 0.3};
  m.twist_.covariance_[35] = 9.0;
  round_trip("/odom", m, [&](const nav_msgs_msg_dds__Odometry_& s) {
    expect_header(s.header_, frame);
    EXPECT_STREQ(s.child_frame_id_, "base_link");
    EXPECT_DOUBLE_EQ(s.pose_.pose_.position_.z_, 3.0);
    EXPECT_DOUBLE_EQ(s.pose_.pose_.orientation_.w_, 0.70710678);
    for (int i = 0; i < 36; ++i) EXPECT_DOUBLE_EQ(s.pose_.covariance_[i], i);
    EXPECT_DOUBLE_EQ(s.twist_.twist_.linear_.y_, -0.25);
    EXPECT_DOUBLE_EQ(s.twist_.twist_.angular_.z_, 0.3);
    EXPECT_DOUBLE_EQ(s.twist_.covariance_[35], 9.0);
  });
}

TEST(DdsMessages, PoseAndTwistStampedRoundTrip) {
  const std::string frame = "world";
  geometry_msgs_msg_dds__PoseStamped_ p{};
  p.header_ = header(frame);
  p.pose_.position_ = {10.0, -2.0, 1.5};
  p.pose_.orientation_ = {0, 0, 0, 1};
  round_trip("/target", p, [&](const geometry_msgs_msg_dds__PoseStamped_& s) {
    expect_header(s.header_, frame);
    EXPECT_DOUBLE_EQ(s.pose_.position_.x_, 10.0);
    EXPECT_DOUBLE_EQ(s.pose_.orientation_.w_, 1.0);
  });
  geometry_msgs_msg_dds__TwistStamped_ t{};
  t.header_ = header(frame);
  t.twist_.linear_ = {1, 0, -0.5};
  t.twist_.angular_ = {0, 0, -0.2};
  round_trip("/cmd_vel", t, [&](const geometry_msgs_msg_dds__TwistStamped_& s) {
    expect_header(s.header_, frame);
    EXPECT_DOUBLE_EQ(s.twist_.linear_.z_, -0.5);
    EXPECT_DOUBLE_EQ(s.twist_.angular_.z_, -0.2);
  });
}

TEST(DdsMessages, MultiArrayAndFloat64RoundTrip) {
  const std::string label = "x";
  std::vector<std::uint8_t> cells(21 * 21 * 21);
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i] = static_cast<std::uint8_t>(i % 3);
  std_msgs_msg_dds__MultiArrayDimension_ dims[3] = {{cstr(label), 21, 9261}, {cstr(label), 21, 441}, {cstr(label), 21, 21}};
  std_msgs_msg_dds__UInt8MultiArray_ m{};
  m.layout_.dim_._length = m.layout_.dim_._maximum = 3;
  m.layout_.dim_._buffer = dims;
  m.layout_.data_offset_ = 0;
  m.data_._length = m.data_._maximum = static_cast<std::uint32_t>(cells.size());
  m.data_._buffer = cells.data();
  round_trip("/local_map", m, [&](const std_msgs_msg_dds__UInt8MultiArray_& s) {
    ASSERT_EQ(s.layout_.dim_._length, 3u);
    EXPECT_EQ(s.layout_.dim_._buffer[1].stride_, 441u);
    EXPECT_STREQ(s.layout_.dim_._buffer[2].label_, "x");
    ASSERT_EQ(s.data_._length, cells.size());
    EXPECT_EQ(std::memcmp(s.data_._buffer, cells.data(), cells.size()), 0);
  });
  std_msgs_msg_dds__Float64_ f{};
  f.data_ = -12.5;
  round_trip("/servo_pitch_target", f, [&](const std_msgs_msg_dds__Float64_& s) { EXPECT_DOUBLE_EQ(s.data_, -12.5); });
  D::StringMessage text;
  D::to_string_message("hold: odometry stale (0.42 s old)", text);
  round_trip("/apnav/status", text.msg, [&](const std_msgs_msg_dds__String_& s) {
    EXPECT_STREQ(s.data_, "hold: odometry stale (0.42 s old)");
  });
  EXPECT_STREQ(D::MessageType<std_msgs_msg_dds__String_>::descriptor()->m_typename, "std_msgs::msg::dds_::String_");
}

// The external local map: the authors' occupancy node's codes (0 unknown, 1 occupied, 2 free) or
// apnav's; other sizes and codes are refused.
TEST(RosConvert, ExternalLocalMapsAreRemappedAndChecked) {
  std::vector<std::uint8_t> cells(apnav::LocalGrid::kCells, 0);
  cells[5] = 1;
  cells[6] = 2;
  std_msgs_msg_dds__UInt8MultiArray_ m{};
  m.data_._length = m.data_._maximum = static_cast<std::uint32_t>(cells.size());
  m.data_._buffer = cells.data();
  apnav::LocalGrid g;
  ASSERT_EQ(D::from_local_map(m, D::GridEncoding::kReference, g), "");
  EXPECT_EQ(g.cells[5], apnav::LocalGrid::kOccupied);
  EXPECT_EQ(g.cells[6], apnav::LocalGrid::kFree);
  EXPECT_EQ(g.cells[7], apnav::LocalGrid::kUnknown);
  ASSERT_EQ(D::from_local_map(m, D::GridEncoding::kApnav, g), "");
  EXPECT_EQ(g.cells[5], apnav::LocalGrid::kFree);
  cells[9] = 7;
  EXPECT_THAT(D::from_local_map(m, D::GridEncoding::kApnav, g), HasSubstr("code 7"));
  m.data_._length = 100;
  EXPECT_THAT(D::from_local_map(m, D::GridEncoding::kApnav, g), HasSubstr("expected 21^3"));
}

TEST(RosConvert, NearestResizeKeepsSourcePixels) {
  // 4 x 2 -> 2 x 1: each output pixel is the source pixel nearest its centre.
  const std::vector<float> in = {1, 2, 3, 4, 5, 6, 7, 8};
  std::vector<float> out;
  D::resize_nearest(in, 4, 2, 2, 1, out);
  EXPECT_EQ(out, (std::vector<float>{6, 8}));
  D::resize_nearest(in, 4, 2, 8, 4, out);
  ASSERT_EQ(out.size(), 32u);
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[31], 8);
}

// Across processes on the loopback interface with the shipped configuration: a child process (this
// test binary again, running only DdsLoopback.WriterChild) publishes odometry, this one receives it.
TEST(DdsLoopback, WriterChild) {
  if (std::getenv("APNAV_DDS_CHILD") == nullptr) GTEST_SKIP() << "runs as the child of DdsLoopback.ReachesAnotherProcess";
  D::Domain d(37);
  D::Writer<nav_msgs_msg_dds__Odometry_> w(d, "/apnav_test/odom", {true, 1, false});
  const std::string frame = "odom", child = "base_link";
  nav_msgs_msg_dds__Odometry_ m{};
  m.header_ = header(frame);
  m.child_frame_id_ = cstr(child);
  for (int i = 0; i < 200; ++i) {  // 10 s at 20 Hz at most; the parent kills it once it has a sample
    m.pose_.pose_.position_.x_ = i;
    w.write(m);
    usleep(50000);
  }
}

TEST(DdsLoopback, ReachesAnotherProcess) {
  D::Domain d(37);
  D::Reader<nav_msgs_msg_dds__Odometry_> r(d, "/apnav_test/odom", {true, 1, false});
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setenv("APNAV_DDS_CHILD", "1", 1);
    execl("/proc/self/exe", "test_dds", "--gtest_filter=DdsLoopback.WriterChild", static_cast<char*>(nullptr));
    _exit(127);
  }
  int got = 0;
  std::string child_frame;
  for (int i = 0; i < 100 && got == 0; ++i) {
    r.wait(0.1);
    got += r.take_all([&](const nav_msgs_msg_dds__Odometry_& s) { child_frame = s.child_frame_id_; });
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  EXPECT_GE(got, 1) << "no sample from the other process within 10 s";
  EXPECT_EQ(child_frame, "base_link");
}

// A participant in a Cyclone instance of its own (the policy node's depth reader): another local
// domain, its own sockets, and the same domain on the wire, so it talks to the shared instance.
TEST(DdsDomain, AnInstanceOfItsOwnIsTheSameDomainOnTheWire) {
  D::Domain shared(38);
  D::Domain own(38, "", D::Domain::Instance::own);
  dds_domainid_t shared_id = 0, own_id = 0;
  ASSERT_EQ(dds_get_domainid(shared.participant(), &shared_id), DDS_RETCODE_OK);
  ASSERT_EQ(dds_get_domainid(own.participant(), &own_id), DDS_RETCODE_OK);
  EXPECT_EQ(shared_id, 38u);
  EXPECT_GE(own_id, 233u);  // a private local id, above ROS 2's range
  EXPECT_EQ(own.domain_id(), 38);
  D::Domain second_own(38, "", D::Domain::Instance::own);  // each takes an id of its own
  dds_domainid_t second_id = 0;
  ASSERT_EQ(dds_get_domainid(second_own.participant(), &second_id), DDS_RETCODE_OK);
  EXPECT_NE(second_id, own_id);
  D::Writer<nav_msgs_msg_dds__Odometry_> w(shared, "/apnav_test/own_instance", {true, 1, false});
  D::Reader<nav_msgs_msg_dds__Odometry_> r(own, "/apnav_test/own_instance", {true, 1, false});
  const std::string frame = "odom", child = "base_link";
  nav_msgs_msg_dds__Odometry_ m{};
  m.header_ = header(frame);
  m.child_frame_id_ = cstr(child);
  int got = 0;
  for (int i = 0; i < 100 && got == 0; ++i) {  // until discovery has matched them (10 s at most)
    w.write(m);
    r.wait(0.1);
    got += r.take_all([](const nav_msgs_msg_dds__Odometry_&) {});
  }
  EXPECT_GE(got, 1) << "the instance of its own never heard the shared one";
}

TEST(DdsDomain, AConfigurationWithManySocketsModeManyIsWarnedAbout) {
  ::testing::internal::CaptureStderr();
  {
    D::Domain d(41, "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
                    "<AllowMulticast>false</AllowMulticast></General><Compatibility><ManySocketsMode>many</ManySocketsMode>"
                    "</Compatibility></Domain></CycloneDDS>");
  }
  EXPECT_THAT(::testing::internal::GetCapturedStderr(), HasSubstr("ManySocketsMode many can crash Cyclone DDS 0.10"));
}

// ---------------------------------------------------------------- conversions (REP-103/105/118)
TEST(RosConvert, DepthImagesKeepTheirValuesInBothEncodings) {
  apnav::DepthFrame f;
  f.width = 3;
  f.height = 2;
  f.max_range = 10.0f;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  f.metres = {0.5f, 1.2345f, nan, inf, 9.999f, 3.0f};
  D::ImageMessage m;
  D::to_image(f, 12.25, "camera_optical_frame", D::DepthEncoding::k32FC1, m);
  EXPECT_STREQ(m.msg.encoding_, "32FC1");
  EXPECT_EQ(m.msg.step_, 12u);
  EXPECT_EQ(m.msg.header_.stamp_.sec_, 12);
  EXPECT_EQ(m.msg.header_.stamp_.nanosec_, 250000000u);
  apnav::DepthFrame back;
  ASSERT_EQ(D::from_image(m.msg, 3, 2, back), "");
  EXPECT_FLOAT_EQ(back.metres[1], 1.2345f);
  EXPECT_TRUE(std::isnan(back.metres[2]));
  EXPECT_TRUE(std::isinf(back.metres[3]));  // beyond range stays "no return"
  D::to_image(f, 0.0, "camera_optical_frame", D::DepthEncoding::k16UC1, m);
  EXPECT_STREQ(m.msg.encoding_, "16UC1");
  ASSERT_EQ(D::from_image(m.msg, 3, 2, back), "");
  EXPECT_FLOAT_EQ(back.metres[1], 1.235f);   // millimetres
  EXPECT_TRUE(std::isnan(back.metres[2]));   // 0 = no measurement
  EXPECT_TRUE(std::isnan(back.metres[3]));
  EXPECT_FLOAT_EQ(back.metres[4], 9.999f);
}

TEST(RosConvert, MalformedImagesAreRefusedWithTheirReason) {
  apnav::DepthFrame f;
  f.width = 4;
  f.height = 2;
  f.metres.assign(8, 1.0f);
  D::ImageMessage m;
  D::to_image(f, 0.0, "c", D::DepthEncoding::k32FC1, m);
  apnav::DepthFrame out;
  EXPECT_THAT(D::from_image(m.msg, 240, 135, out), HasSubstr("size 4 x 2, expected 240 x 135"));
  auto bad = m.msg;
  bad.data_._length = 31;
  EXPECT_THAT(D::from_image(bad, 0, 0, out), HasSubstr("data has 31 bytes, step x height is 32"));
  bad = m.msg;
  std::string rgb = "rgb8";
  bad.encoding_ = rgb.data();
  EXPECT_THAT(D::from_image(bad, 0, 0, out), HasSubstr("encoding 'rgb8'"));
  bad = m.msg;
  bad.step_ = 8;
  EXPECT_THAT(D::from_image(bad, 0, 0, out), HasSubstr("shorter than a row"));
  bad = m.msg;
  bad.is_bigendian_ = 1;
  EXPECT_THAT(D::from_image(bad, 0, 0, out), HasSubstr("big-endian"));
  EXPECT_TRUE(out.metres.empty());  // nothing written by a refused message
}

TEST(RosConvert, OdometryFollowsRep105) {
  apnav::VehicleState s;
  s.position = apnav::Vec3(1, 2, 3);
  s.attitude = apnav::Quat(Eigen::AngleAxisd(M_PI / 2, apnav::Vec3::UnitZ()));
  s.velocity = apnav::Vec3(0, 1, 0);  // world: moving north = the body's forward with yaw 90 deg
  s.body_rates = apnav::Vec3(0, 0, 0.3);
  D::OdometryMessage m;
  D::to_odometry(s, 1.5, "odom", "base_link", m);
  EXPECT_NEAR(m.msg.twist_.twist_.linear_.x_, 1.0, 1e-12);  // twist in base_link
  EXPECT_NEAR(m.msg.twist_.twist_.linear_.y_, 0.0, 1e-12);
  EXPECT_STREQ(m.msg.child_frame_id_, "base_link");
  apnav::VehicleState back;
  ASSERT_EQ(D::from_odometry(m.msg, back), "");
  EXPECT_TRUE(back.velocity.isApprox(s.velocity, 1e-12));
  EXPECT_TRUE(back.position.isApprox(s.position));
  auto bad = m.msg;
  bad.pose_.pose_.position_.x_ = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(D::from_odometry(bad, back), HasSubstr("non-finite"));
  bad = m.msg;
  bad.pose_.pose_.orientation_.w_ = 3.0;
  EXPECT_THAT(D::from_odometry(bad, back), HasSubstr("norm"));
}

TEST(RosConvert, JointStatesAreReadByName) {
  D::JointStateMessage m;
  D::to_joint_state({"camera_yaw_joint", "camera_pitch_joint"}, {0.2, -0.4}, 0.0, m);
  std::vector<double> pos;
  ASSERT_EQ(D::from_joint_state(m.msg, {"camera_pitch_joint", "camera_yaw_joint"}, pos), "");
  EXPECT_EQ(pos, (std::vector<double>{-0.4, 0.2}));
  EXPECT_THAT(D::from_joint_state(m.msg, {"gimbal"}, pos), HasSubstr("no joint named 'gimbal'"));
  auto bad = m.msg;
  bad.position_._length = 1;
  EXPECT_THAT(D::from_joint_state(bad, {"camera_yaw_joint"}, pos), HasSubstr("2 names but 1 positions"));
}

// ---------------------------------------------------------------- types against an independent peer
namespace {
/// Runs `program ARGS...` with apnav's loopback configuration, its stdout into `out`; returns its pid.
pid_t spawn_peer(const char* program, const std::vector<std::string>& args, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string uri = "file://" + D::Domain::default_config_file();
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    FILE* f = std::freopen(out.c_str(), "w", stdout);
    (void)f;
    std::vector<char*> argv{const_cast<char*>(program)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(program, argv.data());
    _exit(127);
  }
  return pid;
}

/// Ends the peer once it has printed "matched" (it checks between its 50 ms writes, so a sample
/// can arrive before it says so) or after 5 s; returns what it printed.
std::string finish_peer(pid_t pid, const std::string& out) {
  auto printed = [&] {
    std::ifstream in(out);
    return std::string{std::istreambuf_iterator<char>(in), {}};
  };
  for (int i = 0; i < 100 && printed().find("matched") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return printed();
}
}  // namespace

TEST(DdsTypes, APeerBuiltFromRosidlsIdlWithTypeInformationMatchesBothWays) {
  // The peer's type: std_msgs/String from an IDL written as rosidl_generator_dds_idl writes it
  // (tests/dds_peer/rosidl_string.idl), with idlc's type information; apnav's from dds/idl/.
  D::Domain d(38);
  const std::string out = "/tmp/apnav_dds_peer_" + std::to_string(getpid());
  {  // the peer writes, apnav reads
    D::Reader<std_msgs_msg_dds__String_> r(d, "/apnav_types/to_apnav", {true, 1, false});
    const pid_t pid = spawn_peer(APNAV_DDS_PEER_ROSIDL, {"writer", "38", "rt/apnav_types/to_apnav"}, out + "_w");
    std::string text;
    for (int i = 0; i < 100 && text.empty(); ++i) {
      r.wait(0.1);
      r.take_all([&](const std_msgs_msg_dds__String_& m) { text = m.data_; });
    }
    const std::string said = finish_peer(pid, out + "_w");
    EXPECT_THAT(text, HasSubstr("peer ")) << "apnav's reader got nothing from the peer's writer";
    EXPECT_THAT(said, HasSubstr("matched"));
  }
  {  // apnav writes, the peer reads
    D::Writer<std_msgs_msg_dds__String_> w(d, "/apnav_types/to_peer", {true, 1, false});
    const pid_t pid = spawn_peer(APNAV_DDS_PEER_ROSIDL, {"reader", "38", "rt/apnav_types/to_peer"}, out + "_r");
    std::string text = "from apnav";
    std_msgs_msg_dds__String_ m{};
    m.data_ = text.data();
    int status = 0;
    bool exited = false;
    for (int i = 0; i < 100 && !exited; ++i) {
      w.write(m);
      usleep(100000);
      exited = waitpid(pid, &status, WNOHANG) == pid;
    }
    const std::string said = exited ? [&] {
      std::ifstream in(out + "_r");
      return std::string(std::istreambuf_iterator<char>(in), {});
    }()
                                    : finish_peer(pid, out + "_r");
    EXPECT_THAT(said, HasSubstr("matched"));
    EXPECT_THAT(said, HasSubstr("got from apnav"));
  }
  std::remove((out + "_w").c_str());
  std::remove((out + "_r").c_str());
}

TEST(DdsTypes, APeerWhoseMemberIsNamedOtherwiseDoesNotMatch) {
  // The control: the same type with "data" for "data_" (tests/dds_peer/renamed_string.idl). Type
  // information is compared, so this peer must stay unmatched (as apnav's types did before they took
  // rosidl's member names).
  D::Domain d(38);
  const std::string out = "/tmp/apnav_dds_peer_renamed_" + std::to_string(getpid());
  D::Reader<std_msgs_msg_dds__String_> r(d, "/apnav_types/renamed", {true, 1, false});
  const pid_t pid = spawn_peer(APNAV_DDS_PEER_RENAMED, {"writer", "38", "rt/apnav_types/renamed"}, out);
  int got = 0;
  for (int i = 0; i < 30; ++i) {  // 3 s: discovery on loopback matches in well under one
    r.wait(0.1);
    got += r.take_all([](const auto&) {});
  }
  const std::string said = finish_peer(pid, out);
  EXPECT_EQ(got, 0);
  EXPECT_EQ(r.matched(), 0);
  EXPECT_THAT(said, ::testing::Not(HasSubstr("matched")));
  std::remove(out.c_str());
}

// ---------------------------------------------------------------- the ROS 2 graph (ros_discovery_info)
namespace {
template <class Info>
void expect_announcement(D::GraphLayout layout, std::size_t gid_size) {
  D::Domain a(39), b(39);  // two participants: the node's, and a ROS 2 tool's
  D::Reader<std_msgs_msg_dds__String_> r(a, "/graph_test/in");
  D::Writer<std_msgs_msg_dds__String_> w(a, "/graph_test/out");
  const auto g = D::announce_node(a, layout == D::GraphLayout::kHumble ? "humble" : "jazzy", "probe_node", "/graph_test",
                                  {r.entity()}, {w.entity()});
  // The tool's side, as rmw_cyclonedds reads it: same topic and type names, keep-all, transient local
  // (so an announcement made before the tool started still arrives).
  const dds_entity_t topic =
      D::check(dds_create_topic(b.participant(), D::GraphAnnouncer::descriptor(layout), "ros_discovery_info", nullptr, nullptr), "topic");
  char type_name[128] = {};
  dds_get_type_name(topic, type_name, sizeof type_name);
  EXPECT_STREQ(type_name, "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
  dds_qos_t* q = D::graph_qos(true);
  const dds_entity_t reader = D::check(dds_create_reader(b.participant(), topic, q, nullptr), "reader");
  dds_delete_qos(q);
  bool got = false;
  for (int i = 0; i < 100 && !got; ++i) {
    void* samples[1] = {nullptr};
    dds_sample_info_t info[1];
    if (dds_take(reader, samples, info, 1, 1) > 0 && info[0].valid_data) {
      const auto& m = *static_cast<const Info*>(samples[0]);
      EXPECT_EQ(sizeof m.gid_.data_, gid_size);
      const auto participant = D::entity_gid(a.participant(), gid_size);
      EXPECT_EQ(std::vector<std::uint8_t>(m.gid_.data_, m.gid_.data_ + gid_size), participant);
      dds_guid_t guid{};
      dds_get_guid(a.participant(), &guid);
      EXPECT_EQ(std::memcmp(m.gid_.data_, guid.v, 16), 0) << "the GID is the participant's GUID";
      for (std::size_t k = 16; k < gid_size; ++k) EXPECT_EQ(m.gid_.data_[k], 0u) << "padding";
      ASSERT_EQ(m.node_entities_info_seq_._length, 1u);
      const auto& node = m.node_entities_info_seq_._buffer[0];
      EXPECT_STREQ(node.node_name_, "probe_node");
      EXPECT_STREQ(node.node_namespace_, "/graph_test");
      ASSERT_EQ(node.reader_gid_seq_._length, 1u);
      ASSERT_EQ(node.writer_gid_seq_._length, 1u);
      const auto& rg = node.reader_gid_seq_._buffer[0].data_;
      const auto& wg = node.writer_gid_seq_._buffer[0].data_;
      EXPECT_EQ(std::vector<std::uint8_t>(rg, rg + gid_size), D::entity_gid(r.entity(), gid_size));
      EXPECT_EQ(std::vector<std::uint8_t>(wg, wg + gid_size), D::entity_gid(w.entity(), gid_size));
      got = true;
      dds_return_loan(reader, samples, 1);
    } else {
      usleep(50000);
    }
  }
  EXPECT_TRUE(got) << "no ros_discovery_info sample within 5 s";
  // The participant carries rmw's user data.
  dds_qos_t* pq = dds_create_qos();
  dds_get_qos(a.participant(), pq);
  void* ud = nullptr;
  size_t n = 0;
  ASSERT_TRUE(dds_qget_userdata(pq, &ud, &n));
  EXPECT_EQ(std::string(static_cast<const char*>(ud), n), "enclave=/;");
  dds_free(ud);
  dds_delete_qos(pq);
  dds_delete(reader);
  dds_delete(topic);
}
}  // namespace

TEST(RosGraph, ANodeIsAnnouncedAsRmwCycloneddsAnnouncesItInBothLayouts) {
  expect_announcement<apnav_rmw_iron_ParticipantEntitiesInfo_>(D::GraphLayout::kIron, 16);
  expect_announcement<apnav_rmw_humble_ParticipantEntitiesInfo_>(D::GraphLayout::kHumble, 24);
  EXPECT_THAT([] { D::graph_layout("foxy"); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("ros_distro 'foxy'")));
}

// ---------------------------------------------------------------- ROS 2 type hashes (REP-2011)
TEST(TypeHash, MatchesTheHashesRosidlGenerates) {
  // The hashes rosidl_generator_c writes into the *__description.c files of ROS 2 (Jazzy) packages.
  const std::vector<std::pair<std::string, std::string>> known = {
      {"std_msgs/msg/String", "df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"},
      {"sensor_msgs/msg/Image", "d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47"},
      {"builtin_interfaces/msg/Time", "b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"},
      {"std_msgs/msg/Header", "f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"},
      {"geometry_msgs/msg/Point", "6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881"},
      {"geometry_msgs/msg/Quaternion", "8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684"},
      {"geometry_msgs/msg/Pose", "d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa"},
      {"geometry_msgs/msg/PoseWithCovariance", "9a7c0fd234b7f45c6098745ecccd773ca1085670e64107135397aee31c02e1bb"},
      {"geometry_msgs/msg/Vector3", "cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d"},
      {"geometry_msgs/msg/Twist", "9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"},
      {"geometry_msgs/msg/TwistWithCovariance", "49f574f033f095d8b6cd1beaca5ca7925e296e84af1716d16c89d38b059c8c18"},
      {"nav_msgs/msg/Odometry", "3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0"},
      {"std_msgs/msg/MultiArrayDimension", "5e773a60a4c7fc8a54985f307c7837aa2994252a126c301957a24e31282c9cbe"},
      {"std_msgs/msg/MultiArrayLayout", "4c66e6f78e740ac103a94cf63259f968e48c617e7699e829b63c21a5cb50dac6"},
      {"std_msgs/msg/UInt8MultiArray", "5687e861b8d307a5e48b7515467ae7a5fc2daf805bd0ce6d8e9e604bade9f385"},
      {"rmw_dds_common/msg/Gid", "ab6f21cfbb0a6dbb837161e1110c2051a2850ed9f9c53944d7115d9bcebedf71"},
      {"rmw_dds_common/msg/NodeEntitiesInfo", "8ffef65ee2d088c63b1e8fcd31e800ba9fc8dbe0ee15ca60d1676de5218087a7"},
      {"rmw_dds_common/msg/ParticipantEntitiesInfo", "91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e"},
  };
  for (const auto& [type, hash] : known) EXPECT_EQ(D::type_hash(type), "RIHS01_" + hash) << type;
  EXPECT_THAT(D::type_description_json("std_msgs/msg/String"),
              ::testing::StartsWith("{\"type_description\": {\"type_name\": \"std_msgs/msg/String\", \"fields\": [{\"name\": "
                                    "\"data\", \"type\": {\"type_id\": 17, \"capacity\": 0, "));
  EXPECT_THAT([] { D::type_hash("std_msgs/msg/Nope"); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("std_msgs/msg/Nope")));
  EXPECT_EQ(D::type_hash_user_data("not::a::ros::type"), "");
}

TEST(TypeHash, EveryEndpointCarriesRmwsUserData) {
  // What a peer sees in discovery (the built-in publication and subscription topics): apnav's writers
  // and readers with "typehash=RIHS01_...;", as rmw_cyclonedds from Iron on.
  D::Domain domain(0, "");
  const std::string ns = "/typehash" + std::to_string(getpid());
  D::Writer<nav_msgs_msg_dds__Odometry_> odom(domain, ns + "/odom", {false, 1, false});
  D::Reader<sensor_msgs_msg_dds__Image_> image(domain, ns + "/image", {false, 1, false});
  D::Domain peer(0, "");
  auto user_data_of = [&](dds_entity_t builtin, const std::string& topic) {
    const dds_entity_t reader = dds_create_reader(peer.participant(), builtin, nullptr, nullptr);
    std::string found;
    for (int attempt = 0; attempt < 200 && found.empty(); ++attempt) {
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      const int n = dds_read(reader, samples, infos, 16, 16);
      for (int i = 0; i < n; ++i) {
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        void* data = nullptr;
        size_t size = 0;
        if (infos[i].valid_data && e->topic_name == topic && dds_qget_userdata(e->qos, &data, &size)) {
          found.assign(static_cast<const char*>(data), size);
          dds_free(data);
        }
      }
      if (n > 0) dds_return_loan(reader, samples, n);
      if (found.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    dds_delete(reader);
    return found;
  };
  EXPECT_EQ(user_data_of(DDS_BUILTIN_TOPIC_DCPSPUBLICATION, "rt" + ns + "/odom"),
            "typehash=RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0;");
  EXPECT_EQ(user_data_of(DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, "rt" + ns + "/image"),
            "typehash=RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47;");
}
