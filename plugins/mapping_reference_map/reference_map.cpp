// apnav.mapping.reference_map: the authors' privileged map over their fixed box (reference doc
// 4.1-4.4; core/include/apnav/mapping/reference_map.hpp says exactly what it marks). Outputs per
// step: the grid points that became known and the known share of the box
// (Perception::exploration_reference), the authors' exploration measure and the n_t of
// `apnav.reward.info_gain` with `map: reference`. Cast from the true camera pose, like
// apnav.mapping.ground_truth.
#include <fmt/format.h>

#include "apnav/error.hpp"
#include "apnav/mapping/reference_map.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct ReferenceMapConfig {
  std::array<double, 3> box_min = {-6.0, -4.0, -3.0};
  std::array<double, 3> box_max = {6.0, 4.0, 3.0};
  std::array<int, 3> points = {121, 81, 61};
  std::string box = "auto";
  double spacing = 0.1;
  double free_range = 5.0;
  double hit_range = 10.0;
  double no_hit_distance = 1000.0;
  int samples = 101;
  int pixel_stride = 1;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("box_min", box_min, "lowest corner of the box (m); the authors' [-6, -4, -3]");
    a("box_max", box_max, "highest corner of the box (m); the authors' [6, 4, 3]");
    a("points", points, "grid points per axis, corners included (the authors' 121 x 81 x 61: 0.1 m apart)");
    a("box", box,
      "fixed: box_min/box_max with `points`; world: the world's navigable bounds, points `spacing` apart; auto: fixed "
      "where the world's bounds fit inside it (the authors' corridor always does), else world",
      one_of({"auto", "fixed", "world"}));
    a("spacing", spacing, "point spacing of a box fitted to the world (m)", between(0.01, 10.0));
    a("free_range", free_range, "rays are marked free up to this range (m); the authors' 5", greater_than(0.0));
    a("hit_range", hit_range, "a surface nearer than this (range, m) is a hit; the authors' 10", greater_than(0.0));
    a("no_hit_distance", no_hit_distance,
      "a ray without a hit marks its point at this distance occupied (m; clamped onto the box border): the authors' 1000",
      greater_than(0.0));
    a("samples", samples, "evenly spaced free-space samples per ray, both ends included; the authors' 101",
      between(2, 100000));
    a("pixel_stride", pixel_stride, "integrate every n-th pixel across and down (1: all, the authors')", between(1, 16));
  }
  std::string validate() const {
    for (int k = 0; k < 3; ++k) {
      if (!(box_min[k] < box_max[k])) return fmt::format("box_min[{0}] must be below box_max[{0}]", k);
      if (points[k] < 2 || points[k] > 100000) return fmt::format("points[{}] = {} must be within [2, 100000]", k, points[k]);
    }
    if (static_cast<double>(points[0]) * points[1] * points[2] > kMaxPoints)
      return fmt::format("points: {} x {} x {} exceeds the limit of {:.0f} grid points", points[0], points[1], points[2],
                         kMaxPoints);
    return {};
  }
  static constexpr double kMaxPoints = 2.0e9;  // 32-bit indices; 2 bits each: at most 500 MB per env
};

class ReferenceMapPlugin final : public Mapper {
 public:
  using Config = ReferenceMapConfig;
  explicit ReferenceMapPlugin(const Config& c) : c_(c) {}

  struct State final : PluginState {
    ReferenceMap map;
  };

  void bind(const RobotModel& /*robot*/) override {}
  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(); }
  bool needs_world() const override { return true; }

  void reset(PluginState& ps, const MappingContext& ctx, Rng& /*rng*/) const override {
    ReferenceMapSettings s;
    const Eigen::AlignedBox3d fixed(Vec3(c_.box_min[0], c_.box_min[1], c_.box_min[2]),
                                    Vec3(c_.box_max[0], c_.box_max[1], c_.box_max[2]));
    const bool fit = c_.box == "world" || (c_.box == "auto" && !fixed.contains(ctx.layout->bounds));
    if (fit) {
      s.min = ctx.layout->bounds.min();
      s.max = ctx.layout->bounds.max();
      for (int k = 0; k < 3; ++k) {
        const double n = std::floor((s.max[k] - s.min[k]) / c_.spacing + 0.5) + 1.0;
        s.points[k] = static_cast<int>(std::max(2.0, n));
      }
      if (s.points.cast<double>().prod() > Config::kMaxPoints)
        throw ConfigError(fmt::format("mapping: apnav.mapping.reference_map: the world's bounds need {} x {} x {} points "
                                      "at spacing {} m, over the limit of {:.0f}; raise `spacing`",
                                      s.points[0], s.points[1], s.points[2], c_.spacing, Config::kMaxPoints));
    } else {
      s.min = fixed.min();
      s.max = fixed.max();
      s.points = Eigen::Vector3i(c_.points[0], c_.points[1], c_.points[2]);
    }
    s.free_range = static_cast<float>(c_.free_range);
    s.hit_range = static_cast<float>(c_.hit_range);
    s.no_hit_distance = static_cast<float>(c_.no_hit_distance);
    s.samples = c_.samples;
    state_as<State>(ps).map.reset(s);
  }

  PerceptionProducts writes() const override { return perception_product::kExplorationReference; }

  void update(PluginState& ps, const MappingContext& /*ctx*/, Perception& io, Rng& /*rng*/) const override {
    auto& m = state_as<State>(ps).map;
    io.exploration_reference.new_voxels = m.integrate(io.depth, io.depth.T_W_C, c_.pixel_stride);
    io.exploration_reference.observed_voxels = m.known();
    io.exploration_reference.total_voxels = m.total();
    io.has_exploration_reference = true;
    io.reference_map = &m;
  }

 private:
  Config c_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ReferenceMapPlugin, "apnav.mapping.reference_map",
             "privileged: the authors' map over their fixed box (their exploration measure, their n_t)")
