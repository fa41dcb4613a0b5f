// apnav.reward.braking: penalty for closing on an obstacle of the robot's own map faster than the
// robot can stop before it (needs the local grid, apnav.mapping.local_map). Not in the paper: the
// shipped policies' crashes are late braking in front of obstacles their camera shows
// (docs/LEARNING.md), and the crash penalty alone is too sparse to teach when to brake.
//   over the occupied cells c of the grid, at clearance d_c from the robot's box and closing speed
//   s_c = v . u_c (u_c: unit vector to the cell's centre),
//   r = -weight x max(0, max_c (s_c - max(0, d_c - margin) / stop_time))
#include <algorithm>
#include <cmath>

#include "apnav/error.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/sim/grid_clearance.hpp"

namespace apnav::plugins {

struct BrakingConfig {
  double weight = 1.0;
  double stop_time = 0.5;
  double margin = 0.05;
  std::array<double, 3> half_extent = {0.25, 0.25, 0.25};
  double resolution = 0.1;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("weight", weight, "penalty per m/s of closing speed beyond the allowed one", at_least(0.0));
    a("stop_time", stop_time, "allowed closing speed = clearance / stop_time (s; the velocity loop's lag)",
      greater_than(0.0));
    a("margin", margin, "clearance that allows no closing at all (m)", at_least(0.0));
    a("half_extent", half_extent, "half sizes of the robot's box in the grid's axes (m; the reference's 0.5 m cube)",
      at_least(0.0));
    a("resolution", resolution, "cell size of the local grid (m)", greater_than(0.0));
  }
};

class BrakingReward final : public RewardTerm {
 public:
  using Config = BrakingConfig;
  explicit BrakingReward(const Config& c) : c_(c) {
    constexpr int S = LocalGrid::kSide, C = LocalGrid::kCenter;
    // Per cell: the unit vector to its centre and the clearance from the box to the cell (its
    // centre less half a cell), both fixed by the grid's geometry.
    cells_.resize(LocalGrid::kCells);
    for (int i = 0; i < S; ++i)
      for (int j = 0; j < S; ++j)
        for (int k = 0; k < S; ++k) {
          const Vec3 o = Vec3(i - C, j - C, k - C) * c.resolution;
          const double gap = cell_clearance(o, Vec3(c.half_extent[0], c.half_extent[1], c.half_extent[2]), c.resolution).gap;
          Cell& cell = cells_[static_cast<std::size_t>(LocalGrid::index(i, j, k))];
          cell.direction = o.norm() > 0 ? Vec3(o.normalized()) : Vec3::Zero();
          cell.allowed = std::max(0.0, gap - c.margin) / c.stop_time;
        }
  }

  PerceptionProducts reads() const override { return perception_product::kLocalGrid; }

  RewardValue compute(PluginState* /*s*/, const RewardContext& x) const override {
    if (!x.perception->has_local_grid)
      throw ConfigError("rewards: apnav.reward.braking needs the local grid (mapping plugin apnav.mapping.local_map)");
    // The velocity in the grid's axes (the grid is yaw-aligned or body-aligned, as the mapper says).
    const Vec3 v = x.perception->local_grid_attitude.conjugate() * x.vehicle->velocity;
    double excess = 0.0;
    const auto& g = x.perception->local_grid.cells;
    for (std::size_t n = 0; n < g.size(); ++n) {
      if (g[n] != LocalGrid::kOccupied) continue;
      excess = std::max(excess, v.dot(cells_[n].direction) - cells_[n].allowed);
    }
    return {-c_.weight * excess, false, 0};
  }

 private:
  struct Cell {
    Vec3 direction;
    double allowed;
  };
  Config c_;
  std::vector<Cell> cells_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::BrakingReward, "apnav.reward.braking",
             "penalty for closing on a mapped obstacle faster than the robot can stop (not in the paper)")
