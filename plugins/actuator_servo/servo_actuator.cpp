// apnav.actuator.servo: the paper's camera servos. Per axis, forward Euler on a first-order lag:
//   angle += dt * clamp((sat(setpoint) - angle) / tau, -rate_limit, rate_limit),
// then the angle is kept within the URDF joint limits. tau is drawn per episode in `time_constant`
// or given by the measured 10-90 % rise time (tau = t_r / 2.2). mode: static fixes the camera.
#include <algorithm>
#include <cmath>
#include <optional>

#include "apnav/error.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct ServoConfig {
  std::string mode = "active";
  std::string pitch_joint = "camera_pitch_joint";
  std::string yaw_joint = "camera_yaw_joint";
  std::array<double, 2> time_constant = {0.2, 0.3};
  std::optional<double> rise_time;
  double rate_limit = 2.0 * kPi / 3.0;
  double initial_angle_noise_deg = 5.0;
  double static_pitch = 0.0;
  double static_yaw = 0.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("mode", mode, "active: the policy moves the camera; static: fixed at static_pitch/static_yaw",
      one_of({"active", "static"}));
    a("pitch_joint", pitch_joint, "URDF joint of the tilt axis (its limits bound the angle)");
    a("yaw_joint", yaw_joint, "URDF joint of the pan axis");
    a("time_constant", time_constant, "[min, max] servo time constant tau (s), drawn per episode (the reference: 0.2-0.3)",
      greater_than(0.0));
    a("rise_time", rise_time, "10-90 % rise time t_r (s) measured on the servo; if set, tau = t_r / 2.2 for both axes",
      greater_than(0.0));
    a("rate_limit", rate_limit, "largest angular rate (rad/s); 0 = none (the reference: 120 deg/s)", at_least(0.0));
    a("initial_angle_noise_deg", initial_angle_noise_deg, "initial angles drawn in +-value (deg) per episode",
      at_least(0.0));
    a("static_pitch", static_pitch, "fixed pitch in static mode (rad)");
    a("static_yaw", static_yaw, "fixed yaw in static mode (rad)");
  }
  std::string validate() const {
    if (time_constant[0] > time_constant[1]) return "time_constant: min exceeds max";
    return {};
  }
};

class ServoActuator final : public CameraActuator {
 public:
  using Config = ServoConfig;
  explicit ServoActuator(const Config& c) : c_(c), static_(c.mode == "static") {}

  struct State final : PluginState {
    double tau_pitch = 0.25, tau_yaw = 0.25;
  };

  void bind(const RobotModel& robot) override {
    const JointInfo& p = robot.joint(c_.pitch_joint);
    const JointInfo& y = robot.joint(c_.yaw_joint);
    for (const JointInfo* j : {&p, &y})
      if (!j->limited)
        throw ModelError(robot.source() + ": joint '" + j->name + "' needs a <limit> for the camera servo");
    pitch_lo_ = p.lower;
    pitch_hi_ = p.upper;
    yaw_lo_ = y.lower;
    yaw_hi_ = y.upper;
    if (static_ && (c_.static_pitch < pitch_lo_ || c_.static_pitch > pitch_hi_ || c_.static_yaw < yaw_lo_ ||
                    c_.static_yaw > yaw_hi_))
      throw ConfigError("camera_actuator: static_pitch/static_yaw lie outside the joint limits of " + robot.source());
  }
  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(); }

  void reset(PluginState& ps, GimbalState& g, Rng& rng) const override {
    auto& s = state_as<State>(ps);
    if (c_.rise_time) {
      s.tau_pitch = s.tau_yaw = *c_.rise_time / 2.2;
    } else {
      s.tau_pitch = rng.uniform(c_.time_constant[0], c_.time_constant[1]);
      s.tau_yaw = rng.uniform(c_.time_constant[0], c_.time_constant[1]);
    }
    if (static_) {
      g.pitch = c_.static_pitch;
      g.yaw = c_.static_yaw;
      return;
    }
    const double n = c_.initial_angle_noise_deg * kPi / 180.0;
    g.pitch = std::clamp(rng.uniform(-n, n), pitch_lo_, pitch_hi_);
    g.yaw = std::clamp(rng.uniform(-n, n), yaw_lo_, yaw_hi_);
  }

  void step(PluginState& ps, GimbalState& g, double pitch_sp, double yaw_sp, double dt) const override {
    if (static_) return;
    const auto& s = state_as<State>(ps);
    g.pitch = axis(g.pitch, pitch_sp, s.tau_pitch, pitch_lo_, pitch_hi_, dt);
    g.yaw = axis(g.yaw, yaw_sp, s.tau_yaw, yaw_lo_, yaw_hi_, dt);
  }

 private:
  double axis(double angle, double setpoint, double tau, double lo, double hi, double dt) const {
    double rate = (std::clamp(setpoint, lo, hi) - angle) / tau;
    if (c_.rate_limit > 0.0) rate = std::clamp(rate, -c_.rate_limit, c_.rate_limit);
    return std::clamp(angle + rate * dt, lo, hi);
  }
  Config c_;
  bool static_;
  double pitch_lo_ = 0, pitch_hi_ = 0, yaw_lo_ = 0, yaw_hi_ = 0;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ServoActuator, "apnav.actuator.servo",
             "first-order camera servos with saturation and rate limit (the paper's model); static mode")
