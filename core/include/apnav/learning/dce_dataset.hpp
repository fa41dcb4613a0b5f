// Training data for the Deep Collision Encoder (Kulkarni & Alexis 2023): depth images from random
// collision-free poses in random corridors and mesh worlds, each with its collision image: per
// pixel, how far the robot (a sphere of `robot_radius`) can travel along that pixel's ray before it
// touches an obstacle, as planar depth like the depth image itself (so collision <= depth).
//
// Files in the output directory:
//   meta.json      count, width, height, intrinsics, max_range, robot_radius, seed, worlds
//   depth.u16      count x height x width little-endian uint16: depth in mm; 0 invalid; 65535 no return
//   collision.u16  the same layout and encoding for the collision image
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "apnav/mapping/voxelized_world.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/perception.hpp"

namespace apnav {

/// The collision image of `frame` (planar metres, +inf where the robot travels past max_range):
/// sphere tracing along each pixel's ray through the clearance field of `world` (build it with a
/// max_clearance above `robot_radius`). 0 where the camera itself is within `robot_radius` of an
/// obstacle.
void collision_image(const DepthFrame& frame, const VoxelizedWorld& world, double robot_radius, std::vector<float>& out);

struct DceDatasetOptions {
  int images = 2000;
  int images_per_world = 16;
  std::uint64_t seed = 0;
  std::string camera;                  ///< key of the scenario's depth sensor ("sensors.depth")
  /// A key of the scenario's world plugin ("num_obstacles") and its values: one generator each, one
  /// drawn per world. Empty key: the world as the scenario configures it.
  std::string world_key;
  std::vector<std::string> world_values;
  std::vector<std::filesystem::path> mesh_worlds;  ///< mesh worlds mixed in, one world in four
  double robot_radius = 0.3;
  double voxel = 0.05;
  int previews = 0;  ///< write the first N depth / collision pairs as PNG too (previews/)
  std::filesystem::path out;
};

/// Writes the dataset: depth images of the scenario's sensor `camera` from random collision-free
/// poses in worlds of the scenario's world plugin (with `world_key` drawn from `world_values`) and
/// `mesh_worlds`. Returns the number of images written.
int write_dce_dataset(const Scenario& scenario, const RobotModel& robot, const PluginRegistry& registry,
                      const DceDatasetOptions& options);

}  // namespace apnav
