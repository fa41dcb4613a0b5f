// A test-only world plugin: a room 12 m long with a row of pillars, their number a key of its own
// (`pillars`), so evaluation is tested over a swept key of a world apnav does not ship.
#include <fmt/format.h>

#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::test {

struct PillarWorldConfig {
  int pillars = 2;
  double length = 12.0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("pillars", pillars, "pillars in a row between the start and the goal", between(0, 20));
    a("length", length, "room length (m)", between(6.0, 100.0));
  }
};

class PillarWorld final : public WorldGenerator {
 public:
  using Config = PillarWorldConfig;
  explicit PillarWorld(const Config& c) : c_(c) {}
  bool varies_per_episode() const override { return false; }
  void generate(Rng&, World& world, EpisodeLayout& layout) const override {
    world.clear();
    const double L = c_.length, W = 6.0, H = 4.0, t = 0.2;
    auto box = [&](const Vec3& center, const Vec3& size, ObjectClass cls) {
      WorldObject o;
      o.shape = WorldObject::Shape::kBox;
      o.size = size;
      o.T_W_O = Pose::Identity();
      o.T_W_O.translation() = center;
      o.cls = cls;
      world.add(o);
    };
    box({L / 2, 0, -t / 2}, {L + 2 * t, W + 2 * t, t}, ObjectClass::kWall);
    box({-t / 2, 0, H / 2}, {t, W, H}, ObjectClass::kWall);
    box({L + t / 2, 0, H / 2}, {t, W, H}, ObjectClass::kWall);
    box({L / 2, -W / 2 - t / 2, H / 2}, {L, t, H}, ObjectClass::kWall);
    box({L / 2, W / 2 + t / 2, H / 2}, {L, t, H}, ObjectClass::kWall);
    for (int i = 0; i < c_.pillars; ++i)
      box({L * (0.25 + 0.5 * (i + 0.5) / c_.pillars), (i % 2 == 0 ? 0.8 : -0.8), H / 2}, {0.4, 0.4, H}, ObjectClass::kObstacle);
    layout.bounds = Eigen::AlignedBox3d(Vec3(0, -W / 2, 0), Vec3(L, W / 2, H));
    layout.start = Vec3(1.0, 0.0, 1.5);
    layout.goal = Vec3(L - 1.0, 0.0, 1.5);
    layout.start_yaw = 0.0;
  }

 private:
  Config c_;
};

}  // namespace apnav::test

APNAV_PLUGIN(apnav::test::PillarWorld, "test.world.pillars", "test world: a room with a row of pillars")
