// The authors' privileged map (reference doc 4.1, 4.2 and 4.4), for their exploration measure and
// their form of n_t. A fixed box sampled at grid points (121 x 81 x 61 over [-6, 6] x [-4, 4] x
// [-3, 3] m, 0.1 m apart: 597,861 points); each frame raises points monotonically, exactly as their
// render kernel does:
//   - every ray is marked free at `samples` (101) evenly spaced points from the camera up to
//     min(range, free_range = 5 m): p_k = o + (k / (samples - 1)) * r_free * d;
//   - and occupied at its end o + r * d, where r is the range of a hit within hit_range (10 m) or
//     `no_hit_distance` (1000 m) for a ray without one, so that point clamps onto the box's border
//     (their artefact, kept: it is part of the quantity the paper reports);
//   - index per axis = int(clamp((p - min) / (max - min) * (N - 1), 0, N - 1)): truncation, and
//     points outside the box land on its border.
// A point is known once it is free or occupied; the measure is known / total points.
// apnav's depth frames give the range (planar depth times the ray's length factor); pixels without
// a valid depth (nearer than the camera's minimum range, or dropped out by the noise model) carry no
// range and are skipped, where the authors' noise-free camera would have marked them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "apnav/mapping/voxel_map.hpp"
#include "apnav/math.hpp"
#include "apnav/sim/perception.hpp"

namespace apnav {

struct ReferenceMapSettings {
  Eigen::Vector3d min{-6.0, -4.0, -3.0};
  Eigen::Vector3d max{6.0, 4.0, 3.0};
  Eigen::Vector3i points{121, 81, 61};
  float free_range = 5.0f;
  float hit_range = 10.0f;
  float no_hit_distance = 1000.0f;
  int samples = 101;
};

class ReferenceMap {
 public:
  enum : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

  /// Forgets everything; the box and sampling of `s` from now on.
  void reset(const ReferenceMapSettings& s);
  /// Integrates one depth frame taken from camera pose `T_W_C` (every `stride`-th pixel across and
  /// down); returns the number of points that became known.
  std::uint32_t integrate(const DepthFrame& frame, const Pose& T_W_C, int stride = 1);

  [[nodiscard]] std::uint64_t known() const { return known_; }
  [[nodiscard]] std::uint64_t total() const { return static_cast<std::uint64_t>(s_.points.cast<std::int64_t>().prod()); }
  [[nodiscard]] double known_fraction() const { return total() == 0 ? 0.0 : static_cast<double>(known_) / static_cast<double>(total()); }
  /// kUnknown, kFree or kOccupied of grid point (i, j, k).
  [[nodiscard]] std::uint8_t state(int i, int j, int k) const;

 private:
  /// The grid point whose cell (truncation) holds `p`, clamped into the box.
  [[nodiscard]] Eigen::Vector3i index_of(const Eigen::Vector3f& p) const;
  [[nodiscard]] std::size_t linear(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c.x()) * static_cast<std::size_t>(s_.points.y()) + static_cast<std::size_t>(c.y())) *
               static_cast<std::size_t>(s_.points.z()) +
           static_cast<std::size_t>(c.z());
  }

  void mark_ray(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float range, bool hit);
  /// Recounts the known points; returns how many are new since the last count.
  std::uint32_t recount();

  ReferenceMapSettings s_;
  Eigen::Vector3f min_f_ = Eigen::Vector3f::Zero();
  Eigen::Vector3f scale_ = Eigen::Vector3f::Zero();  ///< (N - 1) / extent per axis
  Eigen::Vector3f top_ = Eigen::Vector3f::Zero();    ///< N - 1 per axis
  // One bit per point (73 KB for the authors' box: the maps of the envs a thread steps stay in its
  // L2 cache; bytes were 1.9x slower in apnav run for their cache misses), set without a branch;
  // the count is a popcount per frame.
  std::vector<std::uint64_t> known_bits_, occupied_bits_;
  std::uint64_t known_ = 0;
  std::vector<std::uint32_t> scratch_;  ///< one ray's sample indices
  PixelRays pixels_;
};

}  // namespace apnav
