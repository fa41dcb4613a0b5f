// The clearance field as VoxelizedWorld computed it before its bucket queue: Dijkstra on a binary
// heap from every occupied voxel and the region's faces, 26-neighbour steps, capped. The oracle of
// VoxelizedWorld.ClearanceIsTheHeapDijkstrasToTheBit and the baseline of bench_perception.
#pragma once

#include <cmath>
#include <cstdint>
#include <queue>
#include <vector>

#include "apnav/mapping/voxelized_world.hpp"

namespace apnav::test {

inline std::vector<float> heap_clearance(const VoxelizedWorld& w, float cap) {
  const Eigen::Vector3i d = w.dims();
  const double res = w.resolution();
  const std::size_t n = static_cast<std::size_t>(d.prod());
  std::vector<float> c(n, cap);
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (int x = 0; x < d.x(); ++x)
    for (int y = 0; y < d.y(); ++y)
      for (int z = 0; z < d.z(); ++z) {
        const std::size_t i = w.index({x, y, z});
        if (w.occupied({x, y, z})) {
          c[i] = 0.0f;
          q.emplace(0.0f, static_cast<std::uint32_t>(i));
        }
      }
  for (int x = 0; x < d.x(); ++x)
    for (int y = 0; y < d.y(); ++y)
      for (int z = 0; z < d.z(); ++z) {
        if (x != 0 && y != 0 && z != 0 && x != d.x() - 1 && y != d.y() - 1 && z != d.z() - 1) continue;
        const std::size_t i = w.index({x, y, z});
        const float h = static_cast<float>(0.5 * res);
        if (h < c[i]) {
          c[i] = h;
          q.emplace(h, static_cast<std::uint32_t>(i));
        }
      }
  const int sy = d.z(), sx = d.y() * d.z();
  while (!q.empty()) {
    const auto [dist, i] = q.top();
    q.pop();
    if (dist > c[i]) continue;
    const int x = static_cast<int>(i / static_cast<std::uint32_t>(sx));
    const int y = static_cast<int>((i / static_cast<std::uint32_t>(sy)) % static_cast<std::uint32_t>(d.y()));
    const int z = static_cast<int>(i % static_cast<std::uint32_t>(sy));
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Eigen::Vector3i nc(x + dx, y + dy, z + dz);
          if (!w.inside(nc)) continue;
          const float nd = dist + static_cast<float>(res * std::sqrt(double(dx * dx + dy * dy + dz * dz)));
          const std::size_t j = w.index(nc);
          if (nd < c[j] && nd < cap) {
            c[j] = nd;
            q.emplace(nd, static_cast<std::uint32_t>(j));
          }
        }
  }
  return c;
}

}  // namespace apnav::test
