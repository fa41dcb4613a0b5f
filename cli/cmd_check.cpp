// apnav check: validates a scenario, a robot URDF or a mesh world without running anything.
#include <fmt/format.h>

#include <iostream>

#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/mesh_world.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/world.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/vec_env.hpp"
#include "cli.hpp"

namespace apnav::cli {
namespace {

std::string lower_ext(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void check_scenario(const std::string& file, const std::vector<std::string>& sets, const GlobalOptions& g) {
  auto registry = make_registry(g);
  Scenario s = Scenario::load(file, sets, *registry);
  int enabled = 0;
  for (const auto& p : s.plugins()) enabled += p.enabled ? 1 : 0;
  if (const config::Node own = config::load_yaml_file(file); own.is_null() || (own.is_map() && own.entries().empty()))
    throw ConfigError(file + ": the scenario is empty (expected at least `extends:`, `robot:` or a plugin slot such "
                             "as `world:`)");
  std::cout << fmt::format("{}: ok: scenario '{}', {} plugins ({} enabled), composed from {} file(s)\n", file,
                           s.spec().name, s.plugins().size(), enabled, s.files().size());
  for (const auto& p : s.plugins())
    std::cout << fmt::format("  {:<28} {:<32} {}\n", p.key_path, p.info->name, p.enabled ? "" : "(disabled)");
  // What `apnav run` needs that this file leaves to a scenario extending it.
  std::string missing;
  if (s.spec().robot.empty()) missing += " robot,";
  for (const char* slot : {"world", "dynamics", "controller"})
    if (s.find(slot) == nullptr) missing += fmt::format(" {},", slot);
  if (!missing.empty()) {
    missing.pop_back();
    std::cout << fmt::format("  not runnable on its own: no{} (a fragment for `extends:`)\n", missing);
  }
  if (!s.spec().robot.empty()) {
    RobotModel robot = RobotModel::load(s.spec().robot);
    std::cout << fmt::format("  robot {}: ok ({}, {:.3g} kg)\n", s.spec().robot.string(), robot.name(), robot.mass());
    // Bind every plugin to the robot and build one episode: rotor links, camera joints and the
    // world are checked too.
    if (s.find("world") != nullptr && s.find("dynamics") != nullptr && s.find("controller") != nullptr) {
      VecEnv::Options o;
      o.num_envs = 1;
      o.threads = 1;
      VecEnv env(s, robot, o);
      std::cout << fmt::format("  simulation: ok (observation {} values{})\n", env.state_dim(),
                               env.observations().grid != nullptr ? " + the 21^3 grid" : "");
    }
  }
}

void check_robot(const std::string& file) {
  RobotModel robot = RobotModel::load(file);
  std::cout << file << ": ok: " << robot.summary();
}

void check_mesh(const std::string& file) {
  auto mesh = load_mesh(file);
  const auto b = mesh->bounds();
  std::cout << fmt::format("{}: ok: {} vertices, {} triangles, bounds ({:.3g}, {:.3g}, {:.3g}) .. ({:.3g}, {:.3g}, {:.3g}) m\n",
                           file, mesh->vertices.size(), mesh->triangles.size(), b.min().x(), b.min().y(), b.min().z(),
                           b.max().x(), b.max().y(), b.max().z());
}

void check_mesh_world(const std::string& file) {
  MeshWorld w = load_mesh_world(file);
  World world;
  for (const auto& o : w.objects) world.add(o);
  world.finalize();
  const auto& b = w.layout.bounds;
  std::cout << fmt::format("{}: ok: mesh world '{}', {} mesh(es), {} triangles, bounds ({:.3g}, {:.3g}, {:.3g}) .. "
                           "({:.3g}, {:.3g}, {:.3g}) m, start-goal {:.1f} m\n",
                           file, w.description.name, w.objects.size(), w.triangles, b.min().x(), b.min().y(),
                           b.min().z(), b.max().x(), b.max().y(), b.max().z(), (w.layout.goal - w.layout.start).norm());
}

}  // namespace

void add_check_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("check", "validate scenario files (.yaml), robots (.urdf) or mesh worlds");
  struct Opts {
    std::vector<std::string> files;
    std::vector<std::string> sets;
  };
  auto opts = std::make_shared<Opts>();
  cmd->add_option("files", opts->files, "files to check")->required();
  cmd->add_option("--set", opts->sets, "override for scenario files: KEY.PATH=VALUE (repeatable)");
  cmd->callback([opts, &g] {
    for (const auto& f : opts->files) {
      const std::string ext = lower_ext(f);
      if (ext == ".yaml" || ext == ".yml") {
        if (is_mesh_world_file(f)) check_mesh_world(f);
        else check_scenario(f, opts->sets, g);
      } else if (ext == ".urdf") {
        check_robot(f);
      } else if (ext == ".obj" || ext == ".stl" || ext == ".dae" || ext == ".gltf" || ext == ".glb" || ext == ".ply" ||
                 ext == ".fbx" || ext == ".3ds") {
        check_mesh(f);
      } else {
        throw Error(f + ": cannot check files of type '" + ext +
                    "'; expected a scenario or mesh-world description (.yaml), a robot (.urdf) or a mesh "
                    "(.obj, .stl, .dae, .gltf, .glb, .ply)");
      }
    }
  });
}

}  // namespace apnav::cli
