// Pictures for people: depth images, local-grid slices and top-down maps as PNG (OpenCV).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apnav/sim/perception.hpp"
#include "apnav/sim/types.hpp"
#include "apnav/world.hpp"

namespace apnav {

class RollingVoxelMap;

/// Depth image, near = warm, far = cool (turbo colour map); invalid pixels black, no return white.
void write_depth_png(const DepthFrame& frame, const std::filesystem::path& file);

/// The 21 z-slices of the local grid side by side (bottom slice first), 8 px per cell: unknown grey,
/// free white, occupied black; the robot's cell outlined in red. Grid x points up in each slice.
void write_grid_png(const LocalGrid& grid, const std::filesystem::path& file);

/// Top-down view of the robot's map around it (each column: occupied if any voxel within +-1 m of
/// the robot's height is, else free if any is), the true obstacles' outlines (blue), the robot
/// (red, with its heading), the camera heading (green) and the direction to the goal (magenta).
void write_topdown_png(const RollingVoxelMap& map, const World& world, const VehicleState& vehicle,
                       double camera_heading, const Vec3& goal, const std::filesystem::path& file);

class ObservationGrid;

/// One recorded moment of an episode, for pictures.
struct TrajectorySample {
  Vec3 position;
  double camera_heading = 0.0;  ///< azimuth of the camera's optical axis (rad)
};

/// Top-down picture of a whole episode: the world's bounds and obstacles (those reaching the
/// trajectory's height band), the ground-truth voxels the camera observed (green, darker = more of
/// the column), the trajectory (blue) with camera-heading arrows (dark green), start (green), goal
/// (red, with the success radius) and, for a crash, a red cross at its end.
void write_episode_png(const World& world, const EpisodeLayout& layout, const ObservationGrid* observed,
                       const std::vector<TrajectorySample>& trajectory, bool crashed, double success_radius,
                       const std::string& title, const std::filesystem::path& file);

/// A video of episodes side by side at the control rate (OpenCV's writer, MPEG-4): the top-down view
/// (obstacles, the ground-truth voxels observed so far, the trajectory, the camera's field of view),
/// the depth image, and the local grid's slices. Frames are 1120 x 480.
class EpisodeVideo {
 public:
  static constexpr int kWidth = 1120, kHeight = 480;
  /// Throws apnav::Error naming the file when no writer opens.
  EpisodeVideo(const std::filesystem::path& file, double fps);
  ~EpisodeVideo();
  EpisodeVideo(const EpisodeVideo&) = delete;
  EpisodeVideo& operator=(const EpisodeVideo&) = delete;
  void add(const World& world, const EpisodeLayout& layout, const Perception& perception,
           const std::vector<TrajectorySample>& trajectory, double success_radius, const std::string& title);
  /// Finishes the file (also done by the destructor).
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One line of a curve panel (colour as RGB).
struct CurveSeries {
  std::string name;
  std::vector<double> x, y;
  std::array<unsigned char, 3> rgb{31, 119, 180};
};
/// One plot: its lines share the axes; `unit_range` fixes y to [0, 1] (rates).
struct CurvePanel {
  std::string title;
  std::vector<CurveSeries> series;
  bool unit_range = false;
};
/// A histogram: bars of `counts` over bins `bin_width` wide from 0, their shares of the total
/// labelled, an optional vertical marker at `marker` (e.g. a threshold; NaN: none).
void write_histogram_png(const std::vector<std::int64_t>& counts, double bin_width, const std::string& x_label,
                         double marker, const std::string& title, const std::filesystem::path& file);

/// Learning curves: the panels in two columns, each with its axis ranges labelled and a legend.
void write_curves_png(const std::vector<CurvePanel>& panels, const std::string& x_label, const std::filesystem::path& file);

}  // namespace apnav
