// The world's geometry as a dense voxel grid with a clearance field (distance to the nearest
// occupied voxel): the privileged map that the expert plans on.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <utility>
#include <vector>

#include "apnav/world.hpp"

namespace apnav {

class VoxelizedWorld {
 public:
  /// Voxelises `world` over `region` at `resolution`: a voxel is occupied when its centre lies within
  /// half a voxel of an object (boxes exactly, other shapes through their triangles). Clearance is
  /// computed up to `max_clearance` metres (26-neighbour chamfer distance); voxels outside the region
  /// count as occupied.
  void build(const World& world, const Eigen::AlignedBox3d& region, double resolution, double max_clearance);

  [[nodiscard]] const Eigen::Vector3i& dims() const { return dims_; }
  [[nodiscard]] double resolution() const { return res_; }
  [[nodiscard]] bool inside(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < dims_.array()).all();
  }
  [[nodiscard]] std::size_t index(const Eigen::Vector3i& c) const {
    return (static_cast<std::size_t>(c.x()) * static_cast<std::size_t>(dims_.y()) + static_cast<std::size_t>(c.y())) *
               static_cast<std::size_t>(dims_.z()) + static_cast<std::size_t>(c.z());
  }
  [[nodiscard]] Eigen::Vector3i cell_of(const Vec3& p) const;
  [[nodiscard]] Vec3 center(const Eigen::Vector3i& c) const;
  [[nodiscard]] bool occupied(const Eigen::Vector3i& c) const { return !inside(c) || occupied_[index(c)] != 0; }
  /// Distance to the nearest occupied voxel (m), capped at max_clearance; 0 outside the region.
  [[nodiscard]] float clearance(const Eigen::Vector3i& c) const { return inside(c) ? clearance_[index(c)] : 0.0f; }
  [[nodiscard]] float clearance_at(const Vec3& p) const { return clearance(cell_of(p)); }
  [[nodiscard]] std::size_t occupied_count() const;

 private:
  Vec3 origin_ = Vec3::Zero();
  double res_ = 0.1;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied_;
  std::vector<float> clearance_;
  std::vector<std::vector<std::pair<float, std::uint32_t>>> buckets_;  ///< the clearance's queue, kept for the next build
};

}  // namespace apnav
