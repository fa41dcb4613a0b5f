// apnav.mapping.local_map: the robot's own map (the paper's section III-A). Each depth frame is
// integrated, with the odometry pose, into a rolling voxel map around the robot (rays up to
// max_range; free up to the hit, occupied at the hit, never-seen voxels unknown), and the 21^3
// ego-centric grid is extracted in the vehicle frame (yaw-aligned, level) or, as in the reference,
// the body frame. Odometry is the true pose with a slowly drifting offset (a random walk), so the
// map is locally consistent but not globally.
#include <cmath>

#include "apnav/mapping/voxel_map.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct OdometryDriftConfig {
  double position_walk = 0.002;
  double yaw_walk = 0.001;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("position_walk", position_walk, "odometry position random walk: sigma per control step per axis (m)", at_least(0.0));
    a("yaw_walk", yaw_walk, "odometry yaw random walk: sigma per control step (rad)", at_least(0.0));
  }
};

struct LocalMapConfig {
  RayIntegrationSettings rays;
  std::string grid_frame = "vehicle";
  int region_log2 = 6;
  OdometryDriftConfig odometry_drift;
  template <class A>
  void describe(A& a) {
    using namespace config;
    rays.describe(a);  // resolution (the local grid's too), max_range, merge_run, pixel_stride
    a("grid_frame", grid_frame, "vehicle: yaw-aligned, level (the paper); body: full attitude (the reference)",
      one_of({"vehicle", "body"}));
    a("region_log2", region_log2, "the rolling map is 2^n voxels per side", between(5, 8));
    a("odometry_drift", odometry_drift, "drift of the odometry the map is built with");
  }
  std::string validate() const {
    if (auto err = rays.validate(); !err.empty()) return err;
    if (rays.max_range / rays.resolution >= (1 << region_log2) / 2)
      return "the rolling region (2^region_log2 cells) is too small for max_range";
    return {};
  }
};

class LocalMap final : public Mapper {
 public:
  using Config = LocalMapConfig;
  explicit LocalMap(const Config& c) : c_(c), body_(c.grid_frame == "body") {}

  struct State final : PluginState {
    explicit State(const Config& c) : map(c.rays.resolution, c.region_log2) { map.set_max_ray_cells(c.rays.ray_cells()); }
    RollingVoxelMap map;
    RayBundle rays;
    Vec3 drift_p = Vec3::Zero();
    double drift_yaw = 0.0;
  };

  void bind(const RobotModel& /*robot*/) override {}
  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(c_); }

  void reset(PluginState& ps, const MappingContext& /*ctx*/, Rng& /*rng*/) const override {
    auto& s = state_as<State>(ps);
    s.map.reset();
    s.drift_p.setZero();
    s.drift_yaw = 0.0;
  }

  PerceptionProducts writes() const override { return perception_product::kLocalGrid | perception_product::kOwnMap; }

  // The drift draws from the sensors' stream: left out, the map still draws its drift's numbers
  // (and throws them away), so that the depth noise of later frames is the same either way.
  void skip(const MappingContext& ctx, Rng& rng) const override {
    Vec3 p = Vec3::Zero();
    double yaw = 0.0;
    walk_drift(p, yaw, ctx, rng);
  }

  void update(PluginState& ps, const MappingContext& ctx, Perception& io, Rng& rng) const override {
    auto& s = state_as<State>(ps);
    walk_drift(s.drift_p, s.drift_yaw, ctx, rng);
    // Odometry = drift * truth (a world-frame offset).
    Pose drift = Pose::Identity();
    drift.linear() = Eigen::AngleAxisd(s.drift_yaw, Vec3::UnitZ()).toRotationMatrix();
    drift.translation() = s.drift_p;
    const Pose T_W_B = drift * ctx.vehicle->pose();
    const Pose T_W_C = drift * io.depth.T_W_C;

    s.map.recenter(T_W_B.translation());
    // By projection the free space comes from the frame itself and only the rays' hits are read.
    rays_from_depth(io.depth, T_W_C, static_cast<float>(c_.rays.max_range), s.rays, c_.rays.pixel_stride,
                    c_.rays.projected());
    if (c_.rays.projected()) s.map.integrate_projected(s.rays, io.depth, T_W_C, static_cast<float>(c_.rays.max_range));
    else s.map.integrate(s.rays, c_.rays.merge_run, c_.rays.ray_subset());
    if (body_) {
      s.map.extract_rotated(T_W_B.translation(), T_W_B.linear(), io.local_grid);
      io.local_grid_attitude = Quat(T_W_B.linear());
    } else {
      const double yaw = yaw_of(Quat(T_W_B.linear()));
      s.map.extract_yaw_aligned(T_W_B.translation(), yaw, io.local_grid);
      io.local_grid_attitude = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
    }
    io.has_local_grid = true;
    io.local_grid_resolution = c_.rays.resolution;
    io.own_map = &s.map;
  }

 private:
  void walk_drift(Vec3& drift_p, double& drift_yaw, const MappingContext& ctx, Rng& rng) const {
    const auto& d = c_.odometry_drift;
    // On a robot the odometry has its own error; the simulated drift is for simulation only.
    if (ctx.measured_odometry) return;
    if (d.position_walk > 0)
      for (int k = 0; k < 3; ++k) drift_p[k] += rng.normal(0.0, d.position_walk);
    if (d.yaw_walk > 0) drift_yaw += rng.normal(0.0, d.yaw_walk);
  }

  Config c_;
  bool body_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::LocalMap, "apnav.mapping.local_map",
             "the robot's rolling occupancy map from depth + odometry, and its ego-centric 21^3 grid")
