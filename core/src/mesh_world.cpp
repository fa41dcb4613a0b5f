#include "apnav/mesh_world.hpp"

#include <fmt/format.h>

#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"

namespace apnav {

MeshWorld load_mesh_world(const std::filesystem::path& file) {
  MeshWorld w;
  w.description = config::parse<MeshWorldDescription>(config::load_yaml_file(file), "");
  Eigen::AlignedBox3d all;
  for (const auto& m : w.description.meshes) {
    WorldObject o;
    o.shape = WorldObject::Shape::kMesh;
    o.cls = ObjectClass::kStructure;
    o.mesh = load_mesh(m.file, m.scale, m.up_axis);
    o.T_W_O = Pose::Identity();
    o.T_W_O.linear() = quat_from_euler(m.rpy[0], m.rpy[1], m.rpy[2]).toRotationMatrix();
    o.T_W_O.translation() = Vec3(m.xyz[0], m.xyz[1], m.xyz[2]);
    all.extend(o.world_bounds());
    w.triangles += o.mesh->triangles.size();
    w.objects.push_back(std::move(o));
  }
  const auto& d = w.description;
  w.layout.start = Vec3(d.start[0], d.start[1], d.start[2]);
  w.layout.goal = Vec3(d.goal[0], d.goal[1], d.goal[2]);
  w.layout.start_yaw = d.start_yaw;
  w.layout.bounds = d.bounds ? Eigen::AlignedBox3d(Vec3(d.bounds->min[0], d.bounds->min[1], d.bounds->min[2]),
                                                   Vec3(d.bounds->max[0], d.bounds->max[1], d.bounds->max[2]))
                             : all;
  if (!w.layout.bounds.contains(w.layout.start))
    throw ModelError(fmt::format("{}: start ({}, {}, {}) lies outside the world bounds", file.string(), d.start[0],
                                 d.start[1], d.start[2]));
  if (!w.layout.bounds.contains(w.layout.goal))
    throw ModelError(fmt::format("{}: goal ({}, {}, {}) lies outside the world bounds", file.string(), d.goal[0],
                                 d.goal[1], d.goal[2]));
  return w;
}

bool is_mesh_world_file(const std::filesystem::path& yaml) {
  try {
    config::Node n = config::load_yaml_file(yaml);
    return n.is_map() && n.find("meshes") != nullptr;
  } catch (const ConfigError&) {
    return false;
  }
}

}  // namespace apnav
