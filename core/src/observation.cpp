#include "apnav/sim/observation.hpp"

#include <algorithm>

namespace apnav {

std::vector<ObservationField> observation_layout(int latent_dim) {
  return {
      {"goal_direction", 3, "unit vector to the goal, vehicle frame (from the noisy position)"},
      {"goal_distance", 1, "distance to the goal (m)"},
      {"roll", 1, "roll (rad)"},
      {"pitch", 1, "pitch (rad)"},
      {"linear_velocity", 3, "body-frame linear velocity (m/s, noisy)"},
      {"angular_velocity", 3, "body-frame angular velocity (rad/s)"},
      {"camera_pitch", 1, "measured camera pitch (rad, positive looks down)"},
      {"camera_yaw", 1, "measured camera yaw (rad, positive looks left)"},
      {"previous_action", 6, "previous action in physical units: vx, vy, vz (m/s), yaw rate (rad/s), camera pitch and yaw setpoints (rad)"},
      {"depth_latent", latent_dim, "the encoder plugin's latent of the current depth frame"},
  };
}

void assemble_state(const VehicleState& v, const Vec3& goal, const GimbalState& gimbal,
                    const std::array<double, 6>& prev, std::span<const float> latent, const ObservationNoise& noise,
                    float* out) {
  const bool noisy = noise.settings != nullptr && noise.rng != nullptr;
  const auto draw = [&](double amplitude) {
    return noisy && amplitude > 0 ? noise.rng->uniform(-amplitude, amplitude) : 0.0;
  };
  const double pn = noisy ? noise.settings->position_noise : 0.0;
  const double vn = noisy ? noise.settings->velocity_noise : 0.0;
  const double an = noisy ? noise.settings->attitude_noise : 0.0;
  // Goal in the vehicle frame, from a noisy position.
  Vec3 p = v.position;
  for (int k = 0; k < 3; ++k) p[k] += draw(pn);
  const Vec3 to_goal = vehicle_quat(v.attitude).inverse() * (goal - p);
  const double dist = to_goal.norm();
  const Vec3 unit = dist > 1e-9 ? Vec3(to_goal / dist) : Vec3::Zero();
  const Vec3 euler = euler_from_quat(v.attitude);
  const Mat3 Rt = v.attitude.toRotationMatrix().transpose();
  Vec3 vb = Rt * v.velocity;
  for (int k = 0; k < 3; ++k) vb[k] += draw(vn);
  const double roll = euler.x() + draw(an);
  const double pitch = euler.y() + draw(an);
  const float state[kStateBaseDim] = {
      float(unit.x()), float(unit.y()), float(unit.z()), float(dist), float(roll), float(pitch),
      float(vb.x()), float(vb.y()), float(vb.z()),
      float(v.body_rates.x()), float(v.body_rates.y()), float(v.body_rates.z()),
      float(gimbal.pitch), float(gimbal.yaw),
      float(prev[0]), float(prev[1]), float(prev[2]), float(prev[3]), float(prev[4]), float(prev[5])};
  std::copy(state, state + kStateBaseDim, out);
  std::copy(latent.begin(), latent.end(), out + kStateBaseDim);
}

}  // namespace apnav
