// Typed data exchanged between the simulation plugins.
#pragma once

#include <cassert>

#include <array>
#include <memory>

#include "apnav/math.hpp"

namespace apnav {

/// Rigid-body state of the vehicle. Position/velocity in the world frame, body rates in the body
/// frame, q_WB body-to-world.
struct VehicleState {
  Vec3 position = Vec3::Zero();
  Quat attitude = Quat::Identity();
  Vec3 velocity = Vec3::Zero();    ///< world frame, m/s
  Vec3 body_rates = Vec3::Zero();  ///< body frame, rad/s
  [[nodiscard]] Pose pose() const {
    Pose T = Pose::Identity();
    T.linear() = attitude.toRotationMatrix();
    T.translation() = position;
    return T;
  }
};

/// Force and torque on the body, body frame.
struct Wrench {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
};

/// The action in physical units after the action filters: the vehicle's velocity command in the
/// vehicle (yaw-only) frame, a yaw rate, and camera pitch/yaw setpoints in radians.
struct Command {
  Vec3 velocity = Vec3::Zero();  ///< m/s, vehicle frame
  double yaw_rate = 0.0;         ///< rad/s
  double camera_pitch = 0.0;     ///< rad, positive looks down
  double camera_yaw = 0.0;       ///< rad, positive looks left
  [[nodiscard]] std::array<double, 6> as_array() const {
    return {velocity.x(), velocity.y(), velocity.z(), yaw_rate, camera_pitch, camera_yaw};
  }
};

/// Per-env state a plugin asks the host to keep for it (motor states, sampled gains, filters).
/// The plugin object itself stays immutable, so one instance serves every env and thread.
struct PluginState {
  virtual ~PluginState();
};

/// A plugin's own state type from the handle the host passes back (what its make_state() made);
/// checked in debug builds, a plain cast in release ones.
template <class S>
S& state_as(PluginState& s) {
  assert(dynamic_cast<S*>(&s) != nullptr);
  return static_cast<S&>(s);
}
template <class S>
const S& state_as(const PluginState& s) {
  assert(dynamic_cast<const S*>(&s) != nullptr);
  return static_cast<const S&>(s);
}

}  // namespace apnav
