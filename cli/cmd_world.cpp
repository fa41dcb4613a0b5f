// apnav world export: writes the shipped mesh worlds (mesh through assimp + description YAML).
// The geometry is built from boxes here so that it is reproducible from the source; the files it
// writes are loaded back through assimp like any user mesh.
#include <fmt/format.h>

#include <fstream>
#include <functional>
#include <iostream>

#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/mesh_world.hpp"
#include "apnav/world.hpp"
#include "cli.hpp"

namespace apnav::cli {
namespace {

struct ShippedWorld {
  std::string name;
  std::string description;
  TriangleMesh mesh;
  Vec3 start, goal;
  double start_yaw = 0.0;
  Eigen::AlignedBox3d bounds;
};

void box(TriangleMesh& m, double cx, double cy, double cz, double sx, double sy, double sz, double yaw = 0.0) {
  Pose T = Pose::Identity();
  T.linear() = quat_from_euler(0, 0, yaw).toRotationMatrix();
  T.translation() = Vec3(cx, cy, cz);
  append_box(m, Vec3(sx, sy, sz), T);
}

// Floor, two side walls, end walls and a ceiling around [x0, x1] x [y0, y1] x [0, h].
void room(TriangleMesh& m, double x0, double x1, double y0, double y1, double h, double t = 0.2) {
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1), lx = x1 - x0 + 2 * t, ly = y1 - y0 + 2 * t;
  box(m, cx, cy, -0.5 * t, lx, ly, t);
  box(m, cx, cy, h + 0.5 * t, lx, ly, t);
  box(m, cx, y0 - 0.5 * t, 0.5 * h, lx, t, h);
  box(m, cx, y1 + 0.5 * t, 0.5 * h, lx, t, h);
  box(m, x0 - 0.5 * t, cy, 0.5 * h, t, ly, h);
  box(m, x1 + 0.5 * t, cy, 0.5 * h, t, ly, h);
}

// The paper's real-world corridor in spirit: 15 m x 3 m, 3 m high, with panels and boxes.
ShippedWorld cluttered_corridor() {
  ShippedWorld w{"cluttered_corridor", "15 m x 3 m corridor, 3 m high, with panels, boxes and a pillar", {}, {}, {}, 0.0, {}};
  room(w.mesh, 0.0, 15.0, -1.5, 1.5, 3.0);
  box(w.mesh, 3.0, 0.75, 1.0, 0.1, 1.5, 2.0);      // panel from the left wall
  box(w.mesh, 5.5, -0.8, 0.6, 0.6, 0.6, 1.2);      // crate on the right
  box(w.mesh, 7.0, -0.6, 1.1, 0.1, 1.8, 2.2, 0.3); // slanted panel
  box(w.mesh, 8.8, 0.9, 0.4, 0.8, 0.8, 0.8);       // box on the left
  box(w.mesh, 10.5, 0.0, 1.5, 0.3, 0.3, 3.0);      // pillar in the middle
  box(w.mesh, 12.3, -0.7, 1.0, 0.1, 1.6, 2.0);     // panel from the right wall
  box(w.mesh, 13.4, 1.0, 0.25, 0.5, 0.5, 0.5);     // small box
  w.start = Vec3(0.8, 0.0, 1.2);
  w.goal = Vec3(14.2, 0.0, 1.2);
  w.bounds = Eigen::AlignedBox3d(Vec3(0.0, -1.5, 0.0), Vec3(15.0, 1.5, 3.0));
  return w;
}

// A T-shaped corridor: a 12 m stem ending in a 14 m crossbar; the goal is down the left branch.
ShippedWorld t_corridor() {
  ShippedWorld w{"t_corridor", "T-shaped corridor: 12 m stem, 14 m crossbar, 2.5 m wide, 3 m high", {}, {}, {}, 0.0, {}};
  TriangleMesh& m = w.mesh;
  const double h = 3.0, t = 0.2, half = 1.25;
  // Floor and ceiling slabs over the whole T.
  for (double z : {-0.5 * t, h + 0.5 * t}) {
    box(m, 6.0, 0.0, z, 12.0, 2 * half, t);
    box(m, 12.0 + half, 0.0, z, 2 * half, 14.0, t);
  }
  // Stem walls (x in [0, 12]), the stem's end wall, the crossbar's walls.
  box(m, 6.0, -half - 0.5 * t, 0.5 * h, 12.0, t, h);
  box(m, 6.0, half + 0.5 * t, 0.5 * h, 12.0, t, h);
  box(m, -0.5 * t, 0.0, 0.5 * h, t, 2 * half, h);
  box(m, 12.0 + 2 * half + 0.5 * t, 0.0, 0.5 * h, t, 14.0 + 2 * t, h);  // far wall of the crossbar
  box(m, 12.0 - 0.5 * t, 0.5 * (half + 7.0), 0.5 * h, t, 7.0 - half, h);    // near wall, left part
  box(m, 12.0 - 0.5 * t, -0.5 * (half + 7.0), 0.5 * h, t, 7.0 - half, h);   // near wall, right part
  box(m, 12.0 + half, 7.0 + 0.5 * t, 0.5 * h, 2 * half + 2 * t, t, h);      // left end
  box(m, 12.0 + half, -7.0 - 0.5 * t, 0.5 * h, 2 * half + 2 * t, t, h);     // right end
  // Clutter: two panels in the stem, a box at the junction, a panel in the left branch.
  box(m, 4.0, 0.6, 1.0, 0.1, 1.3, 2.0);
  box(m, 8.0, -0.6, 1.0, 0.1, 1.3, 2.0);
  box(m, 13.6, -1.5, 0.4, 0.8, 0.8, 0.8);
  box(m, 12.6, 4.0, 1.0, 1.2, 0.1, 2.0);
  w.start = Vec3(1.0, 0.0, 1.2);
  w.start_yaw = 0.0;
  w.goal = Vec3(12.0 + half, 6.0, 1.2);
  w.bounds = Eigen::AlignedBox3d(Vec3(0.0, -7.0, 0.0), Vec3(12.0 + 2 * half, 7.0, h));
  return w;
}

// A station hall standing in for the paper's Gazebo train station: a 48 m platform between two
// tracks, pillars, benches and kiosks under an 8 m roof. Start and goal ~42.5 m apart, each next
// to one track.
ShippedWorld station_hall() {
  ShippedWorld w{"station_hall", "station hall: 48 m platform between two tracks, pillars, benches, kiosks", {}, {}, {}, 0.0, {}};
  TriangleMesh& m = w.mesh;
  const double L = 60.0, W = 20.0, H = 8.0;
  room(m, -0.5 * L, 0.5 * L, -0.5 * W, 0.5 * W, H);
  // Platform: 48 m x 8 m, 1 m high; track beds either side (rails and sleepers on the floor).
  box(m, 0.0, 0.0, 0.5, 48.0, 8.0, 1.0);
  for (double side : {-1.0, 1.0}) {
    const double yc = side * 6.5;
    for (double dy : {-0.72, 0.72}) box(m, 0.0, yc + dy, 0.08, L, 0.07, 0.16);  // rails
    for (double x = -29.0; x <= 29.0; x += 2.0) box(m, x, yc, 0.05, 0.25, 2.4, 0.1);  // sleepers
    for (double x = -22.0; x <= 22.0; x += 8.0) box(m, x, side * 2.8, 4.5, 0.6, 0.6, 7.0);  // pillars
    for (double x = -18.0; x <= 18.0; x += 8.0) box(m, x, side * 1.6, 1.25, 2.0, 0.5, 0.5);  // benches
  }
  box(m, -6.0, 0.0, 2.2, 3.0, 2.0, 2.4);   // kiosk
  box(m, 10.0, 0.0, 2.0, 2.0, 1.5, 2.0);   // ticket machines
  box(m, 0.0, 0.0, 6.6, 40.0, 0.4, 0.6);   // overhead sign gantry
  w.start = Vec3(-21.0, -2.6, 2.5);
  w.goal = Vec3(21.0, 2.6, 2.5);
  w.bounds = Eigen::AlignedBox3d(Vec3(-0.5 * L, -0.5 * W, 0.0), Vec3(0.5 * L, 0.5 * W, H));
  return w;
}

void write_world(const ShippedWorld& w, const std::filesystem::path& dir) {
  apnav::make_directories(dir);
  const auto mesh_file = dir / (w.name + ".obj");
  export_mesh(w.mesh, mesh_file);
  const auto yaml = dir / (w.name + ".yaml");
  std::ofstream out(yaml);
  if (!out) throw Error(yaml.string() + ": cannot write");
  auto v3 = [](const Vec3& v) { return fmt::format("[{:.3f}, {:.3f}, {:.3f}]", v.x(), v.y(), v.z()); };
  out << "# Written by `apnav world export " << w.name << "`; the mesh is loaded back through assimp.\n";
  out << "name: " << w.name << "\n";
  out << "description: \"" << w.description << "\"\n";
  out << "meshes:\n  - {file: " << w.name << ".obj, scale: 1.0, up_axis: z, xyz: [0, 0, 0], rpy: [0, 0, 0]}\n";
  out << "start: " << v3(w.start) << "\n";
  out << fmt::format("start_yaw: {:.4f}\n", w.start_yaw);
  out << "goal: " << v3(w.goal) << "\n";
  out << "bounds: {min: " << v3(w.bounds.min()) << ", max: " << v3(w.bounds.max()) << "}\n";
  if (!out) throw Error(yaml.string() + ": write failed");
  std::cout << fmt::format("wrote {} ({} triangles) and {}\n", mesh_file.string(), w.mesh.triangles.size(), yaml.string());
}

}  // namespace

void add_world_command(CLI::App& app, const GlobalOptions& /*g*/) {
  auto* world = app.add_subcommand("world", "shipped mesh worlds");
  world->require_subcommand(1);
  auto* exp = world->add_subcommand("export", "write a shipped mesh world (mesh + description) to a directory");
  struct Opts {
    std::vector<std::string> names;
    std::string out = "worlds";
  };
  auto o = std::make_shared<Opts>();
  exp->add_option("names", o->names, "cluttered_corridor, t_corridor, station_hall or all")->required();
  exp->add_option("--out", o->out, "output directory");
  exp->callback([o] {
    const std::vector<std::pair<std::string, std::function<ShippedWorld()>>> all = {
        {"cluttered_corridor", cluttered_corridor}, {"t_corridor", t_corridor}, {"station_hall", station_hall}};
    for (const auto& name : o->names) {
      bool found = false;
      for (const auto& [n, make] : all) {
        if (name == n || name == "all") {
          write_world(make(), o->out);
          found = true;
        }
      }
      if (!found) throw Error("world export: unknown world '" + name + "'; expected cluttered_corridor, t_corridor, station_hall or all");
    }
  });
}

}  // namespace apnav::cli
