// The Deep Collision Encoder's data: collision images against geometry, the dataset files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apnav/learning/dce_dataset.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "sim_support.hpp"

using apnav::Vec3;

TEST(CollisionImage, IsTheDepthShortenedByTheRobotRadius) {
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  auto cam = apnav::test::make_plugin<apnav::Sensor>("apnav.sensor.depth_camera",
                                                     "noise: false\nmount_position_noise: 0\nmount_rotation_noise_deg: 0\n");
  cam->bind(robot);
  auto st = cam->make_state();
  apnav::Rng rng(1);
  cam->reset(*st, rng);
  apnav::World w;
  apnav::WorldObject wall;
  wall.size = Vec3(0.4, 20, 20);
  wall.T_W_O = apnav::Pose::Identity();
  wall.T_W_O.translation() = Vec3(3.1 + 0.2, 0, 0);  // face at x = 3.1: 3.0 m from the optical centre
  w.add(wall);
  w.finalize();
  apnav::EpisodeLayout layout;
  layout.bounds = Eigen::AlignedBox3d(Vec3(-1, -4, -3), Vec3(4, 4, 3));
  apnav::VoxelizedWorld vw;
  vw.build(w, layout.bounds, 0.05, 0.8);
  apnav::VehicleState v;
  apnav::GimbalState g;
  apnav::Perception p;
  cam->render(*st, {&w, &v, &g}, p, rng);
  std::vector<float> coll;
  apnav::collision_image(p.depth, vw, 0.3, coll);
  const std::size_t centre = static_cast<std::size_t>(67 * 240 + 120);
  EXPECT_NEAR(p.depth.metres[centre], 3.0, 1e-4);
  EXPECT_NEAR(coll[centre], 3.0 - 0.3, 0.05);  // within a voxel of the clearance field
  for (std::size_t i = 0; i < coll.size(); ++i) ASSERT_LE(coll[i], p.depth.metres[i] + 1e-3) << i;
}

TEST(DceDataset, WritesReproducibleFilesOfTheRightSize) {
  apnav::test::TempDir d;
  auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml", {}, apnav::test::builtin_registry());
  apnav::RobotModel robot = apnav::RobotModel::load(s.spec().robot);
  apnav::DceDatasetOptions o;
  o.camera = "sensors.depth";
  o.images = 5;
  o.images_per_world = 2;
  o.seed = 9;
  o.voxel = 0.1;
  o.out = d.path() / "a";
  EXPECT_EQ(apnav::write_dce_dataset(s, robot, apnav::test::builtin_registry(), o), 5);
  o.out = d.path() / "b";
  apnav::write_dce_dataset(s, robot, apnav::test::builtin_registry(), o);
  const auto size = std::filesystem::file_size(d.path() / "a" / "depth.u16");
  EXPECT_EQ(size, 5u * 135u * 240u * 2u);
  EXPECT_EQ(std::filesystem::file_size(d.path() / "a" / "collision.u16"), size);
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(slurp(d.path() / "a" / "collision.u16"), slurp(d.path() / "b" / "collision.u16"));
  EXPECT_THAT(slurp(d.path() / "a" / "meta.json"), ::testing::HasSubstr("\"count\": 5"));
}

TEST(DceDataset, AnyWorldPluginAndAnyCameraSlotServe) {
  // The mesh-world scenario: its world as it is; a key its world lacks, and a camera the scenario
  // does not have, are errors that name them.
  apnav::test::TempDir d;
  auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/worlds/station_hall.yaml", {},
                                 apnav::test::builtin_registry());
  apnav::RobotModel robot = apnav::RobotModel::load(s.spec().robot);
  apnav::DceDatasetOptions o;
  o.camera = "sensors.depth";
  o.images = 3;
  o.images_per_world = 3;
  o.voxel = 0.2;
  o.out = d.path() / "hall";
  EXPECT_EQ(apnav::write_dce_dataset(s, robot, apnav::test::builtin_registry(), o), 3);
  o.world_key = "num_obstacles";
  o.world_values = {"10"};
  o.out = d.path() / "keyed";
  try {
    apnav::write_dce_dataset(s, robot, apnav::test::builtin_registry(), o);
    FAIL() << "no error";
  } catch (const apnav::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("the world plugin 'apnav.world.mesh' of scenario 'station_hall' has no key 'num_obstacles'"));
  }
  o.world_key.clear();
  o.camera = "sensors.left";
  try {
    apnav::write_dce_dataset(s, robot, apnav::test::builtin_registry(), o);
    FAIL() << "no error";
  } catch (const apnav::ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("has no enabled sensor 'sensors.left'"));
  }
}
