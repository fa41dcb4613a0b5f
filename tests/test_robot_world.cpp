// Robot models from URDF, frames, mesh IO, mesh worlds and collision geometry.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apnav/error.hpp"
#include "apnav/math.hpp"
#include "apnav/mesh_world.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/world.hpp"
#include "sim_support.hpp"

using apnav::ModelError;
using apnav::Pose;
using apnav::Quat;
using apnav::RobotModel;
using apnav::Vec3;
using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {
const double kEps = 1e-9;

std::string model_error(const std::string& xml) {
  try {
    (void)RobotModel::parse(xml, "bad.urdf");
  } catch (const ModelError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kMinimalHead = R"(<?xml version="1.0"?><robot name="r">)";
const std::string kGoodBase = R"(<link name="base_link"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>)";
}  // namespace

// ------------------------------------------------------------------ frames
TEST(Frames, EulerComposesZYX) {
  // Yaw +90 deg turns body x into world y (left turn).
  EXPECT_TRUE((apnav::quat_from_euler(0, 0, apnav::kPi / 2) * Vec3::UnitX()).isApprox(Vec3::UnitY(), kEps));
  // Pitch +30 deg puts the nose down: body x -> (cos, 0, -sin).
  const double p = apnav::kPi / 6;
  EXPECT_TRUE((apnav::quat_from_euler(0, p, 0) * Vec3::UnitX()).isApprox(Vec3(std::cos(p), 0, -std::sin(p)), kEps));
  // Roll +30 deg lifts body y: y -> (0, cos, sin).
  EXPECT_TRUE((apnav::quat_from_euler(p, 0, 0) * Vec3::UnitY()).isApprox(Vec3(0, std::cos(p), std::sin(p)), kEps));
  // R = Rz Ry Rx: roll is applied first.
  const Quat q = apnav::quat_from_euler(0.1, 0.2, 0.3);
  const Quat manual = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(0.2, Vec3::UnitY())) *
                      Quat(Eigen::AngleAxisd(0.1, Vec3::UnitX()));
  EXPECT_TRUE(q.isApprox(manual, kEps));
  EXPECT_TRUE(apnav::euler_from_quat(q).isApprox(Vec3(0.1, 0.2, 0.3), 1e-12));
}

TEST(Frames, VehicleFrameKeepsOnlyYaw) {
  const Quat q = apnav::quat_from_euler(0.3, -0.2, 1.1);
  EXPECT_NEAR(apnav::yaw_of(q), 1.1, 1e-12);
  const Quat v = apnav::vehicle_quat(q);
  EXPECT_TRUE((v * Vec3::UnitZ()).isApprox(Vec3::UnitZ(), kEps));
  EXPECT_NEAR(apnav::yaw_of(v), 1.1, 1e-12);
  EXPECT_NEAR(apnav::wrap_angle(3 * apnav::kPi / 2), -apnav::kPi / 2, 1e-12);
}

TEST(Frames, OpticalFrameMapsToBodyAsREP103) {
  const Quat q = apnav::optical_in_link();
  EXPECT_TRUE((q * Vec3::UnitZ()).isApprox(Vec3::UnitX(), kEps));   // optical forward = body x
  EXPECT_TRUE((q * Vec3::UnitX()).isApprox(-Vec3::UnitY(), kEps));  // optical right = body -y
  EXPECT_TRUE((q * Vec3::UnitY()).isApprox(-Vec3::UnitZ(), kEps));  // optical down = body -z
  EXPECT_TRUE(q.toRotationMatrix().isApprox(
      apnav::quat_from_euler(-apnav::kPi / 2, 0, -apnav::kPi / 2).toRotationMatrix(), kEps));
}

// ------------------------------------------------------------------ robot model
TEST(RobotModel, ReadsTheShippedQuadrotor) {
  RobotModel r = RobotModel::load(apnav::test::kRobot);
  EXPECT_EQ(r.base_link(), "base_link");
  EXPECT_NEAR(r.mass(), 2.94, 1e-9);
  ASSERT_EQ(r.collision_shapes().size(), 1u);
  EXPECT_TRUE(r.collision_shapes()[0].size.isApprox(Vec3(0.5, 0.5, 0.5)));
  const auto& pitch = r.joint("camera_pitch_joint");
  EXPECT_EQ(pitch.type, "revolute");
  EXPECT_NEAR(pitch.upper, apnav::kPi / 3, 1e-6);
  EXPECT_NEAR(r.joint("camera_yaw_joint").lower, -apnav::kPi / 4, 1e-6);
  EXPECT_TRUE(r.link_pose("rotor_3").translation().isApprox(Vec3(0.13, 0.13, 0)));
  // The optical frame sits at the mount and looks along body x.
  const Pose T = r.link_pose("camera_optical_frame");
  EXPECT_TRUE(T.translation().isApprox(Vec3(0.10, 0, 0.03), 1e-9));
  EXPECT_TRUE((T.linear() * Vec3::UnitZ()).isApprox(Vec3::UnitX(), 1e-6));
  EXPECT_NEAR(r.bounding_radius(), 0.25 * std::sqrt(3.0), 1e-9);
}

TEST(RobotModel, WideGimbalVariantHasPaperLimits) {
  RobotModel r = RobotModel::load(std::string(APNAV_SOURCE_DIR) + "/robots/apnav_quadrotor_wide_gimbal.urdf");
  EXPECT_NEAR(r.joint("camera_pitch_joint").upper, apnav::kPi / 2, 1e-6);
  EXPECT_NEAR(r.joint("camera_yaw_joint").upper, apnav::kPi / 2, 1e-6);
}

TEST(RobotModel, ReadsTheAuthorsUrdfWithVendorAttributes) {
  RobotModel r = RobotModel::load(std::string(APNAV_SOURCE_DIR) + "/tests/data/robots/aerial_gym/lmf2_model.urdf");
  EXPECT_NEAR(r.mass(), 1.24, 1e-9);
  EXPECT_TRUE(r.has_link("front_left_prop"));
  EXPECT_FALSE(r.has_joint("camera_pitch_joint"));
  EXPECT_THAT([&] {
    try {
      (void)r.joint("camera_pitch_joint");
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), AllOf(HasSubstr("no joint named 'camera_pitch_joint'"), HasSubstr("base_link_to_front_left_prop")));
}

TEST(RobotModel, CompositeInertiaUsesParallelAxes) {
  // Two 1 kg point-like links 1 m either side of the base add 2 kg m^2 about z and y, none about x.
  const std::string xml = kMinimalHead + kGoodBase + R"(
    <link name="a"><inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
    <link name="b"><inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
    <joint name="ja" type="fixed"><parent link="base_link"/><child link="a"/><origin xyz="1 0 0"/></joint>
    <joint name="jb" type="fixed"><parent link="base_link"/><child link="b"/><origin xyz="-1 0 0"/></joint></robot>)";
  RobotModel r = RobotModel::parse(xml, "two.urdf");
  EXPECT_NEAR(r.mass(), 3.0, 1e-12);
  EXPECT_NEAR(r.inertia()(0, 0), 0.01, 1e-12);
  EXPECT_NEAR(r.inertia()(1, 1), 2.01, 1e-12);
  EXPECT_NEAR(r.inertia()(2, 2), 2.02, 1e-12);
}

TEST(RobotModel, BadRobotsAreNamed) {
  EXPECT_THAT(model_error("<robot"), AllOf(HasSubstr("bad.urdf: not a valid URDF")));
  // A joint naming a link that does not exist.
  EXPECT_THAT(model_error(kMinimalHead + kGoodBase +
                          R"(<joint name="j" type="fixed"><parent link="base_link"/><child link="ghost"/></joint></robot>)"),
              AllOf(HasSubstr("bad.urdf: not a valid URDF"), HasSubstr("ghost")));
  // No inertia on the root.
  EXPECT_THAT(model_error(kMinimalHead + R"(<link name="base_link"><collision><geometry><box size="1 1 1"/></geometry></collision></link></robot>)"),
              AllOf(HasSubstr("root link 'base_link' has no <inertial>")));
  // Negative mass.
  EXPECT_THAT(model_error(kMinimalHead + R"(<link name="base_link"><collision><geometry><box size="1 1 1"/></geometry></collision>
      <inertial><mass value="-2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>)"),
              AllOf(HasSubstr("link 'base_link'"), HasSubstr("negative")));
  // Inertia that violates the triangle inequality.
  EXPECT_THAT(model_error(kMinimalHead + R"(<link name="base_link"><collision><geometry><box size="1 1 1"/></geometry></collision>
      <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="1"/></inertial></link></robot>)"),
              HasSubstr("inertia is not physical"));
  // A box with a negative side (its largest side positive): refused with the link and dimension.
  EXPECT_THAT(model_error(kMinimalHead + R"(<link name="base_link"><collision><geometry><box size="0.5 -0.5 0.5"/></geometry></collision>
      <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link></robot>)"),
              AllOf(HasSubstr("link 'base_link': collision box has size -0.5 in dimension 1"), HasSubstr("positive length")));
  // No collision geometry.
  EXPECT_THAT(model_error(kMinimalHead + R"(<link name="base_link">
      <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link></robot>)"),
              HasSubstr("no collision geometry"));
  try {
    (void)RobotModel::load("/no/such/robot.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/no/such/robot.urdf: robot file not found"));
  }
}

TEST(RobotModel, NonFiniteNumbersAreNamedWithTheirLinkAndLine) {
  const std::string inertia = R"(<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>)";
  const std::string box = R"(<collision><geometry><box size="1 1 1"/></geometry></collision>)";
  // NaN or infinite mass (urdfdom alone reads these as mass 0).
  for (const char* mass : {"nan", "inf", "-inf", "1e999"})
    EXPECT_THAT(model_error(kMinimalHead + "<link name=\"base_link\">" + box + "<inertial><mass value=\"" + mass +
                            "\"/>" + inertia + "</inertial></link></robot>"),
                AllOf(HasSubstr("link 'base_link' (line 1): <mass value=\"" + std::string(mass) + "\">"),
                      HasSubstr("expected finite numbers")))
        << mass;
  // NaN inertia on a second link, on its own line.
  EXPECT_THAT(model_error(kMinimalHead + kGoodBase + R"(
      <link name="arm"><inertial><mass value="1"/><inertia ixx="nan" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <joint name="j" type="fixed"><parent link="base_link"/><child link="arm"/></joint></robot>)"),
              HasSubstr("link 'arm' (line 3): <inertia ixx=\"nan\">"));
  // A joint origin with text where a number belongs.
  EXPECT_THAT(model_error(kMinimalHead + kGoodBase + R"(<link name="arm"/>
      <joint name="j" type="fixed"><origin xyz="0 zero 0"/><parent link="base_link"/><child link="arm"/></joint></robot>)"),
              HasSubstr("joint 'j' (line 3): <origin xyz=\"0 zero 0\">"));
}

TEST(RobotModel, DeepNestingAndTooManyLinksAreRefusedWithTheLimit) {
  // 50,000 nested elements crash a recursive XML parser; the nesting is checked first.
  std::string deep = kMinimalHead;
  for (int i = 0; i < 50000; ++i) deep += "<a>";
  EXPECT_THAT(model_error(deep), AllOf(HasSubstr("bad.urdf: line 1: elements nested 65 deep"), HasSubstr("at most 64")));
  std::string many = kMinimalHead + kGoodBase;
  for (int i = 0; i <= 10000; ++i) many += "<link name=\"l" + std::to_string(i) + "\"/>";
  EXPECT_THAT(model_error(many + "</robot>"), HasSubstr("bad.urdf: more than 10000 links; apnav reads robots of at most 10000"));
}

TEST(RobotModel, ALongChainOfLinksSumsItsMasses) {
  // 5,000 links in one chain, each 1 kg and 1 cm further along x: the composite mass and centre of
  // mass come from each link's pose (computed once per link, not once per link and ancestor).
  const int n = 5000;
  std::string xml = kMinimalHead + kGoodBase;
  const std::string inertia = R"(<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>)";
  for (int i = 1; i <= n; ++i) {
    const std::string parent = i == 1 ? "base_link" : "l" + std::to_string(i - 1);
    xml += "<link name=\"l" + std::to_string(i) + "\"><inertial><mass value=\"1\"/>" + inertia + "</inertial></link>";
    xml += "<joint name=\"j" + std::to_string(i) + "\" type=\"fixed\"><origin xyz=\"0.01 0 0\"/><parent link=\"" + parent +
           "\"/><child link=\"l" + std::to_string(i) + "\"/></joint>";
  }
  const RobotModel m = RobotModel::parse(xml + "</robot>", "chain.urdf");
  EXPECT_NEAR(m.mass(), 1.0 + n, 1e-9);
  // Link i sits at 0.01 i m: sum of 0.01 i over i = 1..n, divided by the total mass.
  EXPECT_NEAR(m.center_of_mass().x(), 0.01 * n * (n + 1) / 2.0 / (1.0 + n), 1e-9);
  EXPECT_NEAR(m.link_pose("l" + std::to_string(n)).translation().x(), 0.01 * n, 1e-9);
}

TEST(RobotModel, DevicesAndOversizedRobotFilesAreRefused) {
  EXPECT_THAT([] { (void)RobotModel::load("/dev/zero"); },
              ::testing::ThrowsMessage<ModelError>(HasSubstr("/dev/zero: not a regular file; a robot file must be a file")));
  apnav::test::TempDir d;
  auto big = d.write("big.urdf", kMinimalHead);
  std::filesystem::resize_file(big, (16u << 20) + 1);
  EXPECT_THAT([&] { (void)RobotModel::load(big); },
              ::testing::ThrowsMessage<ModelError>(HasSubstr("big.urdf: robot file is 16.0 MiB; apnav reads robot files of at most 16.0 MiB")));
}

// ------------------------------------------------------------------ meshes
TEST(Meshes, ExportAndLoadBackInEveryFormat) {
  apnav::test::TempDir d;
  apnav::TriangleMesh m;
  Pose T = Pose::Identity();
  T.translation() = Vec3(1.0, 2.0, 3.0);
  apnav::append_box(m, Vec3(2.0, 4.0, 6.0), T);  // spans x [0, 2], y [0, 4], z [0, 6]
  for (const char* ext : {".obj", ".stl", ".ply", ".glb", ".dae"}) {
    const auto file = d.path() / (std::string("box") + ext);
    apnav::export_mesh(m, file);
    auto back = apnav::load_mesh(file);
    const auto b = back->bounds();
    EXPECT_TRUE(b.min().isApprox(Vec3(0, 0, 0), 1e-5) || b.min().norm() < 1e-5) << ext << " min " << b.min().transpose();
    EXPECT_TRUE(b.max().isApprox(Vec3(2, 4, 6), 1e-5)) << ext << " max " << b.max().transpose();
    EXPECT_EQ(back->triangles.size(), 12u) << ext;
  }
  // Units and axes: millimetres scaled, a y-up reading rotates y into z.
  auto mm = apnav::load_mesh(d.path() / "box.obj", 0.001);
  EXPECT_NEAR(mm->bounds().max().z(), 0.006, 1e-7);
  auto yup = apnav::load_mesh(d.path() / "box.obj", 1.0, "y");
  EXPECT_NEAR(yup->bounds().max().z(), 4.0, 1e-5);
  EXPECT_NEAR(yup->bounds().min().y(), -6.0, 1e-5);
}

TEST(Meshes, BadMeshFilesAreNamed) {
  apnav::test::TempDir d;
  auto expect_error = [](const std::filesystem::path& f, const std::string& what) {
    try {
      (void)apnav::load_mesh(f);
      ADD_FAILURE() << "no error for " << f;
    } catch (const ModelError& e) {
      EXPECT_THAT(e.what(), AllOf(HasSubstr(f.string()), HasSubstr(what)));
    }
  };
  expect_error(d.path() / "missing.obj", "mesh file not found");
  expect_error(d.write("corrupt.stl", "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0 \n"), "cannot read mesh");
  expect_error(d.write("empty.obj", "# nothing but a comment\n"), "");
  expect_error(d.write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1\np 2\n"), "");
}

// ------------------------------------------------------------------ mesh worlds
TEST(MeshWorlds, EveryShippedWorldLoadsWithAFreeStartAndGoal) {
  RobotModel robot = RobotModel::load(apnav::test::kRobot);
  for (const char* name : {"cluttered_corridor", "t_corridor", "station_hall"}) {
    auto w = apnav::load_mesh_world(std::string(APNAV_SOURCE_DIR) + "/worlds/" + name + ".yaml");
    EXPECT_EQ(w.description.name, name);
    EXPECT_GT(w.triangles, 100u);
    apnav::World world;
    for (const auto& o : w.objects) world.add(o);
    world.finalize();
    apnav::RobotCollider c(robot);
    Pose at = Pose::Identity();
    at.translation() = w.layout.start;
    EXPECT_FALSE(c.collides(world, at)) << name << ": start collides";
    at.translation() = w.layout.goal;
    EXPECT_FALSE(c.collides(world, at)) << name << ": goal collides";
    at.translation() = Vec3(w.layout.start.x(), w.layout.start.y(), 0.0);  // on the floor
    EXPECT_TRUE(c.collides(world, at)) << name << ": floor not solid";
  }
  auto station = apnav::load_mesh_world(std::string(APNAV_SOURCE_DIR) + "/worlds/station_hall.yaml");
  EXPECT_GT((station.layout.goal - station.layout.start).norm(), 40.0);
  EXPECT_GE(station.layout.bounds.sizes().x(), 40.0);
}

TEST(MeshWorlds, BadDescriptionsAreNamed) {
  apnav::test::TempDir d;
  auto err = [&](const std::string& name, const std::string& text) {
    try {
      (void)apnav::load_mesh_world(d.write(name, text));
    } catch (const apnav::Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_THAT(err("a.yaml", "name: a\nmeshes: [{file: nothere.obj}]\nstart: [0, 0, 0]\ngoal: [1, 0, 0]\n"),
              AllOf(HasSubstr("nothere.obj"), HasSubstr("mesh file not found")));
  EXPECT_THAT(err("b.yaml", "name: b\nmeshes: []\nstart: [0, 0, 0]\ngoal: [1, 0, 0]\n"), HasSubstr("at least one mesh"));
  EXPECT_THAT(err("c.yaml", "name: c\nmeshes: [{file: x.obj, scael: 2}]\nstart: [0, 0, 0]\ngoal: [1, 0, 0]\n"),
              AllOf(HasSubstr("c.yaml:2:31"), HasSubstr("meshes[0].scael"), HasSubstr("did you mean 'scale'")));
  d.write("box.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_THAT(err("e.yaml", "name: e\nmeshes: [{file: box.obj}]\nstart: [0, 0, 0]\ngoal: [9, 0, 0]\n"),
              HasSubstr("goal (9, 0, 0) lies outside the world bounds"));
}

// ------------------------------------------------------------------ collision geometry
namespace {
apnav::World wall_world(double face_x) {
  apnav::World w;
  apnav::WorldObject wall;
  wall.size = Vec3(0.2, 20, 20);
  wall.T_W_O = Pose::Identity();
  wall.T_W_O.translation() = Vec3(face_x + 0.1, 0, 0);
  w.add(wall);
  w.finalize();
  return w;
}
Pose at(double x, double y = 0, double z = 0, double yaw = 0) {
  Pose T = Pose::Identity();
  T.linear() = apnav::quat_from_euler(0, 0, yaw).toRotationMatrix();
  T.translation() = Vec3(x, y, z);
  return T;
}
}  // namespace

TEST(Collision, GrazeIsNotContactButOverlapIs) {
  RobotModel robot = RobotModel::load(apnav::test::kRobot);
  apnav::RobotCollider c(robot);
  apnav::World w = wall_world(1.0);
  EXPECT_FALSE(c.collides(w, at(1.0 - 0.25 - 0.01)));   // 1 cm gap
  EXPECT_FALSE(c.collides(w, at(1.0 - 0.25 - 1e-4)));   // 0.1 mm gap
  EXPECT_TRUE(c.collides(w, at(1.0 - 0.25 + 1e-4)));    // 0.1 mm overlap
  // Rotated by 45 deg the cube reaches 0.25 * sqrt(2) forward.
  EXPECT_TRUE(c.collides(w, at(1.0 - 0.34, 0, 0, apnav::kPi / 4)));
  EXPECT_FALSE(c.collides(w, at(1.0 - 0.36, 0, 0, apnav::kPi / 4)));
}

TEST(Collision, MeshAndPrimitiveAgree) {
  RobotModel robot = RobotModel::load(apnav::test::kRobot);
  apnav::RobotCollider c(robot);
  auto mesh = std::make_shared<apnav::TriangleMesh>();
  apnav::append_box(*mesh, Vec3(1, 1, 1), Pose::Identity());
  apnav::World prim, tri;
  apnav::WorldObject box;
  box.size = Vec3(1, 1, 1);
  prim.add(box);
  prim.finalize();
  apnav::WorldObject mo;
  mo.shape = apnav::WorldObject::Shape::kMesh;
  mo.mesh = mesh;
  tri.add(mo);
  tri.finalize();
  // Both report the surface contact the same way (a pose fully inside a closed mesh touches no
  // triangle, so poses here always cross the surface).
  for (double x : {0.80, 0.76, 0.74, 0.6}) EXPECT_EQ(c.collides(prim, at(x)), c.collides(tri, at(x))) << x;
  EXPECT_FALSE(c.collides(tri, at(0.76)));
  EXPECT_TRUE(c.collides(tri, at(0.74)));
}

TEST(RobotModel, JointsThatFormALoopAreRefusedNamingALink) {
  // A joint whose parent is its own child, and a ring of two: fuzzing found the first (an endless
  // walk to the root, and urdfdom's model a cycle of shared pointers).
  const std::string head = "<robot name=\"r\"><link name=\"base\"><inertial><mass value=\"1\"/>"
                           "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
                           "<link name=\"a\"/><link name=\"b\"/>";
  auto joint = [](const char* name, const char* parent, const char* child) {
    return std::string("<joint name=\"") + name + "\" type=\"fixed\"><parent link=\"" + parent + "\"/><child link=\"" +
           child + "\"/></joint>";
  };
  for (const std::string& joints : {joint("j", "base", "a") + joint("self", "b", "b"),
                                    joint("j", "base", "a") + joint("ab", "a", "b") + joint("ba", "b", "a")}) {
    try {
      apnav::RobotModel::parse(head + joints + "</robot>", "loop.urdf");
      FAIL() << "no error for " << joints;
    } catch (const apnav::Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("loop.urdf: the joints form a loop through link"));
    }
  }
}
