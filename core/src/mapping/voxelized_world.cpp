#include "apnav/mapping/voxelized_world.hpp"

#include <fmt/format.h>

#include "apnav/memory.hpp"

#include <algorithm>
#include <cmath>
#include <array>

#include "apnav/ray_scene.hpp"

namespace apnav {

Eigen::Vector3i VoxelizedWorld::cell_of(const Vec3& p) const {
  const Vec3 g = (p - origin_) / res_;
  return {static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())), static_cast<int>(std::floor(g.z()))};
}

Vec3 VoxelizedWorld::center(const Eigen::Vector3i& c) const { return origin_ + (c.cast<double>() + Vec3::Constant(0.5)) * res_; }

std::size_t VoxelizedWorld::occupied_count() const {
  return static_cast<std::size_t>(std::count(occupied_.begin(), occupied_.end(), std::uint8_t{1}));
}

void VoxelizedWorld::build(const World& world, const Eigen::AlignedBox3d& region, double resolution, double max_clearance) {
  res_ = resolution;
  origin_ = region.min();
  const std::string what = fmt::format("the world voxelized at {} m over {:.4g} x {:.4g} x {:.4g} m", res_,
                                       region.sizes().x(), region.sizes().y(), region.sizes().z());
  dims_ = grid_dims((region.sizes() / res_ - Vec3::Constant(1e-9)).array().ceil(), what);
  // Per cell: the occupancy byte, the clearance float and, at worst, one queue entry of 8 bytes.
  const auto n = static_cast<std::size_t>(
      checked_grid_cells(dims_, 13.0, what, "give the world smaller bounds or map it at a coarser resolution"));
  occupied_.assign(n, 0);
  auto clamp_cell = [&](const Eigen::Vector3i& c) {
    return Eigen::Vector3i(std::clamp(c.x(), 0, dims_.x() - 1), std::clamp(c.y(), 0, dims_.y() - 1),
                           std::clamp(c.z(), 0, dims_.z() - 1));
  };
  const double half = 0.5 * res_;
  for (const auto& o : world.objects()) {
    const auto b = o.world_bounds();
    if (!b.intersects(Eigen::AlignedBox3d(region.min(), region.max()))) continue;
    if (o.shape == WorldObject::Shape::kBox) {
      const Eigen::Vector3i lo = clamp_cell(cell_of(b.min() - Vec3::Constant(half)));
      const Eigen::Vector3i hi = clamp_cell(cell_of(b.max() + Vec3::Constant(half)));
      const Pose inv = o.T_W_O.inverse();
      const Vec3 h = 0.5 * o.size;
      for (int x = lo.x(); x <= hi.x(); ++x)
        for (int y = lo.y(); y <= hi.y(); ++y)
          for (int z = lo.z(); z <= hi.z(); ++z) {
            const Vec3 q = inv * center({x, y, z});
            const Vec3 d = (q.cwiseAbs() - h).cwiseMax(0.0);
            if (d.norm() <= half) occupied_[index({x, y, z})] = 1;
          }
      continue;
    }
    // Other shapes: sample their triangles at half-voxel spacing.
    TriangleMesh tri;
    if (o.shape == WorldObject::Shape::kMesh) {
      tri.vertices.reserve(o.mesh->vertices.size());
      for (const auto& v : o.mesh->vertices) tri.vertices.push_back((o.T_W_O * v.cast<double>()).cast<float>());
      tri.triangles = o.mesh->triangles;
    } else {
      triangulate_primitive(o, tri);
    }
    for (const auto& t : tri.triangles) {
      const Vec3 a = tri.vertices[static_cast<std::size_t>(t[0])].cast<double>();
      const Vec3 e1 = tri.vertices[static_cast<std::size_t>(t[1])].cast<double>() - a;
      const Vec3 e2 = tri.vertices[static_cast<std::size_t>(t[2])].cast<double>() - a;
      const int m = std::max(1, static_cast<int>(std::ceil(std::max(e1.norm(), e2.norm()) / half)));
      for (int i = 0; i <= m; ++i)
        for (int j = 0; i + j <= m; ++j) {
          const Eigen::Vector3i c = cell_of(a + e1 * (double(i) / m) + e2 * (double(j) / m));
          if (inside(c)) occupied_[index(c)] = 1;
        }
    }
  }

  // Clearance: Dijkstra from every occupied voxel with 26-neighbour steps, capped, on a bucket queue
  // instead of a binary heap. A bucket is as wide as the shortest step (one voxel), so a voxel
  // cannot improve one in its own bucket: taking a bucket's voxels in any order settles them as the
  // heap would, and the distances are the heap's to the bit (the same float sums, each the minimum
  // over the same neighbours; VoxelizedWorld.ClearanceIsTheHeapDijkstrasToTheBit), at a fraction of
  // the cost: the expert rebuilds this at every episode start (bench_perception).
  const float cap = static_cast<float>(max_clearance);
  clearance_.assign(n, cap);
  const float inv_width = static_cast<float>(1.0 / res_);
  const int buckets = static_cast<int>(cap * inv_width) + 2;
  if (static_cast<int>(buckets_.size()) < buckets) buckets_.resize(static_cast<std::size_t>(buckets));
  for (auto& b : buckets_) b.clear();
  auto bucket_of = [&](float d) { return std::min(buckets - 1, static_cast<int>(d * inv_width)); };
  for (std::size_t i = 0; i < n; ++i)
    if (occupied_[i]) {
      clearance_[i] = 0.0f;
      buckets_[0].push_back({0.0f, static_cast<std::uint32_t>(i)});
    }
  // Voxels on the region's faces are next to the (occupied) outside.
  const float face = static_cast<float>(half);
  for (int x = 0; x < dims_.x(); ++x)
    for (int y = 0; y < dims_.y(); ++y)
      for (int z = 0; z < dims_.z(); ++z) {
        if (x != 0 && y != 0 && z != 0 && x != dims_.x() - 1 && y != dims_.y() - 1 && z != dims_.z() - 1) continue;
        const std::size_t i = index({x, y, z});
        if (face < clearance_[i]) {
          clearance_[i] = face;
          buckets_[static_cast<std::size_t>(bucket_of(face))].push_back({face, static_cast<std::uint32_t>(i)});
        }
      }
  // The 26 steps, their index offsets and lengths (the same floats as res * sqrt(dx^2 + dy^2 + dz^2)).
  const int sy = dims_.z(), sx = dims_.y() * dims_.z();
  struct Step {
    int dx, dy, dz;
    std::ptrdiff_t offset;
    float length;
  };
  std::array<Step, 26> steps{};
  std::size_t k = 0;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (dx != 0 || dy != 0 || dz != 0)
          steps[k++] = {dx, dy, dz, static_cast<std::ptrdiff_t>(dx) * sx + static_cast<std::ptrdiff_t>(dy) * sy + dz,
                        static_cast<float>(res_ * std::sqrt(double(dx * dx + dy * dy + dz * dz)))};
  for (int b = 0; b < buckets; ++b) {
    auto& queue = buckets_[static_cast<std::size_t>(b)];
    // Steps of a voxel in this bucket can land in it again (float rounding at its upper edge): by
    // index, so that those are taken too.
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const auto [d, i] = queue[q];
      if (d > clearance_[i]) continue;  // improved since it was queued
      const int x = static_cast<int>(i / static_cast<std::uint32_t>(sx));
      const int y = static_cast<int>((i / static_cast<std::uint32_t>(sy)) % static_cast<std::uint32_t>(dims_.y()));
      const int z = static_cast<int>(i % static_cast<std::uint32_t>(sy));
      const bool interior = x > 0 && y > 0 && z > 0 && x < dims_.x() - 1 && y < dims_.y() - 1 && z < dims_.z() - 1;
      for (const Step& st : steps) {
        if (!interior && !inside({x + st.dx, y + st.dy, z + st.dz})) continue;
        const float nd = d + st.length;
        const std::size_t j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + st.offset);
        if (nd < clearance_[j] && nd < cap) {
          clearance_[j] = nd;
          buckets_[static_cast<std::size_t>(bucket_of(nd))].push_back({nd, static_cast<std::uint32_t>(j)});
        }
      }
    }
    queue.clear();
  }
}

}  // namespace apnav
