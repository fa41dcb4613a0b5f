// Voxel maps integrated from depth rays.
//
// - RollingVoxelMap: the robot's own map. A dense cube of 2^n voxels per side that scrolls with the
//   robot (a ring buffer: the voxel at global index c lives at c mod 2^n), so it needs no globally
//   consistent localisation and costs the same everywhere. Each voxel keeps OctoMap's log-odds
//   (hit +0.85, miss -0.41, clamped to [-2, 3.5]) and a state: unknown (never observed), free
//   (log-odds <= 0) or occupied (> 0). One frame updates each voxel at most once; occupied wins.
// - ObservationGrid: the privileged bookkeeping over a fixed box: which voxels a ray has reached
//   (free or occupied) this episode, and how many are new each step.
//
// Both walk rays with the 3-D DDA of Amanatides & Woo from the origin voxel up to (not including) the
// endpoint voxel, like OctoMap's computeRayKeys, and mark the endpoint voxel of a surface hit.
// `merge_run` = 0 walks every ray exactly. merge_run = k > 0 ("coherent") walks each ray back from
// its endpoint and stops once k consecutive voxels were already freed by other rays of the frame:
// rays of one frame share their origin, so their paths merge toward the camera. docs/MAPPING.md and
// bench/bench_perception give speed and agreement with exact traversal (OctoMap's) for each k.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "apnav/config/archive.hpp"
#include "apnav/math.hpp"
#include "apnav/sim/perception.hpp"

namespace apnav {

/// The rays of a depth frame's pixels (through pixel centres): unit directions in the optical frame
/// and the length of ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1), the factor from planar depth to
/// range; recomputed only when the intrinsics change.
struct PixelRays {
  std::vector<Eigen::Vector3f> dirs;
  std::vector<float> norms;
  std::array<float, 6> key{};
  void update(const DepthFrame& frame);
  /// Calls f(pixel index, range) for every `stride`-th pixel across and down with a valid depth
  /// (range +inf without a return); pixels without one (NaN) are skipped.
  template <class F>
  void for_each_range(const DepthFrame& frame, int stride, F&& f) {
    update(frame);
    const int st = std::max(1, stride), off = st / 2;
    for (int v = off; v < frame.height; v += st)
      for (int u = off; u < frame.width; u += st) {
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(frame.width) + static_cast<std::size_t>(u);
        const float z = frame.metres[i];
        if (std::isnan(z)) continue;
        f(i, z * norms[i]);  // planar depth -> distance along the ray (inf stays inf)
      }
  }
};

/// Rays of one depth frame in world coordinates: a common origin, one endpoint per ray, and whether
/// the endpoint is a surface (else free space ends there).
struct RayBundle {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  std::vector<Eigen::Vector3f> endpoints;
  std::vector<std::uint8_t> hit;
  void clear() {
    endpoints.clear();
    hit.clear();
  }
  PixelRays pixels;
};

/// Rays of `frame` seen from camera pose `T_W_C`, truncated at `max_range` metres along each ray.
/// Invalid pixels are skipped; no-return pixels give free space up to max_range. `stride` > 1 takes
/// every stride-th pixel across and down (at 3 m, 240 x 135 pixels over 87 deg are 2.4 cm apart:
/// a stride of 2 still puts several rays through every 0.1 m voxel). `hits_only` leaves out the rays
/// without a return within max_range (all that integrate_projected reads of them is their hits).
void rays_from_depth(const DepthFrame& frame, const Pose& T_W_C, float max_range, RayBundle& out, int stride = 1,
                     bool hits_only = false);

/// Per-frame "already visited" marks for the voxels near the camera: a ring of 2^n bytes per side
/// keyed by the global cell, each holding a 6-bit frame number and a 2-bit mark. Rays of one frame
/// reach at most `ray_cells` from the camera, so a ring of side > 2 * (ray_cells + 1) never
/// aliases; the default (64^3, rays up to 31 cells: 3.1 m at 0.1 m) stays in the L2 cache, longer
/// rays get a larger ring (256^3 = 16 MB for 10 m).
class FrameStamps {
 public:
  /// Log2 of the ring side that holds rays of `ray_cells` cells.
  [[nodiscard]] static int log2_for(int ray_cells) {
    int l = 6;
    while ((1 << l) / 2 - 1 < ray_cells) ++l;
    return l;
  }
  explicit FrameStamps(int log2 = 6)
      : log2_(log2), mask_((1 << log2) - 1), stamp_(std::size_t{1} << (3 * log2), 0) {}
  /// Starts a frame; earlier marks no longer count.
  void next_frame() {
    if (++frame_ == 64) {  // the frame number wrapped: forget every old mark
      std::fill(stamp_.begin(), stamp_.end(), std::uint8_t{0});
      frame_ = 1;
    }
  }
  /// The ring slot of global cell (x, y, z) in a ring of 2^log2 per side.
  [[nodiscard]] static std::size_t slot(int x, int y, int z, int log2, int mask) {
    return (static_cast<std::size_t>(x & mask) << (2 * log2)) | (static_cast<std::size_t>(y & mask) << log2) |
           static_cast<std::size_t>(z & mask);
  }

  /// The marks of the current frame, read and set through plain values: held in locals, the
  /// pointer, ring size and frame number are not reloaded after every byte stored (a uint8_t store
  /// may alias any member, so through `this` the compiler must reload them).
  struct View {
    std::uint8_t* stamp;
    std::uint32_t frame;
    int log2, mask;
    [[nodiscard]] std::size_t slot(int x, int y, int z) const { return FrameStamps::slot(x, y, z, log2, mask); }
    /// 0 if unmarked this frame, else the mark set for it.
    [[nodiscard]] std::uint32_t get(std::size_t slot) const {
      const std::uint8_t v = stamp[slot];
      return (v >> 2) == frame ? (v & 3u) : 0u;
    }
    void set(std::size_t slot, std::uint32_t mark) const { stamp[slot] = static_cast<std::uint8_t>((frame << 2) | mark); }
  };
  [[nodiscard]] View view() { return {stamp_.data(), frame_, log2_, mask_}; }

 private:
  int log2_, mask_;
  std::vector<std::uint8_t> stamp_;
  std::uint32_t frame_ = 0;
};

/// Longest ray (in cells) a mapping plugin may integrate: 12.7 m at 0.1 m (a 256^3 ring of stamps).
inline constexpr int kMaxRayCells = 127;

/// Which of a frame's rays a map walks through free space. Every ray's endpoint is integrated
/// either way (a hit's voxel is occupied); kOnePerEndpointVoxel walks only the first ray of the frame
/// ending in each voxel: the rays into one voxel share their path to within a voxel, and at the fast
/// setup's ray density (a 120 x 68 camera) most of a frame's rays end in a voxel another ray ends in.
enum class RaySubset { kAll, kOnePerEndpointVoxel };

/// How a mapping plugin turns depth frames into voxel updates. Its keys sit directly in the plugin's
/// config (the plugin's describe() calls this describe() with its own archive).
struct RayIntegrationSettings {
  double resolution = 0.1;
  double max_range = 3.0;
  int merge_run = 8;
  int pixel_stride = 1;
  bool one_ray_per_endpoint_voxel = false;
  std::string free_space = "rays";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("resolution", resolution, "voxel size (m)", between(0.01, 1.0));
    a("max_range", max_range,
      "rays are integrated up to this distance (m), the paper's d_m; beyond 31 cells (3.1 m at 0.1 m) the per-frame "
      "marks take a larger ring (docs/MAPPING.md)",
      greater_than(0.0));
    a("merge_run", merge_run,
      "0: exact ray traversal (as OctoMap); k > 0: walk back from each endpoint and stop after k voxels "
      "other rays already freed (docs/MAPPING.md: k = 8 agrees with exact on > 99 % of voxels)",
      between(0, 64));
    a("pixel_stride", pixel_stride,
      "integrate every n-th pixel across and down (1: all); 2 is ~2.5x faster and agrees with all rays on ~96 % "
      "of voxels (docs/MAPPING.md)",
      between(1, 16));
    a("one_ray_per_endpoint_voxel", one_ray_per_endpoint_voxel,
      "walk free space along only the first ray of a frame that ends in each voxel (the occupied voxels are those "
      "of all rays); at the fast setup's 120 x 68 camera the map integrates ~1.8x as fast and the local grid agrees "
      "with all rays' in 99.6 % of its cells along a flight (docs/MAPPING.md)");
    a("free_space", free_space,
      "rays: free space is walked along each ray to its endpoint (OctoMap's rule); projection: every voxel of the "
      "camera's view within max_range whose centre lies in front of the depth its pixel measured is free (a "
      "projective integrator, as nvblox's): no ray is walked, the hit voxels are the same (docs/MAPPING.md)",
      one_of({"rays", "projection"}));
  }
  [[nodiscard]] std::string validate() const;
  [[nodiscard]] bool projected() const { return free_space == "projection"; }
  [[nodiscard]] RaySubset ray_subset() const {
    return one_ray_per_endpoint_voxel ? RaySubset::kOnePerEndpointVoxel : RaySubset::kAll;
  }
  /// The longest ray in cells.
  [[nodiscard]] int ray_cells() const { return static_cast<int>(std::ceil(max_range / resolution)); }
};

class RollingVoxelMap {
 public:
  explicit RollingVoxelMap(double resolution = 0.1, int log2_side = 6);

  /// Forgets everything.
  void reset();
  /// Moves the region so that `p` lies in its central voxel; voxels that leave are forgotten.
  void recenter(const Vec3& p);
  void integrate(const RayBundle& rays, int merge_run, RaySubset subset = RaySubset::kAll);
  /// The frame's hits from `rays` (rays_from_depth of `frame`) as integrate's; its free space by
  /// projection (RayIntegrationSettings::free_space = projection): every voxel of the view of the
  /// camera at `T_W_C` within max_range whose centre lies in front of its pixel's depth, and that
  /// this frame did not hit, takes one miss.
  void integrate_projected(const RayBundle& rays, const DepthFrame& frame, const Pose& T_W_C, float max_range);
  /// Rays of up to `cells` cells are integrated from now on (3.1 m at 0.1 m without a call).
  void set_max_ray_cells(int cells) { marks_log2_ = FrameStamps::log2_for(cells); }

  [[nodiscard]] double resolution() const { return res_; }
  [[nodiscard]] int side() const { return side_; }
  [[nodiscard]] Eigen::Vector3i cell_of(const Vec3& p) const;
  [[nodiscard]] bool in_region(const Eigen::Vector3i& cell) const;
  /// LocalGrid::kUnknown / kFree / kOccupied; unknown outside the region.
  [[nodiscard]] std::uint8_t state(const Eigen::Vector3i& cell) const;
  [[nodiscard]] std::uint8_t state_at(const Vec3& p) const { return state(cell_of(p)); }
  /// Log-odds of a cell (0 when unknown).
  [[nodiscard]] float log_odds(const Eigen::Vector3i& cell) const;

  /// The 21^3 grid around `p`, axes rotated by `yaw` only (the vehicle frame).
  void extract_yaw_aligned(const Vec3& p, double yaw, LocalGrid& out) const;
  /// The 21^3 grid around `p`, axes rotated by `R` (e.g. the full body attitude).
  void extract_rotated(const Vec3& p, const Mat3& R, LocalGrid& out) const;

  /// Every known cell (for pictures and comparisons): global index and state.
  template <class F>
  void for_each_known(F&& f) const {
    for (int x = 0; x < side_; ++x)
      for (int y = 0; y < side_; ++y)
        for (int z = 0; z < side_; ++z) {
          const Eigen::Vector3i c = lo_ + Eigen::Vector3i(x, y, z);
          const std::uint8_t s = state_[slot(c)];
          if (s != LocalGrid::kUnknown) f(c, s);
        }
  }

  static constexpr float kHit = 0.847298f;    // logit(0.7), OctoMap's default
  static constexpr float kMiss = -0.405465f;  // logit(0.4)
  static constexpr float kMin = -2.0f;
  static constexpr float kMax = 3.5f;

 private:
  [[nodiscard]] std::size_t slot(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c.x() & mask_) << (2 * log2_)) |
           (static_cast<std::size_t>(c.y() & mask_) << log2_) | static_cast<std::size_t>(c.z() & mask_);
  }
  void update(std::size_t slot, bool hit);
  void clear_slab(int axis, int global_index);

  double res_;
  int log2_, side_, mask_;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero();  ///< lowest global cell of the region
  std::vector<std::uint8_t> state_;
  std::vector<float> log_odds_;
  int marks_log2_ = 6;  ///< the size of the ring of per-frame marks its rays need (one ring per thread)
  std::vector<std::uint32_t> walk_;  ///< the rays RaySubset::kOnePerEndpointVoxel walks
  std::vector<std::uint32_t> freed_;  ///< the slots a frame frees, updated after its walk
};

class ObservationGrid {
 public:
  /// Covers `bounds` with cells of `resolution`; forgets everything.
  void reset(const Eigen::AlignedBox3d& bounds, double resolution);
  /// Marks the voxels the rays reach; returns how many were new.
  std::uint32_t integrate(const RayBundle& rays, int merge_run, RaySubset subset = RaySubset::kAll);
  /// As RollingVoxelMap::integrate_projected: the hits of `rays`, the free space by projection.
  std::uint32_t integrate_projected(const RayBundle& rays, const DepthFrame& frame, const Pose& T_W_C, float max_range);
  /// Rays of up to `cells` cells are integrated from now on (3.1 m at 0.1 m without a call).
  void set_max_ray_cells(int cells) { marks_log2_ = FrameStamps::log2_for(cells); }
  [[nodiscard]] std::uint64_t observed() const { return observed_; }
  [[nodiscard]] std::uint64_t total() const { return static_cast<std::uint64_t>(dims_.prod()); }
  [[nodiscard]] bool is_observed(const Eigen::Vector3i& cell) const;
  /// Whether the voxel holding `p` is observed (false outside the box).
  [[nodiscard]] bool is_observed_at(const Vec3& p) const {
    const Vec3 g = (p - origin_) / res_;
    return is_observed(Eigen::Vector3i(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())),
                                       static_cast<int>(std::floor(g.z()))));
  }
  [[nodiscard]] const Eigen::Vector3i& dims() const { return dims_; }
  [[nodiscard]] const Eigen::Vector3d& origin() const { return origin_; }
  [[nodiscard]] double resolution() const { return res_; }

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double res_ = 0.1;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint64_t> bits_;
  int marks_log2_ = 6;  ///< as RollingVoxelMap's
  std::vector<std::uint32_t> walk_;  ///< as RollingVoxelMap's
  std::uint64_t observed_ = 0;
};

}  // namespace apnav
