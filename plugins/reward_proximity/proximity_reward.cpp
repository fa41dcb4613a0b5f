// apnav.reward.proximity: p_t, penalty for occupied or unknown space near the robot in the local grid
// (needs a mapping plugin that produces it, apnav.mapping.local_map).
//   paper:     -lambda_p x (cells within d_coll of the robot's cell centre that are occupied or unknown)
//   reference: over the (2 half_cube + 1)^3 centre block, c = occupied or unknown cells; if c > 0 the
//              step's whole reward is replaced by base - c / block_cells (an override)
#include <cmath>

#include "apnav/error.hpp"
#include "apnav/plugin/task_plugins.hpp"

namespace apnav::plugins {

struct ProximityConfig {
  std::string form = "paper";
  double d_coll = 0.4;
  double resolution = 0.1;
  double lambda_p = 1.0 / 257.0;
  int half_cube = 3;
  double override_base = -1.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("form", form, "paper: additive penalty in a sphere; reference: reward override in a cube", one_of({"paper", "reference"}));
    a("d_coll", d_coll, "paper: radius of the sphere (m); 0.4 m is the real robot's size", greater_than(0.0));
    a("resolution", resolution, "cell size of the local grid (m)", greater_than(0.0));
    a("lambda_p", lambda_p, "paper: penalty per cell (default: a full sphere of 257 cells costs 1)", at_least(0.0));
    a("half_cube", half_cube, "reference: half side of the centre block in cells (3: 7^3 cells)", between(0, 10));
    a("override_base", override_base, "reference: reward when the block is hit, before - c / cells", at_most(0.0));
  }
};

class ProximityReward final : public RewardTerm {
 public:
  using Config = ProximityConfig;
  explicit ProximityReward(const Config& c) : c_(c), paper_(c.form == "paper") {
    constexpr int C = LocalGrid::kCenter;
    const int r = std::min(C, paper_ ? static_cast<int>(std::ceil(c.d_coll / c.resolution)) : c.half_cube);
    for (int i = -r; i <= r; ++i)
      for (int j = -r; j <= r; ++j)
        for (int k = -r; k <= r; ++k)
          if (!paper_ || std::sqrt(double(i * i + j * j + k * k)) * c.resolution <= c.d_coll + 1e-9)
            cells_.push_back(LocalGrid::index(C + i, C + j, C + k));
  }

  /// Cells examined (for tests and docs).
  [[nodiscard]] std::size_t cell_count() const { return cells_.size(); }

  PerceptionProducts reads() const override { return perception_product::kLocalGrid; }

  RewardValue compute(PluginState* /*s*/, const RewardContext& x) const override {
    if (!x.perception->has_local_grid)
      throw ConfigError("rewards: apnav.reward.proximity needs the local grid (mapping plugin apnav.mapping.local_map)");
    int n = 0;
    for (int idx : cells_) n += x.perception->local_grid.cells[static_cast<std::size_t>(idx)] != LocalGrid::kFree ? 1 : 0;
    if (paper_) return {-c_.lambda_p * n, false, 0};
    if (n == 0) return {0.0, false, 0};
    return {c_.override_base - static_cast<double>(n) / static_cast<double>(cells_.size()), true, 1};
  }

 private:
  Config c_;
  bool paper_;
  std::vector<int> cells_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ProximityReward, "apnav.reward.proximity",
             "p_t: penalty for occupied or unknown cells near the robot (paper or reference form)")
