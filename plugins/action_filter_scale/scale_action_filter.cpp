// apnav.action_filter.scale: the paper's action transformation. Raw actions are clamped to [-1, 1];
// the velocity part is scaled by max_speed and its norm clamped to max_speed; the yaw rate is scaled
// by max_yaw_rate; camera setpoints are scaled to the URDF limits of the camera joints (a = +1 gives
// the upper limit, a = -1 the lower one).
#include <algorithm>
#include <cmath>

#include "apnav/error.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct ScaleConfig {
  double max_speed = 1.0;
  double max_yaw_rate = 1.0;
  std::string camera_pitch_joint = "camera_pitch_joint";
  std::string camera_yaw_joint = "camera_yaw_joint";
  bool camera = true;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("max_speed", max_speed, "linear speed at |a| = 1; the velocity norm is clamped to it (m/s)", greater_than(0.0));
    a("max_yaw_rate", max_yaw_rate, "yaw rate at a = 1 (rad/s)", greater_than(0.0));
    a("camera", camera, "map actions 4-5 to camera setpoints; false keeps the setpoints at zero");
    a("camera_pitch_joint", camera_pitch_joint, "URDF joint whose limits bound the pitch setpoint");
    a("camera_yaw_joint", camera_yaw_joint, "URDF joint whose limits bound the yaw setpoint");
  }
};

class ScaleActionFilter final : public ActionFilter {
 public:
  using Config = ScaleConfig;
  explicit ScaleActionFilter(const Config& c) : c_(c) {}

  void bind(const RobotModel& robot) override {
    if (!c_.camera) return;
    const JointInfo& p = robot.joint(c_.camera_pitch_joint);
    const JointInfo& y = robot.joint(c_.camera_yaw_joint);
    if (!p.limited || !y.limited)
      throw ModelError(robot.source() + ": camera joints '" + p.name + "' and '" + y.name +
                       "' need <limit> elements to scale camera setpoints");
    pitch_lo_ = p.lower;
    pitch_hi_ = p.upper;
    yaw_lo_ = y.lower;
    yaw_hi_ = y.upper;
  }

  void apply(const ActionContext& /*ctx*/, std::span<const float> raw, Command& cmd) const override {
    double a[6];
    for (int k = 0; k < 6; ++k) a[k] = std::clamp(static_cast<double>(raw[static_cast<std::size_t>(k)]), -1.0, 1.0);
    Vec3 v(a[0], a[1], a[2]);
    v *= c_.max_speed;
    const double n = v.norm();
    if (n > c_.max_speed) v *= c_.max_speed / n;
    cmd.velocity = v;
    cmd.yaw_rate = a[3] * c_.max_yaw_rate;
    cmd.camera_pitch = c_.camera ? (a[4] >= 0 ? a[4] * pitch_hi_ : -a[4] * pitch_lo_) : 0.0;
    cmd.camera_yaw = c_.camera ? (a[5] >= 0 ? a[5] * yaw_hi_ : -a[5] * yaw_lo_) : 0.0;
  }

 private:
  Config c_;
  double pitch_lo_ = 0, pitch_hi_ = 0, yaw_lo_ = 0, yaw_hi_ = 0;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ScaleActionFilter, "apnav.action_filter.scale",
             "raw [-1, 1] actions to m/s, rad/s and camera setpoints within the joint limits")
