#include "apnav/learning/dce_dataset.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/mesh_world.hpp"
#include "apnav/pictures.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/rng.hpp"

namespace apnav {
namespace fs = std::filesystem;

void collision_image(const DepthFrame& f, const VoxelizedWorld& vw, double radius, std::vector<float>& out) {
  out.assign(f.metres.size(), 0.0f);
  const Eigen::Matrix3d R = f.T_W_C.linear();
  const Vec3 o = f.T_W_C.translation();
  const double min_step = 0.5 * vw.resolution();
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const Vec3 d_c((u + 0.5 - f.cx) / f.fx, (v + 0.5 - f.cy) / f.fy, 1.0);
      const double len = d_c.norm();
      const Vec3 dir = R * (d_c / len);
      const double t_max = f.max_range * len;  // along the ray, for the planar max_range
      double t = 0.0;
      float result = std::numeric_limits<float>::infinity();
      while (t <= t_max) {
        // Clearance is measured between voxel centres; the surface lies within half a voxel of an
        // occupied centre, so half a voxel comes off (keeps the target on the safe side).
        const double gap = vw.clearance_at(o + t * dir) - 0.5 * vw.resolution() - radius;
        if (gap <= 0.0) {
          result = static_cast<float>(t / len);
          break;
        }
        t += std::max(gap, min_step);
      }
      out[static_cast<std::size_t>(v * f.width + u)] = result;
    }
}

namespace {

std::uint16_t encode_mm(float z) {
  if (std::isnan(z)) return 0;
  if (!std::isfinite(z)) return 65535;
  return static_cast<std::uint16_t>(std::clamp(std::lround(z * 1000.0f), 1L, 65534L));
}

struct Writer {
  std::ofstream depth, collision;
  explicit Writer(const fs::path& dir)
      : depth(dir / "depth.u16", std::ios::binary), collision(dir / "collision.u16", std::ios::binary) {
    if (!depth || !collision) throw Error(dir.string() + ": cannot write the dataset files");
  }
  void put(std::ofstream& s, const std::vector<float>& img) {
    std::vector<std::uint16_t> buf(img.size());
    for (std::size_t i = 0; i < img.size(); ++i) buf[i] = encode_mm(img[i]);
    s.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size() * sizeof(std::uint16_t)));
    if (!s) throw Error("dataset write failed (disk full?)");
  }
};

}  // namespace

int write_dce_dataset(const Scenario& scenario, const RobotModel& robot, const PluginRegistry& registry,
                      const DceDatasetOptions& o) {
  if (o.camera.empty()) throw ConfigError("dce dataset: no camera given (the key of a depth sensor in the scenario, such as sensors.NAME)");
  Sensor* camera = nullptr;
  for (const auto& [key_path, sensor] : stage_entries<Sensor>(scenario, "sensors"))
    if (key_path == o.camera) camera = sensor;
  if (camera == nullptr)
    throw ConfigError("dce dataset: scenario '" + scenario.spec().name + "' has no enabled sensor '" + o.camera + "'");
  camera->bind(robot);
  const Plugin* world_plugin = scenario.find("world");
  if (world_plugin == nullptr) throw ConfigError("dce dataset: scenario '" + scenario.spec().name + "' has no world");
  if (o.images <= 0 || o.images_per_world <= 0) throw Error("dce dataset: image counts must be positive");
  // The scenario's world plugin once per value of the swept key (or once as it is).
  std::vector<PluginPtr<WorldGenerator>> generators;
  const std::vector<std::string> values = o.world_key.empty() ? std::vector<std::string>{""} : o.world_values;
  if (values.empty()) throw ConfigError("dce dataset: no values given for the world's '" + o.world_key + "'");
  for (const auto& v : values) {
    config::Node cfg = world_plugin->resolved_config();
    if (!o.world_key.empty()) {
      config::Node* at = config::find_path(cfg, o.world_key);
      if (at == nullptr)
        throw ConfigError(fmt::format("dce dataset: the world plugin '{}' of scenario '{}' has no key '{}'",
                                      world_plugin->plugin_name(), scenario.spec().name, o.world_key));
      *at = config::Node::scalar(v, config::Origin{"dce dataset: " + o.world_key + "=" + v});
    }
    generators.push_back(registry.create_as<WorldGenerator>(world_plugin->plugin_name(), cfg, "world"));
  }
  std::vector<MeshWorld> meshes;
  for (const auto& w : o.mesh_worlds) meshes.push_back(load_mesh_world(w));
  const JointInfo& pitch = robot.joint("camera_pitch_joint");
  const JointInfo& yaw = robot.joint("camera_yaw_joint");

  fs::create_directories(o.out);
  Writer out(o.out);
  auto state = camera->make_state();
  Perception p;
  std::vector<float> coll;
  int written = 0, world_index = 0;
  while (written < o.images) {
    Rng rng(derive_seed(o.seed, static_cast<std::uint64_t>(world_index++), 0xDCE));
    World world;
    EpisodeLayout layout;
    const bool mesh = !meshes.empty() && rng.below(4) == 0;
    if (mesh) {
      const MeshWorld& m = meshes[rng.below(meshes.size())];
      for (const auto& obj : m.objects) world.add(obj);
      layout = m.layout;
    } else {
      generators[rng.below(generators.size())]->generate(rng, world, layout);
    }
    world.finalize();
    VoxelizedWorld vw;
    vw.build(world, layout.bounds, o.voxel, o.robot_radius + 0.5);
    for (int k = 0; k < o.images_per_world && written < o.images; ++k) {
      // A random collision-free pose, camera anywhere within its joint limits.
      VehicleState v;
      for (int attempt = 0; attempt < 200; ++attempt) {
        const Vec3 lo = layout.bounds.min(), hi = layout.bounds.max();
        v.position = Vec3(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z()));
        if (vw.clearance_at(v.position) > o.robot_radius + 0.05) break;
      }
      v.attitude = quat_from_euler(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(-kPi, kPi));
      GimbalState g{rng.uniform(pitch.lower, pitch.upper), rng.uniform(yaw.lower, yaw.upper)};
      camera->reset(*state, rng);
      camera->render(*state, {&world, &v, &g}, p, rng);
      collision_image(p.depth, vw, o.robot_radius, coll);
      out.put(out.depth, p.depth.metres);
      out.put(out.collision, coll);
      if (written < o.previews) {
        write_depth_png(p.depth, o.out / "previews" / fmt::format("{:05d}_depth.png", written));
        DepthFrame c = p.depth;
        c.metres = coll;
        write_depth_png(c, o.out / "previews" / fmt::format("{:05d}_collision.png", written));
      }
      ++written;
    }
  }
  nlohmann::ordered_json meta = {{"count", written},
                                 {"width", p.depth.width},
                                 {"height", p.depth.height},
                                 {"fx", p.depth.fx},
                                 {"fy", p.depth.fy},
                                 {"cx", p.depth.cx},
                                 {"cy", p.depth.cy},
                                 {"min_range", p.depth.min_range},
                                 {"max_range", p.depth.max_range},
                                 {"robot_radius", o.robot_radius},
                                 {"voxel", o.voxel},
                                 {"seed", o.seed},
                                 {"encoding", "uint16 little-endian millimetres; 0 invalid, 65535 no return"},
                                 {"camera", o.camera},
                                 {"world", world_plugin->plugin_name()},
                                 {"world_key", o.world_key},
                                 {"world_values", o.world_key.empty() ? std::vector<std::string>{} : o.world_values}};
  std::vector<std::string> names;
  for (const auto& w : o.mesh_worlds) names.push_back(w.string());
  meta["mesh_worlds"] = names;
  std::ofstream(o.out / "meta.json") << meta.dump(2) << "\n";
  return written;
}

}  // namespace apnav
