// apnav.controller.lee_velocity: geometric velocity controller (Lee, Leok & McClamroch 2010, as in
// Aerial Gym's LeeVelocityController). Velocity commands are in the vehicle (yaw-only) frame.
//
// a_cmd = K_v (R_psi v_cmd - v); F = m (a_cmd + g e_z); thrust = F . (R e_z);
// R_d from b3 = F/|F| and the current heading; Omega_d from the commanded yaw rate;
// tau = -K_R e_R - K_Omega e_Omega + Omega x J Omega (J from the URDF: the reference passes zeros).
#include <cmath>

#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct LeeVelocityConfig {
  std::array<double, 3> k_vel = {3.0, 3.0, 1.5};
  std::array<double, 3> k_rot = {1.725, 1.725, 0.325};
  std::array<double, 3> k_angvel = {0.45, 0.45, 0.0825};
  double randomization = 0.12;
  double max_yaw_rate = kPi / 3.0;
  bool gyroscopic_feedforward = true;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("k_vel", k_vel, "nominal velocity gains (1/s); the xy time constant is 1/k_vel", greater_than(0.0));
    a("k_rot", k_rot, "nominal attitude gains (N m/rad)", greater_than(0.0));
    a("k_angvel", k_angvel, "nominal body-rate gains (N m s/rad)", greater_than(0.0));
    a("randomization", randomization,
      "each gain is drawn per episode uniformly in nominal x (1 +- randomization); the paper uses 0.12",
      between(0.0, 0.9));
    a("max_yaw_rate", max_yaw_rate, "clamp on the desired body z rate (rad/s)", greater_than(0.0));
    a("gyroscopic_feedforward", gyroscopic_feedforward, "add Omega x J Omega with the URDF inertia");
  }
};

class LeeVelocityController final : public Controller {
 public:
  using Config = LeeVelocityConfig;
  explicit LeeVelocityController(const Config& c) : c_(c) {}

  struct State final : PluginState {
    Vec3 k_vel, k_rot, k_angvel;
  };

  void bind(const RobotModel& robot) override {
    mass_ = robot.mass();
    inertia_ = c_.gyroscopic_feedforward ? robot.inertia() : Mat3::Zero();
  }
  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(); }

  void reset(PluginState& ps, Rng& rng) const override {
    auto& s = state_as<State>(ps);
    const double r = c_.randomization;
    for (int k = 0; k < 3; ++k) {
      s.k_vel[k] = c_.k_vel[k] * rng.uniform(1.0 - r, 1.0 + r);
      s.k_rot[k] = c_.k_rot[k] * rng.uniform(1.0 - r, 1.0 + r);
      s.k_angvel[k] = c_.k_angvel[k] * rng.uniform(1.0 - r, 1.0 + r);
    }
  }

  Wrench compute(PluginState& ps, const VehicleState& v, const Command& cmd) const override {
    const auto& s = state_as<State>(ps);
    const Mat3 R = v.attitude.toRotationMatrix();
    const Vec3 euler = euler_from_quat(v.attitude);
    const double roll = euler.x(), pitch = euler.y(), yaw = euler.z();
    const double cy = std::cos(yaw), sy = std::sin(yaw);

    const Vec3 v_cmd_W(cy * cmd.velocity.x() - sy * cmd.velocity.y(), sy * cmd.velocity.x() + cy * cmd.velocity.y(),
                       cmd.velocity.z());
    const Vec3 a_cmd = s.k_vel.cwiseProduct(v_cmd_W - v.velocity);
    const Vec3 F = mass_ * (a_cmd + Vec3(0.0, 0.0, kGravity));
    Wrench out;
    out.force = Vec3(0.0, 0.0, F.dot(R.col(2)));

    const Vec3 b3 = F.normalized();
    const Vec3 c(cy, sy, 0.0);
    const Vec3 b2 = b3.cross(c).normalized();
    const Vec3 b1 = b2.cross(b3);
    Mat3 Rd;
    Rd.col(0) = b1;
    Rd.col(1) = b2;
    Rd.col(2) = b3;

    const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
    Vec3 omega_d(-sp * cmd.yaw_rate, sr * cp * cmd.yaw_rate, cr * cp * cmd.yaw_rate);
    omega_d.z() = std::clamp(omega_d.z(), -c_.max_yaw_rate, c_.max_yaw_rate);

    const Mat3 RtRd = R.transpose() * Rd;
    const Vec3 e_R = 0.5 * vee(Rd.transpose() * R - RtRd);
    const Vec3 e_w = v.body_rates - RtRd * omega_d;
    out.torque = -s.k_rot.cwiseProduct(e_R) - s.k_angvel.cwiseProduct(e_w) +
                 v.body_rates.cross(inertia_ * v.body_rates);
    return out;
  }

 private:
  Config c_;
  double mass_ = 1.0;
  Mat3 inertia_ = Mat3::Zero();
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::LeeVelocityController, "apnav.controller.lee_velocity",
             "geometric velocity + yaw-rate controller with per-episode gain randomisation")
