// apnav.sensor.depth_camera: a pinhole depth camera on the pan-tilt gimbal, ray cast with Embree.
//
// Camera pose: T_W_C = T_W_B * (the URDF chain from base_link to the optical frame, with the pitch
// and yaw joints at the gimbal angles and the mount perturbed per episode). Pixel (u, v) looks along
// ((u + 0.5 - cx) / f, (v + 0.5 - cy) / f, 1) in the optical frame; with that unnormalised
// direction Embree's hit distance is the planar depth. Rays go in 4 x 4 tiles through Embree's
// 16-wide packet traversal. Noise: depth-dependent Gaussian sigma(z) = s0 + s1 z + s2 z^2
// (s2 = 1.425e-3 per metre, Khoshelham & Elberink 2012) and pixel dropout.
#include <cmath>
#include <limits>

#include "apnav/error.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct DepthNoiseConfig {
  double sigma_constant = 0.0;
  double sigma_linear = 0.0;
  double sigma_quadratic = 1.425e-3;
  double dropout = 0.01;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("sigma_constant", sigma_constant, "sigma(z) = sigma_constant + sigma_linear z + sigma_quadratic z^2 (m)", at_least(0.0));
    a("sigma_linear", sigma_linear, "see sigma_constant (m/m)", at_least(0.0));
    a("sigma_quadratic", sigma_quadratic, "see sigma_constant (1/m); Khoshelham & Elberink: 1.425e-3", at_least(0.0));
    a("dropout", dropout, "probability that a pixel returns nothing (invalid)", between(0.0, 1.0));
  }
};

struct DepthCameraConfig {
  int width = 240;
  int height = 135;
  double hfov_deg = 87.0;
  double min_range = 0.2;
  double max_range = 10.0;
  std::string optical_frame = "camera_optical_frame";
  std::string pitch_joint = "camera_pitch_joint";
  std::string yaw_joint = "camera_yaw_joint";
  double mount_position_noise = 0.05;
  double mount_rotation_noise_deg = 5.0;
  bool noise = true;
  DepthNoiseConfig noise_model;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("width", width, "image width (pixels)", between(1, 4096));
    a("height", height, "image height (pixels)", between(1, 4096));
    a("hfov_deg", hfov_deg, "horizontal field of view (deg); square pixels", between(1.0, 179.0));
    a("min_range", min_range, "nearer returns are invalid (m)", at_least(0.0));
    a("max_range", max_range, "farther returns count as no return (m)", greater_than(0.0));
    a("optical_frame", optical_frame, "URDF link of the optical frame (x right, y down, z forward)");
    a("pitch_joint", pitch_joint, "URDF joint set to the gimbal pitch ('' for none)");
    a("yaw_joint", yaw_joint, "URDF joint set to the gimbal yaw ('' for none)");
    a("mount_position_noise", mount_position_noise, "mount offset drawn per episode in +-value per axis (m)", at_least(0.0));
    a("mount_rotation_noise_deg", mount_rotation_noise_deg, "mount rotation drawn per episode in +-value per axis (deg)",
      at_least(0.0));
    a("noise", noise, "apply noise_model (depth noise and dropout)");
    a("noise_model", noise_model, "depth noise and dropout");
  }
  std::string validate() const { return min_range < max_range ? "" : "min_range must be below max_range"; }
};

class DepthCamera final : public Sensor {
 public:
  using Config = DepthCameraConfig;
  explicit DepthCamera(const Config& c) : c_(c) {
    f_ = static_cast<float>(0.5 * c.width / std::tan(0.5 * c.hfov_deg * kPi / 180.0));
    cx_ = 0.5f * static_cast<float>(c.width);
    cy_ = 0.5f * static_cast<float>(c.height);
    // Directions of every pixel in the optical frame, in tile order (4 x 4 tiles, row-major).
    tiles_x_ = (c.width + 3) / 4;
    tiles_y_ = (c.height + 3) / 4;
    for (int ty = 0; ty < tiles_y_; ++ty)
      for (int tx = 0; tx < tiles_x_; ++tx)
        for (int l = 0; l < 16; ++l) {
          const int u = tx * 4 + (l & 3), v = ty * 4 + (l >> 2);
          const bool ok = u < c.width && v < c.height;
          lanes_.push_back(ok ? v * c.width + u : -1);
          dirs_.emplace_back((static_cast<float>(u) + 0.5f - cx_) / f_, (static_cast<float>(v) + 0.5f - cy_) / f_, 1.0f);
        }
  }

  struct State final : PluginState {
    Pose mount_delta = Pose::Identity();
  };

  void bind(const RobotModel& robot) override {
    chain_.clear();
    for (const JointInfo* j : robot.chain_to(c_.optical_frame)) {
      Link l{j->T_parent_joint, j->axis, 0};
      if (!c_.pitch_joint.empty() && j->name == c_.pitch_joint) l.role = 1;
      if (!c_.yaw_joint.empty() && j->name == c_.yaw_joint) l.role = 2;
      if (l.role == 0 && j->type != "fixed")
        throw ModelError(robot.source() + ": joint '" + j->name + "' on the way to '" + c_.optical_frame +
                         "' is neither fixed nor the camera's pitch or yaw joint");
      chain_.push_back(l);
    }
    if (chain_.empty()) (void)robot.link(c_.optical_frame);  // throws when the frame does not exist
    for (const auto& [name, role] : {std::pair{c_.pitch_joint, 1}, std::pair{c_.yaw_joint, 2}}) {
      if (name.empty()) continue;
      bool found = false;
      for (const auto& l : chain_) found = found || l.role == role;
      if (!found)
        throw ModelError(robot.source() + ": joint '" + name + "' is not on the chain from the base to '" +
                         c_.optical_frame + "'");
    }
  }

  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(); }

  void reset(PluginState& ps, Rng& rng) const override {
    auto& s = state_as<State>(ps);
    const double p = c_.mount_position_noise, r = c_.mount_rotation_noise_deg * kPi / 180.0;
    s.mount_delta = Pose::Identity();
    s.mount_delta.translation() = Vec3(rng.uniform(-p, p), rng.uniform(-p, p), rng.uniform(-p, p));
    s.mount_delta.linear() = quat_from_euler(rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-r, r)).toRotationMatrix();
  }

  /// Optical frame in the body frame for the given gimbal angles and mount perturbation.
  Pose body_to_optical(const GimbalState& g, const Pose& mount_delta) const {
    Pose T = Pose::Identity();
    for (std::size_t i = 0; i < chain_.size(); ++i) {
      const Link& l = chain_[i];
      T = T * l.origin;
      if (i == 0) T = T * mount_delta;  // the mount: the first joint of the chain
      if (l.role == 1) T = T * Eigen::AngleAxisd(g.pitch, l.axis);
      if (l.role == 2) T = T * Eigen::AngleAxisd(g.yaw, l.axis);
    }
    return T;
  }

  /// Size, intrinsics and ranges of the frame, and its pose for `vehicle`, `gimbal` and `mount`.
  void fill_frame(const VehicleState& vehicle, const GimbalState& gimbal, const Pose& mount, DepthFrame& f) const {
    f.width = c_.width;
    f.height = c_.height;
    f.fx = f.fy = f_;
    f.cx = cx_;
    f.cy = cy_;
    f.min_range = static_cast<float>(c_.min_range);
    f.max_range = static_cast<float>(c_.max_range);
    f.T_W_C = vehicle.pose() * body_to_optical(gimbal, mount);
  }

  bool describe_frame(const VehicleState& vehicle, const GimbalState& gimbal, DepthFrame& out) const override {
    fill_frame(vehicle, gimbal, Pose::Identity(), out);
    return true;
  }

  void render(PluginState& ps, const SensorContext& ctx, Perception& out, Rng& rng) const override {
    const auto& s = state_as<State>(ps);
    DepthFrame& f = out.depth;
    fill_frame(*ctx.vehicle, *ctx.gimbal, s.mount_delta, f);
    f.metres.resize(static_cast<std::size_t>(c_.width) * static_cast<std::size_t>(c_.height));

    const Eigen::Matrix3f R = f.T_W_C.linear().cast<float>();
    const Eigen::Vector3f o = f.T_W_C.translation().cast<float>();
    const RayScene& scene = ctx.world->ray_scene();
    const float far = static_cast<float>(c_.max_range), near = static_cast<float>(c_.min_range);
    RayPacket16 pk;
    alignas(64) float t[16];
    for (std::size_t tile = 0; tile < lanes_.size() / 16; ++tile) {
      for (int l = 0; l < 16; ++l) {
        const std::size_t i = tile * 16 + static_cast<std::size_t>(l);
        pk.set(l, o, R * dirs_[i], far, lanes_[i] >= 0);
      }
      scene.intersect16(pk, t);
      for (int l = 0; l < 16; ++l) {
        const int px = lanes_[tile * 16 + static_cast<std::size_t>(l)];
        if (px < 0) continue;
        f.metres[static_cast<std::size_t>(px)] = t[l];
      }
    }
    // Sensor effects, in pixel order so the random stream does not depend on the tiling.
    const bool noisy = c_.noise;
    const auto& nm = c_.noise_model;
    constexpr float nan = std::numeric_limits<float>::quiet_NaN();
    for (float& z : f.metres) {
      if (noisy && std::isfinite(z)) {
        const float sigma = static_cast<float>(nm.sigma_constant + (nm.sigma_linear + nm.sigma_quadratic * z) * z);
        z += sigma * rng.normal_fast();
      }
      if (noisy && nm.dropout > 0.0 && rng.uniform() < nm.dropout) z = nan;
      else if (z < near) z = nan;
      else if (z > far) z = std::numeric_limits<float>::infinity();
    }
  }

 private:
  struct Link {
    Pose origin;
    Vec3 axis;
    int role;  // 0 fixed, 1 pitch, 2 yaw
  };
  Config c_;
  float f_, cx_, cy_;
  int tiles_x_, tiles_y_;
  std::vector<int> lanes_;               // pixel index per lane, -1 for padding lanes
  std::vector<Eigen::Vector3f> dirs_;    // optical-frame direction per lane
  std::vector<Link> chain_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::DepthCamera, "apnav.sensor.depth_camera",
             "pan-tilt depth camera ray cast with Embree packets; depth noise and dropout")
