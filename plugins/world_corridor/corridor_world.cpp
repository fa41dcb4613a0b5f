// apnav.world.corridor: the paper's training and evaluation worlds. A box-shaped corridor whose
// bounds are drawn per episode (length 10-12 m, width 5-8 m, height 4-6 m with the defaults), six
// walls (the ceiling optional), N box obstacles of the reference's four shapes at random positions
// and orientations, optional thin panels, a start near one end and a goal near the other.
// Positions are given as ratios of the current bounds, as in the reference implementation.
#include <fmt/format.h>

#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct RatioBox {
  std::array<double, 3> min = {0.0, 0.0, 0.0};
  std::array<double, 3> max = {1.0, 1.0, 1.0};
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("min", min, "lowest ratio per axis", between(0.0, 1.0));
    a("max", max, "highest ratio per axis", between(0.0, 1.0));
  }
  std::string validate() const {
    for (int k = 0; k < 3; ++k)
      if (min[k] > max[k]) return fmt::format("min[{}] = {} exceeds max[{}] = {}", k, min[k], k, max[k]);
    return {};
  }
  Vec3 sample(Rng& rng, const Eigen::AlignedBox3d& b) const {
    Vec3 p;
    for (int k = 0; k < 3; ++k) p[k] = b.min()[k] + rng.uniform(min[k], max[k]) * (b.max()[k] - b.min()[k]);
    return p;
  }
};

struct CorridorConfig {
  std::array<double, 3> lower_min = {-6.0, -4.0, -3.0};
  std::array<double, 3> lower_max = {-5.0, -2.5, -2.0};
  std::array<double, 3> upper_min = {5.0, 2.5, 2.0};
  std::array<double, 3> upper_max = {6.0, 4.0, 3.0};
  bool ceiling = false;
  double wall_thickness = 0.2;
  double wall_size = 20.0;
  int num_obstacles = 30;
  std::vector<std::array<double, 3>> obstacle_shapes = {
      {0.1, 0.5, 0.5}, {0.1, 1.0, 1.0}, {0.1, 0.1, 2.0}, {0.4, 0.4, 0.4}};
  RatioBox obstacle_region{{0.3, 0.05, 0.05}, {0.8, 0.9, 0.9}};
  int num_panels = 0;
  std::array<double, 3> panel_size = {0.1, 1.2, 3.0};
  RatioBox panel_region{{0.3, 0.05, 0.05}, {0.8, 0.95, 0.95}};
  double panel_max_yaw = kPi / 3.0;
  RatioBox start_region{{0.1, 0.15, 0.15}, {0.2, 0.85, 0.85}};
  std::array<double, 2> start_yaw = {-kPi / 2.0, kPi / 2.0};
  RatioBox goal_region{{0.90, 0.1, 0.1}, {0.94, 0.9, 0.9}};
  double start_clearance = 0.0;

  template <class A>
  void describe(A& a) {
    using namespace config;
    a("lower_min", lower_min, "lowest corner of the bounds: per-axis minimum (m)");
    a("lower_max", lower_max, "lowest corner of the bounds: per-axis maximum (m)");
    a("upper_min", upper_min, "highest corner of the bounds: per-axis minimum (m)");
    a("upper_max", upper_max, "highest corner of the bounds: per-axis maximum (m)");
    a("ceiling", ceiling, "close the top (training) or leave it open (the paper's evaluation)");
    a("wall_thickness", wall_thickness, "wall slab thickness (m); the inner face is half of it inside the bounds",
      greater_than(0.0));
    a("wall_size", wall_size, "side of the square wall slabs (m)", greater_than(0.0));
    a("num_obstacles", num_obstacles, "box obstacles per episode", between(0, 10000));
    a("obstacle_shapes", obstacle_shapes, "box sizes (m) drawn uniformly for each obstacle");
    a("obstacle_region", obstacle_region, "obstacle centres, as ratios of the bounds");
    a("num_panels", num_panels, "thin upright panels per episode (3 in the reference's training world)",
      between(0, 1000));
    a("panel_size", panel_size, "panel box size (m)", greater_than(0.0));
    a("panel_region", panel_region, "panel centres, as ratios of the bounds");
    a("panel_max_yaw", panel_max_yaw, "panels are rotated about z by U(-value, value) (rad)", at_least(0.0));
    a("start_region", start_region, "start position, as ratios of the bounds");
    a("start_yaw", start_yaw, "[min, max] initial yaw (rad)");
    a("goal_region", goal_region, "goal position, as ratios of the bounds");
    a("start_clearance", start_clearance,
      "obstacles whose bounding box comes nearer than this to the start or goal are drawn again (m); 0 = "
      "no check, as in the reference",
      at_least(0.0));
  }
  std::string validate() const {
    for (int k = 0; k < 3; ++k) {
      if (lower_min[k] > lower_max[k]) return fmt::format("lower_min[{0}] exceeds lower_max[{0}]", k);
      if (upper_min[k] > upper_max[k]) return fmt::format("upper_min[{0}] exceeds upper_max[{0}]", k);
      if (lower_max[k] >= upper_min[k]) return fmt::format("lower_max[{0}] must be below upper_min[{0}]", k);
    }
    if (num_obstacles > 0 && obstacle_shapes.empty()) return "obstacle_shapes is empty but num_obstacles > 0";
    for (const auto& s : obstacle_shapes)
      if (!(s[0] > 0 && s[1] > 0 && s[2] > 0)) return "obstacle_shapes: every size must be > 0";
    if (start_yaw[0] > start_yaw[1]) return "start_yaw: min exceeds max";
    return {};
  }
};

class CorridorWorld final : public WorldGenerator {
 public:
  using Config = CorridorConfig;
  explicit CorridorWorld(const Config& c) : c_(c) {}

  bool varies_per_episode() const override { return true; }

  void generate(Rng& rng, World& world, EpisodeLayout& layout) const override {
    world.clear();
    Vec3 lo, hi;
    for (int k = 0; k < 3; ++k) {
      lo[k] = rng.uniform(c_.lower_min[k], c_.lower_max[k]);
      hi[k] = rng.uniform(c_.upper_min[k], c_.upper_max[k]);
    }
    const Eigen::AlignedBox3d bounds(lo, hi);
    // Walls: slabs centred on each face of the bounds, so the inner surface is t/2 inside.
    const double s = c_.wall_size, t = c_.wall_thickness;
    const Vec3 mid = bounds.center();
    auto wall = [&](const Vec3& center, const Vec3& size) {
      WorldObject o;
      o.shape = WorldObject::Shape::kBox;
      o.size = size;
      o.T_W_O = Pose::Identity();
      o.T_W_O.translation() = center;
      o.cls = ObjectClass::kWall;
      world.add(o);
    };
    wall({lo.x(), mid.y(), mid.z()}, {t, s, s});
    wall({hi.x(), mid.y(), mid.z()}, {t, s, s});
    wall({mid.x(), lo.y(), mid.z()}, {s, t, s});
    wall({mid.x(), hi.y(), mid.z()}, {s, t, s});
    wall({mid.x(), mid.y(), lo.z()}, {s, s, t});
    if (c_.ceiling) wall({mid.x(), mid.y(), hi.z()}, {s, s, t});

    layout.bounds = Eigen::AlignedBox3d(lo + Vec3::Constant(0.5 * t), hi - Vec3::Constant(0.5 * t));
    layout.start = c_.start_region.sample(rng, bounds);
    layout.goal = c_.goal_region.sample(rng, bounds);
    layout.start_yaw = rng.uniform(c_.start_yaw[0], c_.start_yaw[1]);

    auto place = [&](const Vec3& size, const RatioBox& region, bool full_rotation, ObjectClass cls) {
      WorldObject o;
      o.shape = WorldObject::Shape::kBox;
      o.size = size;
      o.cls = cls;
      // Bounded re-draws keep generation deterministic and finite even in impossible settings.
      for (int attempt = 0; attempt < 100; ++attempt) {
        const Vec3 p = region.sample(rng, bounds);
        const Quat q = full_rotation ? quat_from_euler(rng.uniform(-kPi, kPi), rng.uniform(-kPi, kPi), rng.uniform(-kPi, kPi))
                                     : quat_from_euler(0.0, 0.0, rng.uniform(-c_.panel_max_yaw, c_.panel_max_yaw));
        o.T_W_O = Pose::Identity();
        o.T_W_O.linear() = q.toRotationMatrix();
        o.T_W_O.translation() = p;
        if (c_.start_clearance <= 0.0) break;
        const auto b = o.world_bounds();
        if (b.exteriorDistance(layout.start) >= c_.start_clearance && b.exteriorDistance(layout.goal) >= c_.start_clearance)
          break;
      }
      world.add(o);
    };
    for (int i = 0; i < c_.num_panels; ++i)
      place(Vec3(c_.panel_size[0], c_.panel_size[1], c_.panel_size[2]), c_.panel_region, false, ObjectClass::kPanel);
    for (int i = 0; i < c_.num_obstacles; ++i) {
      const auto& sz = c_.obstacle_shapes[rng.below(c_.obstacle_shapes.size())];
      place(Vec3(sz[0], sz[1], sz[2]), c_.obstacle_region, true, ObjectClass::kObstacle);
    }
  }

 private:
  Config c_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::CorridorWorld, "apnav.world.corridor",
             "procedural corridor with walls, random box obstacles and panels (the paper's worlds)")
