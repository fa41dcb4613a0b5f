// apnav.world.mesh: a static world from mesh files (see apnav/mesh_world.hpp for the description
// format). Meshes are loaded once when the plugin is created and shared by every environment.
#include "apnav/mesh_world.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct MeshWorldConfig {
  std::filesystem::path world;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("world", world, "mesh-world description (YAML), relative to the scenario file", required, file_path);
  }
};

class MeshWorldPlugin final : public WorldGenerator {
 public:
  using Config = MeshWorldConfig;
  explicit MeshWorldPlugin(const Config& c) : world_(load_mesh_world(c.world)) {}

  bool varies_per_episode() const override { return false; }
  void generate(Rng& /*rng*/, World& world, EpisodeLayout& layout) const override {
    world.clear();
    for (const auto& o : world_.objects) world.add(o);
    layout = world_.layout;
  }

 private:
  MeshWorld world_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::MeshWorldPlugin, "apnav.world.mesh",
             "static world from mesh files (OBJ/STL/DAE/glTF) with its own start and goal")
