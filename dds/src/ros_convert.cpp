#include "apnav/dds/ros_convert.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <limits>

namespace apnav::dds {
namespace {

char* c_str(std::string& s) { return s.data(); }

bool finite(double v) { return std::isfinite(v); }

}  // namespace

builtin_interfaces_msg_dds__Time_ to_time(double seconds) {
  builtin_interfaces_msg_dds__Time_ t{};
  const double whole = std::floor(seconds);
  t.sec_ = static_cast<std::int32_t>(whole);
  auto ns = static_cast<std::int64_t>(std::llround((seconds - whole) * 1e9));
  if (ns >= 1000000000) {  // rounding up to the next second
    ns -= 1000000000;
    ++t.sec_;
  }
  t.nanosec_ = static_cast<std::uint32_t>(ns);
  return t;
}

double from_time(const builtin_interfaces_msg_dds__Time_& t) { return t.sec_ + 1e-9 * t.nanosec_; }

void to_image(const DepthFrame& f, double stamp, const std::string& frame_id, DepthEncoding enc, ImageMessage& out) {
  out.frame_id = frame_id;
  const std::size_t n = static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height);
  if (enc == DepthEncoding::k32FC1) {
    out.encoding = "32FC1";
    out.data.resize(n * 4);
    auto* p = reinterpret_cast<float*>(out.data.data());
    for (std::size_t i = 0; i < n; ++i) {
      const float d = f.metres[i];
      // REP-118: NaN = no measurement, +Inf = beyond the camera's range.
      p[i] = std::isnan(d) ? std::numeric_limits<float>::quiet_NaN()
                           : (d > f.max_range ? std::numeric_limits<float>::infinity() : d);
    }
  } else {
    out.encoding = "16UC1";
    out.data.resize(n * 2);
    auto* p = reinterpret_cast<std::uint16_t*>(out.data.data());
    for (std::size_t i = 0; i < n; ++i) {
      const float d = f.metres[i];
      // REP-118: 0 = no measurement (invalid or out of range).
      p[i] = (std::isnan(d) || !(d <= f.max_range) || d * 1000.0f > 65535.0f) ? 0
                                                                             : static_cast<std::uint16_t>(std::lround(d * 1000.0f));
    }
  }
  auto& m = out.msg;
  m.header_.stamp_ = to_time(stamp);
  m.header_.frame_id_ = c_str(out.frame_id);
  m.height_ = static_cast<std::uint32_t>(f.height);
  m.width_ = static_cast<std::uint32_t>(f.width);
  m.encoding_ = c_str(out.encoding);
  m.is_bigendian_ = 0;
  m.step_ = static_cast<std::uint32_t>(f.width) * (enc == DepthEncoding::k32FC1 ? 4u : 2u);
  m.data_._length = m.data_._maximum = static_cast<std::uint32_t>(out.data.size());
  m.data_._buffer = out.data.data();
  m.data_._release = false;
}

std::string from_image(const sensor_msgs_msg_dds__Image_& m, int width, int height, DepthFrame& out) {
  const std::string enc = m.encoding_ ? m.encoding_ : "";
  int bytes = 0;
  if (enc == "32FC1") bytes = 4;
  else if (enc == "16UC1" || enc == "mono16") bytes = 2;
  else return "encoding '" + enc + "': expected 32FC1 (metres) or 16UC1 (millimetres), REP-118";
  if (m.is_bigendian_) return "big-endian depth images are not supported";
  if (m.width_ == 0 || m.height_ == 0 || m.width_ > 16384 || m.height_ > 16384)
    return "size " + std::to_string(m.width_) + " x " + std::to_string(m.height_) + " is out of range";
  if ((width > 0 && m.width_ != static_cast<std::uint32_t>(width)) || (height > 0 && m.height_ != static_cast<std::uint32_t>(height)))
    return "size " + std::to_string(m.width_) + " x " + std::to_string(m.height_) + ", expected " + std::to_string(width) + " x " +
           std::to_string(height);
  if (m.step_ < m.width_ * static_cast<std::uint32_t>(bytes))
    return "step " + std::to_string(m.step_) + " is shorter than a row (" + std::to_string(m.width_ * bytes) + " bytes)";
  const std::uint64_t need = static_cast<std::uint64_t>(m.step_) * m.height_;
  if (m.data_._length != need)
    return "data has " + std::to_string(m.data_._length) + " bytes, step x height is " + std::to_string(need);
  out.width = static_cast<int>(m.width_);
  out.height = static_cast<int>(m.height_);
  out.metres.resize(static_cast<std::size_t>(m.width_) * m.height_);
  for (std::uint32_t r = 0; r < m.height_; ++r) {
    const std::uint8_t* row = m.data_._buffer + static_cast<std::size_t>(r) * m.step_;
    for (std::uint32_t c = 0; c < m.width_; ++c) {
      float d;
      if (bytes == 4) {
        std::memcpy(&d, row + 4 * c, 4);
        if (d == -std::numeric_limits<float>::infinity()) d = std::numeric_limits<float>::quiet_NaN();  // too close
      } else {
        std::uint16_t mm;
        std::memcpy(&mm, row + 2 * c, 2);
        d = mm == 0 ? std::numeric_limits<float>::quiet_NaN() : 0.001f * mm;
      }
      out.metres[static_cast<std::size_t>(r) * m.width_ + c] = d;
    }
  }
  return {};
}

void to_odometry(const VehicleState& s, double stamp, const std::string& frame_id, const std::string& child, OdometryMessage& out) {
  out.frame_id = frame_id;
  out.child_frame_id = child;
  auto& m = out.msg;
  m = nav_msgs_msg_dds__Odometry_{};
  m.header_.stamp_ = to_time(stamp);
  m.header_.frame_id_ = c_str(out.frame_id);
  m.child_frame_id_ = c_str(out.child_frame_id);
  m.pose_.pose_.position_ = {s.position.x(), s.position.y(), s.position.z()};
  m.pose_.pose_.orientation_ = {s.attitude.x(), s.attitude.y(), s.attitude.z(), s.attitude.w()};
  const Vec3 v_body = s.attitude.conjugate() * s.velocity;  // REP-105: twist in the child frame
  m.twist_.twist_.linear_ = {v_body.x(), v_body.y(), v_body.z()};
  m.twist_.twist_.angular_ = {s.body_rates.x(), s.body_rates.y(), s.body_rates.z()};
}

std::string from_odometry(const nav_msgs_msg_dds__Odometry_& m, VehicleState& out) {
  const auto& p = m.pose_.pose_.position_;
  const auto& q = m.pose_.pose_.orientation_;
  const auto& v = m.twist_.twist_.linear_;
  const auto& w = m.twist_.twist_.angular_;
  for (double x : {p.x_, p.y_, p.z_, q.x_, q.y_, q.z_, q.w_, v.x_, v.y_, v.z_, w.x_, w.y_, w.z_})
    if (!finite(x)) return "non-finite value in pose or twist";
  const double norm = std::sqrt(q.x_ * q.x_ + q.y_ * q.y_ + q.z_ * q.z_ + q.w_ * q.w_);
  if (std::abs(norm - 1.0) > 1e-3) return "orientation quaternion has norm " + std::to_string(norm) + ", expected 1";
  VehicleState s;
  s.position = Vec3(p.x_, p.y_, p.z_);
  s.attitude = Quat(q.w_, q.x_, q.y_, q.z_).normalized();
  s.velocity = s.attitude * Vec3(v.x_, v.y_, v.z_);
  s.body_rates = Vec3(w.x_, w.y_, w.z_);
  out = s;
  return {};
}

void to_joint_state(const std::vector<std::string>& names, const std::vector<double>& position, double stamp,
                    JointStateMessage& out) {
  out.names = names;
  out.position = position;
  out.name_ptrs.clear();
  for (auto& n : out.names) out.name_ptrs.push_back(n.data());
  auto& m = out.msg;
  m = sensor_msgs_msg_dds__JointState_{};
  m.header_.stamp_ = to_time(stamp);
  m.header_.frame_id_ = c_str(out.frame_id);
  m.name_._length = m.name_._maximum = static_cast<std::uint32_t>(out.name_ptrs.size());
  m.name_._buffer = out.name_ptrs.data();
  m.position_._length = m.position_._maximum = static_cast<std::uint32_t>(out.position.size());
  m.position_._buffer = out.position.data();
}

std::string from_joint_state(const sensor_msgs_msg_dds__JointState_& m, const std::vector<std::string>& names,
                             std::vector<double>& position) {
  if (m.position_._length != m.name_._length)
    return std::to_string(m.name_._length) + " names but " + std::to_string(m.position_._length) + " positions";
  std::vector<double> out;
  for (const auto& want : names) {
    bool found = false;
    for (std::uint32_t i = 0; i < m.name_._length && !found; ++i)
      if (m.name_._buffer[i] && want == m.name_._buffer[i]) {
        if (!finite(m.position_._buffer[i])) return "joint '" + want + "': non-finite position";
        out.push_back(m.position_._buffer[i]);
        found = true;
      }
    if (!found) return "no joint named '" + want + "'";
  }
  position = out;
  return {};
}

void to_twist(const Vec3& linear, double yaw_rate, double stamp, const std::string& frame_id, TwistStampedMessage& out) {
  out.frame_id = frame_id;
  auto& m = out.msg;
  m = geometry_msgs_msg_dds__TwistStamped_{};
  m.header_.stamp_ = to_time(stamp);
  m.header_.frame_id_ = c_str(out.frame_id);
  m.twist_.linear_ = {linear.x(), linear.y(), linear.z()};
  m.twist_.angular_ = {0.0, 0.0, yaw_rate};
}

std::string from_twist(const geometry_msgs_msg_dds__TwistStamped_& m, Vec3& linear, double& yaw_rate) {
  const auto& l = m.twist_.linear_;
  const auto& a = m.twist_.angular_;
  for (double x : {l.x_, l.y_, l.z_, a.x_, a.y_, a.z_})
    if (!finite(x)) return "non-finite velocity";
  linear = Vec3(l.x_, l.y_, l.z_);
  yaw_rate = a.z_;
  return {};
}

void to_pose_stamped(const Vec3& position, const Quat& q, double stamp, const std::string& frame_id, PoseStampedMessage& out) {
  out.frame_id = frame_id;
  auto& m = out.msg;
  m = geometry_msgs_msg_dds__PoseStamped_{};
  m.header_.stamp_ = to_time(stamp);
  m.header_.frame_id_ = c_str(out.frame_id);
  m.pose_.position_ = {position.x(), position.y(), position.z()};
  m.pose_.orientation_ = {q.x(), q.y(), q.z(), q.w()};
}

std::string from_pose_stamped(const geometry_msgs_msg_dds__PoseStamped_& m, Vec3& position) {
  const auto& p = m.pose_.position_;
  for (double x : {p.x_, p.y_, p.z_})
    if (!finite(x)) return "non-finite position";
  position = Vec3(p.x_, p.y_, p.z_);
  return {};
}

std::string from_local_map(const std_msgs_msg_dds__UInt8MultiArray_& m, GridEncoding encoding, LocalGrid& out) {
  if (m.data_._length != static_cast<std::uint32_t>(LocalGrid::kCells))
    return "local map has " + std::to_string(m.data_._length) + " cells, expected 21^3 = " + std::to_string(LocalGrid::kCells);
  LocalGrid g;
  for (int i = 0; i < LocalGrid::kCells; ++i) {
    const std::uint8_t c = m.data_._buffer[i];
    if (c > 2) return "cell " + std::to_string(i) + " has code " + std::to_string(c) + ", expected 0, 1 or 2";
    g.cells[static_cast<std::size_t>(i)] =
        encoding == GridEncoding::kApnav || c == 0 ? c : static_cast<std::uint8_t>(c == 1 ? LocalGrid::kOccupied : LocalGrid::kFree);
  }
  out = g;
  return {};
}

void to_string_message(const std::string& text, StringMessage& out) {
  out.text = text;
  out.msg.data_ = c_str(out.text);
}

void resize_nearest(const std::vector<float>& in, int iw, int ih, int w, int h, std::vector<float>& out) {
  out.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int r = 0; r < h; ++r) {
    // Pixel centres: the source pixel whose centre is nearest ("nearest-exact").
    const int sr = std::min(ih - 1, static_cast<int>((r + 0.5) * ih / h));
    for (int c = 0; c < w; ++c) {
      const int sc = std::min(iw - 1, static_cast<int>((c + 0.5) * iw / w));
      out[static_cast<std::size_t>(r) * w + c] = in[static_cast<std::size_t>(sr) * iw + sc];
    }
  }
}

}  // namespace apnav::dds
