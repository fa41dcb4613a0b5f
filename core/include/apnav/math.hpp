// Frames and rotations, written down once (docs/FRAMES.md explains them with pictures in words).
//
// - World frame W: ENU, z up, gravity (0, 0, -9.81).
// - Body frame B: FLU (x forward, y left, z up), origin at the base_link origin.
// - Vehicle frame V: the body frame's yaw only (x-y plane level), same origin.
// - Camera optical frame C: x right, y down, z forward (REP-103 "_optical").
// - Quaternions are Hamilton, Eigen::Quaterniond, q_WB rotates body vectors into the world:
//   v_W = q_WB * v_B. Eigen stores (x, y, z, w) in memory and its constructor takes (w, x, y, z).
// - Euler angles (roll phi, pitch theta, yaw psi) compose as R = Rz(psi) * Ry(theta) * Rx(phi).
// - Transforms are named T_A_B: pose of frame B expressed in frame A (p_A = T_A_B * p_B).
#pragma once

#include <algorithm>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace apnav {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Pose = Eigen::Isometry3d;

inline constexpr double kGravity = 9.81;
inline constexpr double kPi = std::numbers::pi;

/// R = Rz(yaw) * Ry(pitch) * Rx(roll).
inline Quat quat_from_euler(double roll, double pitch, double yaw) {
  return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

/// Inverse of quat_from_euler, pitch in [-pi/2, pi/2], roll and yaw in (-pi, pi].
inline Vec3 euler_from_quat(const Quat& q) {
  const Mat3 R = q.toRotationMatrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

/// Yaw of the body x axis projected on the world x-y plane.
inline double yaw_of(const Quat& q) {
  const Vec3 x = q * Vec3::UnitX();
  return std::atan2(x.y(), x.x());
}

/// The vehicle (yaw-only) frame's rotation.
inline Quat vehicle_quat(const Quat& q_WB) { return Quat(Eigen::AngleAxisd(yaw_of(q_WB), Vec3::UnitZ())); }

/// Wraps an angle to [-pi, pi).
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

/// vee of a skew-symmetric matrix: S = [w]x -> w.
inline Vec3 vee(const Mat3& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

/// Rotation of the camera optical frame in the camera link frame (FLU): optical z -> +x,
/// optical x -> -y, optical y -> -z. Equal to euler(-pi/2, 0, -pi/2).
inline Quat optical_in_link() {
  Mat3 R;
  R << 0, 0, 1,   //
      -1, 0, 0,   //
      0, -1, 0;
  return Quat(R);
}

}  // namespace apnav
