// Mesh worlds: a YAML description naming mesh files (any format assimp reads) with their scale,
// up axis and pose, plus the world's start, goal and navigable bounds.
//
//   name: station_hall
//   meshes:
//     - {file: station_hall.obj, scale: 1.0, up_axis: z, xyz: [0, 0, 0], rpy: [0, 0, 0]}
//   start: [-20.0, -3.0, 1.5]
//   start_yaw: 0.0
//   goal: [21.0, 3.0, 1.5]
//   bounds: {min: [-24, -9, 0], max: [24, 9, 6]}     # optional: default = the meshes' bounding box
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apnav/config/archive.hpp"
#include "apnav/world.hpp"

namespace apnav {

struct MeshPlacement {
  std::filesystem::path file;
  double scale = 1.0;
  std::string up_axis = "auto";
  std::array<double, 3> xyz = {0.0, 0.0, 0.0};
  std::array<double, 3> rpy = {0.0, 0.0, 0.0};
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("file", file, "mesh file (OBJ, STL, DAE, glTF/GLB, PLY), relative to this description", required, file_path);
    a("scale", scale, "uniform scale to metres (e.g. 0.001 for millimetres)", greater_than(0.0));
    a("up_axis", up_axis, "the file's up axis; auto: y for glTF/DAE, z otherwise", one_of({"auto", "y", "z"}));
    a("xyz", xyz, "position in the world (m)");
    a("rpy", rpy, "roll, pitch, yaw in the world (rad), R = Rz(yaw) Ry(pitch) Rx(roll)");
  }
};

struct BoundsConfig {
  std::array<double, 3> min = {0.0, 0.0, 0.0};
  std::array<double, 3> max = {0.0, 0.0, 0.0};
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("min", min, "lowest corner (m)", required);
    a("max", max, "highest corner (m)", required);
  }
  std::string validate() const {
    for (int k = 0; k < 3; ++k)
      if (!(min[k] < max[k])) return "bounds.min must be below bounds.max on every axis";
    return {};
  }
};

struct MeshWorldDescription {
  std::string name;
  std::string description;
  std::vector<MeshPlacement> meshes;
  std::array<double, 3> start = {0.0, 0.0, 0.0};
  double start_yaw = 0.0;
  std::array<double, 3> goal = {0.0, 0.0, 0.0};
  std::optional<BoundsConfig> bounds;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("name", name, "world name", required);
    a("description", description, "one line about the world");
    a("meshes", meshes, "mesh files and their placement", required);
    a("start", start, "start position of the robot (m)", required);
    a("start_yaw", start_yaw, "initial yaw (rad)");
    a("goal", goal, "goal position (m)", required);
    a("bounds", bounds, "navigable region; default: bounding box of the meshes");
  }
  std::string validate() const { return meshes.empty() ? "meshes: at least one mesh is needed" : ""; }
};

/// A loaded mesh world: geometry (shared meshes) and its layout.
struct MeshWorld {
  MeshWorldDescription description;
  std::vector<WorldObject> objects;
  EpisodeLayout layout;
  std::size_t triangles = 0;
};

/// Reads a description and every mesh it names. Throws ConfigError (file/line/key) or ModelError
/// (missing or corrupt mesh, empty scene, start or goal outside the bounds).
MeshWorld load_mesh_world(const std::filesystem::path& description);

/// Is this YAML file a mesh-world description (it has a top-level `meshes` key)?
bool is_mesh_world_file(const std::filesystem::path& yaml);

}  // namespace apnav
