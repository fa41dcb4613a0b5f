// apnav.mapping.ground_truth: privileged bookkeeping of what the camera has observed. The
// environment's volume (the world's navigable bounds) is voxelised at `resolution`; each depth frame,
// cast from the true camera pose, marks the voxels its rays reach (free space up to the hit and the
// hit itself, within max_range) as observed. Outputs per step: the number of newly observed voxels
// (n_t of the information-gain reward) and the observed share of the volume (the exploration metric).
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct GroundTruthConfig {
  RayIntegrationSettings rays;
  template <class A>
  void describe(A& a) {
    rays.describe(a);
  }
  std::string validate() const { return rays.validate(); }
};

class GroundTruth final : public Mapper {
 public:
  using Config = GroundTruthConfig;
  explicit GroundTruth(const Config& c) : c_(c) {}

  struct State final : PluginState {
    ObservationGrid grid;
    RayBundle rays;
  };

  void bind(const RobotModel& /*robot*/) override {}
  std::unique_ptr<PluginState> make_state() const override {
    auto s = std::make_unique<State>();
    s->grid.set_max_ray_cells(c_.rays.ray_cells());
    return s;
  }
  bool needs_world() const override { return true; }

  void reset(PluginState& ps, const MappingContext& ctx, Rng& /*rng*/) const override {
    state_as<State>(ps).grid.reset(ctx.layout->bounds, c_.rays.resolution);
  }

  PerceptionProducts writes() const override { return perception_product::kExploration | perception_product::kObserved; }

  void update(PluginState& ps, const MappingContext& /*ctx*/, Perception& io, Rng& /*rng*/) const override {
    auto& s = state_as<State>(ps);
    // By projection the free space comes from the frame itself and only the rays' hits are read.
    rays_from_depth(io.depth, io.depth.T_W_C, static_cast<float>(c_.rays.max_range), s.rays, c_.rays.pixel_stride,
                    c_.rays.projected());
    io.exploration.new_voxels =
        c_.rays.projected()
            ? s.grid.integrate_projected(s.rays, io.depth, io.depth.T_W_C, static_cast<float>(c_.rays.max_range))
            : s.grid.integrate(s.rays, c_.rays.merge_run, c_.rays.ray_subset());
    io.exploration.observed_voxels = s.grid.observed();
    io.exploration.total_voxels = s.grid.total();
    io.has_exploration = true;
    io.observed = &s.grid;
  }

 private:
  Config c_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::GroundTruth, "apnav.mapping.ground_truth",
             "privileged: ground-truth voxels observed by the camera, new per step and share explored")
