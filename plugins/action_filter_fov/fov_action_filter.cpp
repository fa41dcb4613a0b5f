// apnav.action_filter.fov: the +FOV variants (Static+FOV of Kulkarni et al. 2024). The commanded
// velocity is restricted to directions inside the camera's current frustum, a rectangular pyramid:
// expressed in the camera frame (camera yaw then pitch, from the measured gimbal angles; x along the
// optical axis), the direction's image-plane coordinates (y/x, z/x) are clamped to
// [-tan(hfov/2), tan(hfov/2)] x [-tan(vfov/2), tan(vfov/2)], directions at or behind the camera's
// plane first brought just in front of it; the speed is kept. Apply after apnav.action_filter.scale.
#include <cmath>

#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct FovConfig {
  double hfov_deg = 87.0;
  double vfov_deg = 56.2;
  double margin_deg = 0.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("hfov_deg", hfov_deg, "horizontal field of view (deg), the camera's", between(1.0, 360.0));
    a("vfov_deg", vfov_deg, "vertical field of view (deg); 56.2 for 240 x 135 at 87 deg", between(1.0, 180.0));
    a("margin_deg", margin_deg, "keep the direction this far inside the frustum's edges (deg)", at_least(0.0));
  }
  std::string validate() const {
    return (margin_deg * 2 < hfov_deg && margin_deg * 2 < vfov_deg) ? "" : "margin_deg leaves no field of view";
  }
};

class FovActionFilter final : public ActionFilter {
 public:
  using Config = FovConfig;
  explicit FovActionFilter(const Config& c)
      : tan_h_(std::tan(std::min(89.0, 0.5 * c.hfov_deg - c.margin_deg) * kPi / 180.0)),
        tan_v_(std::tan(std::min(89.0, 0.5 * c.vfov_deg - c.margin_deg) * kPi / 180.0)) {}

  void bind(const RobotModel& /*robot*/) override {}

  void apply(const ActionContext& ctx, std::span<const float> /*raw*/, Command& cmd) const override {
    const double speed = cmd.velocity.norm();
    if (speed < 1e-9) return;
    // Camera axes in the vehicle frame: yaw (outer) then pitch (inner, positive looks down).
    const Mat3 R = (Eigen::AngleAxisd(ctx.camera_yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(ctx.camera_pitch, Vec3::UnitY()))
                       .toRotationMatrix();
    const Vec3 vc = R.transpose() * cmd.velocity / speed;
    const double x = std::max(vc.x(), 1e-6);
    const double u = std::clamp(vc.y() / x, -tan_h_, tan_h_);
    const double w = std::clamp(vc.z() / x, -tan_v_, tan_v_);
    cmd.velocity = R * Vec3(1.0, u, w).normalized() * speed;
  }

 private:
  double tan_h_, tan_v_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::FovActionFilter, "apnav.action_filter.fov",
             "restricts the velocity command to directions inside the camera frustum (+FOV variants)")
