// Typed data of the perception stages: gimbal angles, depth frames, the ego-centric local grid and
// the privileged exploration bookkeeping. Written by actuator, sensor and mapping plugins; read by
// rewards, observations and pictures.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "apnav/math.hpp"

namespace apnav {

/// Camera joint angles (rad): pitch positive looks down, yaw positive looks left.
struct GimbalState {
  double pitch = 0.0;
  double yaw = 0.0;
};

/// One depth image. `metres` holds planar depth (along the optical axis): a value in
/// [min_range, max_range], +inf for no return within max_range, NaN for an invalid pixel (nearer
/// than min_range, or dropped out). Row-major, row 0 at the top.
struct DepthFrame {
  int width = 0;
  int height = 0;
  float fx = 0, fy = 0, cx = 0, cy = 0;  ///< intrinsics (pixel centres at u + 0.5)
  float min_range = 0.2f;
  float max_range = 10.0f;
  Pose T_W_C = Pose::Identity();        ///< optical frame pose at capture (ground truth)
  std::vector<float> metres;
  /// Azimuth (world frame) of the optical axis at capture (rad).
  [[nodiscard]] double optical_axis_heading() const {
    const Vec3 axis = T_W_C.linear() * Vec3::UnitZ();
    return std::atan2(axis.y(), axis.x());
  }
  /// The reference's encoding for networks: no return or beyond range -> 1, invalid -> -1,
  /// otherwise depth / max_range.
  [[nodiscard]] float normalized(std::size_t i) const {
    const float d = metres[i];
    if (std::isnan(d)) return -1.0f;
    if (!(d <= max_range)) return 1.0f;
    return d / max_range;
  }
};

/// The ego-centric occupancy grid: 21^3 cells of the map resolution centred on the robot (the
/// robot in cell (10, 10, 10)), index (i * 21 + j) * 21 + k with i along x, j along y, k along z
/// of the grid frame (the vehicle frame by default).
struct LocalGrid {
  static constexpr int kSide = 21;
  static constexpr int kCells = kSide * kSide * kSide;
  static constexpr int kCenter = kSide / 2;
  enum : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };
  std::array<std::uint8_t, kCells> cells{};
  [[nodiscard]] static constexpr int index(int i, int j, int k) { return (i * kSide + j) * kSide + k; }
  [[nodiscard]] std::uint8_t at(int i, int j, int k) const { return cells[static_cast<std::size_t>(index(i, j, k))]; }
};

/// What the privileged ground truth says about the episode so far.
struct ExplorationStats {
  std::uint32_t new_voxels = 0;       ///< ground-truth voxels first observed during the last step
  std::uint64_t observed_voxels = 0;  ///< observed so far this episode
  std::uint64_t total_voxels = 0;     ///< voxels of the environment's volume
  [[nodiscard]] double explored_fraction() const {
    return total_voxels == 0 ? 0.0 : static_cast<double>(observed_voxels) / static_cast<double>(total_voxels);
  }
};

class RollingVoxelMap;
class ObservationGrid;
class ReferenceMap;

/// What mapping plugins write into Perception and other stages read, as bits: a training run skips
/// the mappers none of whose products anything reads (VecEnv::Options::skip_unread_mappers), such
/// as the exploration measures that only an evaluation reports. A plugin that does not say reads
/// or writes every product (it is never skipped, and keeps every mapper running).
using PerceptionProducts = std::uint32_t;
namespace perception_product {
inline constexpr PerceptionProducts kLocalGrid = 1u << 0;    ///< local_grid, has_local_grid, local_grid_attitude
inline constexpr PerceptionProducts kOwnMap = 1u << 1;       ///< own_map
inline constexpr PerceptionProducts kExploration = 1u << 2;  ///< exploration, has_exploration
inline constexpr PerceptionProducts kObserved = 1u << 3;     ///< observed (the ground-truth voxels seen)
inline constexpr PerceptionProducts kExplorationReference = 1u << 4;  ///< exploration_reference, reference_map
inline constexpr PerceptionProducts kNone = 0;
inline constexpr PerceptionProducts kAll = ~PerceptionProducts{0};
}  // namespace perception_product

/// Everything perception produces for one env, refreshed every control step.
struct Perception {
  GimbalState gimbal;
  DepthFrame depth;
  LocalGrid local_grid;
  bool has_local_grid = false;
  Quat local_grid_attitude = Quat::Identity();  ///< world from the grid's axes (yaw-aligned or body)
  double local_grid_resolution = 0.0;  ///< m per grid cell (the local map's); 0 until a grid is written
  const RollingVoxelMap* own_map = nullptr;  ///< the robot's map, when a mapping plugin keeps one
  ExplorationStats exploration;
  bool has_exploration = false;
  const ObservationGrid* observed = nullptr;  ///< the ground-truth observed voxels, when kept
  /// The authors' measure over their fixed box (apnav.mapping.reference_map): grid points known.
  ExplorationStats exploration_reference;
  bool has_exploration_reference = false;
  const ReferenceMap* reference_map = nullptr;
};

}  // namespace apnav
