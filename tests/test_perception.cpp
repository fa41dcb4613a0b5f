// Depth camera, camera servo, occupancy mapping, local grid and ground-truth exploration, against
// analytic expectations.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "apnav/mapping/reference_map.hpp"
#include "apnav/mapping/voxelized_world.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/sim/vec_env.hpp"
#include "apnav/sim/critic_features.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "clearance_reference.hpp"
#include "sim_support.hpp"

using apnav::GimbalState;
using apnav::LocalGrid;
using apnav::Perception;
using apnav::Pose;
using apnav::Vec3;
using ::testing::HasSubstr;

namespace {

apnav::WorldObject box_at(const Vec3& center, const Vec3& size, double yaw = 0) {
  apnav::WorldObject o;
  o.size = size;
  o.T_W_O = Pose::Identity();
  o.T_W_O.linear() = apnav::quat_from_euler(0, 0, yaw).toRotationMatrix();
  o.T_W_O.translation() = center;
  return o;
}

struct Camera {
  apnav::RobotModel robot = apnav::RobotModel::load(apnav::test::kRobot);
  apnav::PluginPtr<apnav::Sensor> cam;
  std::unique_ptr<apnav::PluginState> state;
  apnav::Rng rng{1};
  explicit Camera(const std::string& cfg = "noise: false\nmount_position_noise: 0\nmount_rotation_noise_deg: 0\n")
      : cam(apnav::test::make_plugin<apnav::Sensor>("apnav.sensor.depth_camera", cfg)) {
    cam->bind(robot);
    state = cam->make_state();
    cam->reset(*state, rng);
  }
  Perception render(const apnav::World& w, const apnav::VehicleState& v, GimbalState g = {}) {
    Perception p;
    cam->render(*state, {&w, &v, &g}, p, rng);
    return p;
  }
};

// The optical centre of the default robot at identity attitude: the mount (0.10, 0, 0.03).
const Vec3 kMount(0.10, 0.0, 0.03);

apnav::World world_of(std::initializer_list<apnav::WorldObject> objs) {
  apnav::World w;
  for (const auto& o : objs) w.add(o);
  w.finalize();
  return w;
}

}  // namespace

TEST(DepthCamera, PlanarDepthToAPerpendicularWallIsConstant) {
  Camera c;
  // Wall face at x = 3.0: planar depth from the optical centre is 2.9 at every pixel.
  auto w = world_of({box_at(Vec3(3.0 + 0.5, 0, 0), Vec3(1.0, 40, 40))});
  apnav::VehicleState v;
  auto p = c.render(w, v);
  ASSERT_EQ(p.depth.width, 240);
  ASSERT_EQ(p.depth.height, 135);
  EXPECT_NEAR(p.depth.fx, 120.0 / std::tan(87.0 / 2 * apnav::kPi / 180), 1e-3);
  for (float z : p.depth.metres) ASSERT_NEAR(z, 3.0 - kMount.x(), 1e-4);
  EXPECT_NEAR(p.depth.normalized(0), 0.29f, 1e-5);
}

TEST(DepthCamera, DepthToAnAngledWallMatchesTheRayPlaneIntersection) {
  Camera c;
  const double yaw = 0.5;  // the wall's normal turned 0.5 rad about z
  const Vec3 n(std::cos(yaw), std::sin(yaw), 0);
  const Vec3 face_point(3.0, 0.0, 0.0);
  auto w = world_of({box_at(face_point + 0.5 * n, Vec3(1.0, 40, 40), yaw)});
  apnav::VehicleState v;
  auto p = c.render(w, v);
  const auto& f = p.depth;
  for (auto [u, vv] : {std::pair{0, 0}, std::pair{120, 67}, std::pair{239, 134}, std::pair{30, 100}}) {
    // Optical ray (x right, y down, z forward) in the body frame: z -> x, x -> -y, y -> -z.
    const Vec3 d_c((u + 0.5 - f.cx) / f.fx, (vv + 0.5 - f.cy) / f.fy, 1.0);
    const Vec3 d(d_c.z(), -d_c.x(), -d_c.y());
    const double t = n.dot(face_point - kMount) / n.dot(d);  // planar depth: d has unit optical z
    EXPECT_NEAR(f.metres[static_cast<std::size_t>(vv * f.width + u)], t, 2e-4) << u << "," << vv;
  }
}

TEST(DepthCamera, FieldOfViewEdges) {
  Camera c;
  apnav::VehicleState v;
  // A thin pole 2 m away at 42 deg left of the axis is inside the 87 deg field of view...
  auto pole = [&](double deg) {
    const double a = deg * apnav::kPi / 180;
    return world_of({box_at(kMount + 2.0 * Vec3(std::cos(a), std::sin(a), 0), Vec3(0.02, 0.02, 4.0))});
  };
  auto seen = [&](const apnav::World& w) {
    auto p = c.render(w, v);
    int n = 0;
    for (float z : p.depth.metres) n += std::isfinite(z) ? 1 : 0;
    return n;
  };
  EXPECT_GT(seen(pole(42.0)), 0);
  EXPECT_GT(seen(pole(-42.0)), 0);
  // ...and at 45 deg it is outside.
  EXPECT_EQ(seen(pole(45.0)), 0);
  EXPECT_EQ(seen(pole(-45.0)), 0);
}

TEST(RayScene, PacketsOfEitherWidthFindTheDistancesOfSingleRays) {
  // Rays from inside a cluttered box in every direction, some lanes off and some ranges short: a
  // 16-wide packet, two 8-wide ones (what an AVX2 CPU runs) and rtcIntersect1 per ray agree.
  auto w = world_of({box_at(Vec3(2, 0, 0), Vec3(0.5, 3, 3)), box_at(Vec3(-1.5, 1, 0.5), Vec3(1, 1, 1), 0.6),
                     box_at(Vec3(0, -2.5, 0), Vec3(6, 0.4, 6)), box_at(Vec3(0.3, 0.8, -1.2), Vec3(0.7, 0.3, 0.9), 1.1)});
  const apnav::RayScene& scene = w.ray_scene();
  apnav::Rng rng(7);
  int hits = 0, misses = 0;
  for (int p = 0; p < 64; ++p) {
    apnav::RayPacket16 pk;
    for (int l = 0; l < 16; ++l) {
      const Eigen::Vector3f d(static_cast<float>(rng.normal()), static_cast<float>(rng.normal()), static_cast<float>(rng.normal()));
      pk.set(l, Eigen::Vector3f(0.1f, -0.2f, 0.05f), d, (l % 5 == 0) ? 0.5f : 20.0f, l % 7 != 3);
    }
    alignas(64) float native[16], w8[16], w16[16];
    scene.intersect16(pk, native);
    scene.intersect16(pk, w8, apnav::PacketWidth::k8);
    scene.intersect16(pk, w16, apnav::PacketWidth::k16);
    for (int l = 0; l < 16; ++l) {
      const float one = pk.valid[l] != 0 ? scene.intersect1(Eigen::Vector3f(pk.ox[l], pk.oy[l], pk.oz[l]),
                                                            Eigen::Vector3f(pk.dx[l], pk.dy[l], pk.dz[l]), pk.tfar[l])
                                         : std::numeric_limits<float>::infinity();
      for (const float t : {native[l], w8[l], w16[l]}) {
        if (std::isinf(one)) {
          EXPECT_TRUE(std::isinf(t)) << "packet " << p << " lane " << l << ": " << t;
        } else {
          EXPECT_NEAR(t, one, 1e-5f * one) << "packet " << p << " lane " << l;
        }
      }
      (std::isinf(one) ? misses : hits) += 1;
    }
  }
  EXPECT_GT(hits, 300);   // most rays hit something, and some do not (short ranges, off lanes)
  EXPECT_GT(misses, 100);
}

TEST(RayScene, WallsTestedAnalyticallyFindWhatTheirTrianglesWould) {
  // A room of axis-aligned wall slabs (tested analytically), a turned wall slab (which is not) and
  // obstacles; the same objects all as obstacles (all triangles in the BVH) are the reference. Rays
  // from inside the room, from inside a wall slab, along the axes and with short ranges.
  auto wall = [](const Vec3& c, const Vec3& s, double yaw = 0) {
    apnav::WorldObject o = box_at(c, s, yaw);
    o.cls = apnav::ObjectClass::kWall;
    return o;
  };
  const std::vector<apnav::WorldObject> objects = {
      wall(Vec3(-0.1, 0, 1.5), Vec3(0.2, 20, 20)),  wall(Vec3(10.1, 0, 1.5), Vec3(0.2, 20, 20)),
      wall(Vec3(5, -3.1, 1.5), Vec3(20, 0.2, 20)),  wall(Vec3(5, 3.1, 1.5), Vec3(20, 0.2, 20)),
      wall(Vec3(5, 0, -0.1), Vec3(20, 20, 0.2)),    wall(Vec3(7, 1, 1), Vec3(0.2, 2, 2), 0.3),
      box_at(Vec3(3, 0.5, 1), Vec3(0.6, 0.6, 2)),   box_at(Vec3(5, -1, 2), Vec3(1, 0.3, 0.4), 0.7)};
  apnav::World walls, reference, rest;  // rest: what the BVH holds (to count the hits on analytic walls)
  for (auto o : objects) {
    walls.add(o);
    if (o.cls != apnav::ObjectClass::kWall || o.T_W_O.linear() != Eigen::Matrix3d::Identity()) rest.add(o);
    o.cls = apnav::ObjectClass::kObstacle;
    reference.add(o);
  }
  for (auto* w : {&walls, &reference, &rest}) w->finalize();
  ASSERT_EQ(walls.ray_scene().analytic_walls(), 5) << "the turned slab stays in the BVH";
  ASSERT_EQ(reference.ray_scene().analytic_walls(), 0);
  apnav::Rng rng(11);
  int hits = 0, misses = 0, on_walls = 0;
  for (int p = 0; p < 96; ++p) {
    apnav::RayPacket16 pk;
    for (int l = 0; l < 16; ++l) {
      Eigen::Vector3f o(static_cast<float>(rng.uniform(0.2, 9.8)), static_cast<float>(rng.uniform(-2.8, 2.8)),
                        static_cast<float>(rng.uniform(0.1, 4.0)));
      if (l == 1) o.x() = -0.05f;  // inside the first slab
      Eigen::Vector3f d(static_cast<float>(rng.normal()), static_cast<float>(rng.normal()), static_cast<float>(rng.normal()));
      if (l == 2) d = Eigen::Vector3f(p % 2 == 0 ? 1.0f : -1.0f, 0, 0);
      if (l == 3) d = Eigen::Vector3f(0, 0, p % 2 == 0 ? 0.5f : -2.0f);
      pk.set(l, o, d, (l % 5 == 0) ? 0.7f : 30.0f, l % 7 != 6);
    }
    alignas(64) float ours[16], ours8[16], ref[16];
    walls.ray_scene().intersect16(pk, ours);
    walls.ray_scene().intersect16(pk, ours8, apnav::PacketWidth::k8);
    reference.ray_scene().intersect16(pk, ref);
    for (int l = 0; l < 16; ++l) {
      const Eigen::Vector3f o(pk.ox[l], pk.oy[l], pk.oz[l]), d(pk.dx[l], pk.dy[l], pk.dz[l]);
      const float one = pk.valid[l] != 0 ? walls.ray_scene().intersect1(o, d, pk.tfar[l]) : std::numeric_limits<float>::infinity();
      for (const float t : {ours[l], ours8[l], one}) {
        if (std::isinf(ref[l])) {
          EXPECT_TRUE(std::isinf(t)) << "packet " << p << " lane " << l << ": " << t;
        } else {
          EXPECT_NEAR(t, ref[l], 1e-5f * std::max(1.0f, ref[l])) << "packet " << p << " lane " << l;
        }
      }
      if (pk.valid[l] != 0 && std::isfinite(ref[l]) && !(rest.ray_scene().intersect1(o, d, pk.tfar[l]) <= ref[l])) ++on_walls;
      (std::isinf(ref[l]) ? misses : hits) += 1;
    }
  }
  EXPECT_GT(hits, 800);  // nearly every ray ends on a wall or an obstacle; short ranges and off lanes miss
  EXPECT_GT(misses, 200);
  EXPECT_GT(on_walls, 600);
}

TEST(DepthCamera, MinAndMaxRangeHandling) {
  Camera c;
  apnav::VehicleState v;
  auto wall = [](double x) { return world_of({box_at(Vec3(x + 0.5, 0, 0), Vec3(1.0, 40, 40))}); };
  auto near = c.render(wall(kMount.x() + 0.15), v);  // 0.15 m < min_range 0.2
  EXPECT_TRUE(std::isnan(near.depth.metres[100]));
  EXPECT_FLOAT_EQ(near.depth.normalized(100), -1.0f);
  auto far = c.render(wall(kMount.x() + 12.0), v);  // beyond 10 m
  EXPECT_TRUE(std::isinf(far.depth.metres[100]));
  EXPECT_FLOAT_EQ(far.depth.normalized(100), 1.0f);
  auto mid = c.render(wall(kMount.x() + 5.0), v);
  EXPECT_NEAR(mid.depth.normalized(100), 0.5f, 1e-5);
  auto empty = c.render(world_of({}), v);
  EXPECT_FLOAT_EQ(empty.depth.normalized(0), 1.0f);
}

TEST(DepthCamera, DropoutRateAndNoiseSpread) {
  Camera c("noise: true\nnoise_model: {dropout: 0.01, sigma_quadratic: 0.01}\nmount_position_noise: 0\n"
           "mount_rotation_noise_deg: 0\n");
  auto w = world_of({box_at(Vec3(3.1 + 0.5, 0, 0), Vec3(1.0, 40, 40))});
  apnav::VehicleState v;
  std::size_t dropped = 0, total = 0;
  double sum = 0, sum2 = 0;
  std::size_t valid = 0;
  for (int k = 0; k < 10; ++k) {
    auto p = c.render(w, v);
    for (float z : p.depth.metres) {
      ++total;
      if (std::isnan(z)) {
        ++dropped;
      } else {
        sum += z;
        sum2 += z * z;
        ++valid;
      }
    }
  }
  const double rate = static_cast<double>(dropped) / static_cast<double>(total);
  EXPECT_NEAR(rate, 0.01, 0.0015);  // 324,000 pixels: 3 sigma = 0.0005
  const double mean = sum / valid, sd = std::sqrt(sum2 / valid - mean * mean);
  EXPECT_NEAR(mean, 3.0, 0.002);
  EXPECT_NEAR(sd, 0.01 * 9.0, 0.005);  // sigma = 0.01 z^2 at z = 3
}

TEST(DepthCamera, PoseComposesBodyMountYawPitchOptical) {
  Camera c;
  apnav::VehicleState v;
  v.position = Vec3(1, 2, 3);
  v.attitude = apnav::quat_from_euler(0, 0, apnav::kPi / 2);  // body facing world +y
  auto p = c.render(world_of({}), v, GimbalState{0.0, apnav::kPi / 4});
  const Pose& T = p.depth.T_W_C;
  EXPECT_TRUE(T.translation().isApprox(Vec3(1, 2, 3) + Vec3(0, 0.10, 0.03), 1e-9));
  // Camera yawed 45 deg left of a body facing +y: it looks along (-1, 1, 0)/sqrt(2).
  EXPECT_TRUE((T.linear() * Vec3::UnitZ()).isApprox(Vec3(-1, 1, 0).normalized(), 1e-6));
  // Pitch +30 deg looks down.
  auto q = c.render(world_of({}), apnav::VehicleState{}, GimbalState{apnav::kPi / 6, 0.0});
  EXPECT_TRUE((q.depth.T_W_C.linear() * Vec3::UnitZ()).isApprox(Vec3(std::cos(apnav::kPi / 6), 0, -std::sin(apnav::kPi / 6)), 1e-6));
  // Optical x is right: body -y at zero angles.
  EXPECT_TRUE((q.depth.T_W_C.linear() * Vec3::UnitX()).isApprox(Vec3(0, -1, 0), 1e-6));
}

TEST(DepthCamera, MountIsPerturbedPerEpisodeWithinBounds) {
  Camera c("noise: false\nmount_position_noise: 0.05\nmount_rotation_noise_deg: 5\n");
  apnav::VehicleState v;
  double max_dev = 0;
  for (int k = 0; k < 50; ++k) {
    c.cam->reset(*c.state, c.rng);
    auto p = c.render(world_of({}), v);
    max_dev = std::max(max_dev, (p.depth.T_W_C.translation() - kMount).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(max_dev, 0.01);
  EXPECT_LE(max_dev, 0.05 + 0.03 * std::sin(5 * apnav::kPi / 180) + 1e-9);
}

// ------------------------------------------------------------------ servo
namespace {
struct Servo {
  apnav::PluginPtr<apnav::CameraActuator> servo;
  std::unique_ptr<apnav::PluginState> state;
  GimbalState g;
  explicit Servo(const std::string& cfg) : servo(apnav::test::make_plugin<apnav::CameraActuator>("apnav.actuator.servo", cfg)) {
    servo->bind(apnav::RobotModel::load(apnav::test::kRobot));
    state = servo->make_state();
    apnav::Rng rng(1);
    servo->reset(*state, g, rng);
  }
  void step(double pitch, double yaw, double dt = 0.1) { servo->step(*state, g, pitch, yaw, dt); }
};
}  // namespace

TEST(Servo, StepResponseFollowsTheForwardEulerEquation) {
  Servo s("rise_time: 0.55\nrate_limit: 0\ninitial_angle_noise_deg: 0\n");
  const double tau = 0.55 / 2.2, dt = 0.1, sp = 0.5;
  double expect = 0.0;
  for (int k = 0; k < 20; ++k) {
    s.step(sp, 0.0, dt);
    expect += dt / tau * (sp - expect);
    ASSERT_NEAR(s.g.pitch, expect, 1e-12) << k;
  }
  EXPECT_NEAR(s.g.pitch, sp, 1e-3);
}

TEST(Servo, SaturatesSetpointsAtTheJointLimitsAndLimitsTheRate) {
  Servo s("time_constant: [0.2, 0.2]\nrate_limit: 1.0\ninitial_angle_noise_deg: 0\n");
  s.step(3.0, -3.0);
  EXPECT_NEAR(s.g.pitch, 0.1, 1e-12);  // rate-limited: 1 rad/s x 0.1 s
  EXPECT_NEAR(s.g.yaw, -0.1, 1e-12);
  for (int k = 0; k < 100; ++k) s.step(3.0, -3.0);
  EXPECT_NEAR(s.g.pitch, apnav::kPi / 3, 1e-6);  // URDF limits
  EXPECT_NEAR(s.g.yaw, -apnav::kPi / 4, 1e-6);
}

TEST(Servo, StaticModeNeverMoves) {
  Servo s("mode: static\nstatic_pitch: 0.2\n");
  for (int k = 0; k < 50; ++k) {
    s.step(-1.0, 1.0);
    ASSERT_DOUBLE_EQ(s.g.pitch, 0.2);
    ASSERT_DOUBLE_EQ(s.g.yaw, 0.0);
  }
}

// ------------------------------------------------------------------ mapping
namespace {
apnav::RayBundle single_ray(const Vec3& from, const Vec3& to, bool hit) {
  apnav::RayBundle r;
  r.origin = from.cast<float>();
  r.endpoints.push_back(to.cast<float>());
  r.hit.push_back(hit ? 1 : 0);
  return r;
}
}  // namespace

TEST(Mapping, FreeInFrontOccupiedAtTheHitUnknownBehind) {
  for (int merge_run : {0, 8}) {
    Camera c;
    auto w = world_of({box_at(Vec3(2.5, 0, 0), Vec3(1.0, 4, 4))});  // face at x = 2.0
    apnav::VehicleState v;
    auto p = c.render(w, v);
    apnav::RollingVoxelMap map(0.1, 6);
    map.recenter(v.position);
    apnav::RayBundle rays;
    apnav::rays_from_depth(p.depth, p.depth.T_W_C, 3.0f, rays);
    map.integrate(rays, merge_run);
    EXPECT_EQ(map.state_at(Vec3(1.0, 0.05, 0.05)), LocalGrid::kFree) << merge_run;
    EXPECT_EQ(map.state_at(Vec3(1.9, 0.05, 0.05)), LocalGrid::kFree) << merge_run;
    EXPECT_EQ(map.state_at(Vec3(2.05, 0.05, 0.05)), LocalGrid::kOccupied) << merge_run;
    EXPECT_EQ(map.state_at(Vec3(2.45, 0.05, 0.05)), LocalGrid::kUnknown) << merge_run;  // behind the wall
    EXPECT_EQ(map.state_at(Vec3(-1.0, 0.05, 0.05)), LocalGrid::kUnknown) << merge_run;  // behind the camera
  }
}

TEST(Mapping, RaysStopAtTheMappingRange) {
  apnav::RollingVoxelMap map(0.1, 6);
  apnav::DepthFrame f;
  f.width = 1;
  f.height = 1;
  f.fx = f.fy = 100;
  f.cx = f.cy = 0.5f;
  f.metres = {std::numeric_limits<float>::infinity()};  // no return: free to the range
  Pose T = Pose::Identity();
  T.linear() = apnav::optical_in_link().toRotationMatrix();
  apnav::RayBundle rays;
  apnav::rays_from_depth(f, T, 3.0f, rays);
  map.integrate(rays, 0);
  EXPECT_EQ(map.state_at(Vec3(2.85, 0.0, 0.0)), LocalGrid::kFree);
  EXPECT_EQ(map.state_at(Vec3(3.15, 0.0, 0.0)), LocalGrid::kUnknown);
}

TEST(Mapping, OccupiedNeedsRepeatedMissesToClear) {
  // OctoMap's rule: one hit (+0.85) then one miss (-0.41) stays occupied; three misses clear it.
  apnav::RollingVoxelMap map(0.1, 6);
  map.integrate(single_ray(Vec3(0.05, 0.05, 0.05), Vec3(1.05, 0.05, 0.05), true), 0);
  EXPECT_EQ(map.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kOccupied);
  for (int k = 0; k < 2; ++k) map.integrate(single_ray(Vec3(0.05, 0.05, 0.05), Vec3(2.05, 0.05, 0.05), false), 0);
  EXPECT_EQ(map.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kOccupied);
  map.integrate(single_ray(Vec3(0.05, 0.05, 0.05), Vec3(2.05, 0.05, 0.05), false), 0);
  EXPECT_EQ(map.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kFree);
}

// OctoMap's rule for one frame: every voxel it touches takes one update. Five rays of one frame share
// the voxels near their origin; those take a single miss, however many rays cross them.
TEST(Mapping, AFrameLowersAVoxelCrossedByManyRaysOnce) {
  for (int merge_run : {0, 8}) {
    apnav::RollingVoxelMap map(0.1, 6);
    apnav::RayBundle r;
    r.origin = Eigen::Vector3f(0.05f, 0.05f, 0.05f);
    for (int k = 0; k < 5; ++k) {
      r.endpoints.emplace_back(2.05f, 0.05f + 0.02f * static_cast<float>(k), 0.05f);
      r.hit.push_back(k % 2);
    }
    map.integrate(r, merge_run);
    const Eigen::Vector3i shared(5, 0, 0);  // (0.55, 0.05, 0.05): on every ray's path
    EXPECT_FLOAT_EQ(map.log_odds(shared), apnav::RollingVoxelMap::kMiss) << merge_run;
    EXPECT_EQ(map.state(shared), LocalGrid::kFree) << merge_run;
    EXPECT_FLOAT_EQ(map.log_odds(Eigen::Vector3i(20, 0, 0)), apnav::RollingVoxelMap::kHit) << merge_run;
    map.integrate(r, merge_run);  // the next frame: one more miss
    EXPECT_FLOAT_EQ(map.log_odds(shared), 2 * apnav::RollingVoxelMap::kMiss) << merge_run;
  }
}

// Two rays from one origin into one voxel (1.05, 0.05, 0.05) by different paths: the first, along
// y = 0.05, and the second, tilted so it crosses into y < 0 near the origin (-0.1 m at x = -0.45).
apnav::RayBundle two_rays_into_one_voxel(bool first_hits, bool second_hits) {
  apnav::RayBundle r;
  r.origin = Eigen::Vector3f(-0.45f, -0.1f, 0.05f);
  r.endpoints = {Eigen::Vector3f(1.05f, 0.05f, 0.05f), Eigen::Vector3f(1.08f, 0.08f, 0.05f)};
  r.hit = {static_cast<std::uint8_t>(first_hits), static_cast<std::uint8_t>(second_hits)};
  return r;
}

TEST(Mapping, OneRayPerEndpointVoxelWalksOnlyTheFirstRayEndingInAVoxel) {
  const auto sub = apnav::RaySubset::kOnePerEndpointVoxel;
  for (int merge_run : {0, 8}) {
    // Every cell either ray passes, with all rays and with the first alone.
    apnav::RollingVoxelMap all(0.1, 6), first_only(0.1, 6), subset(0.1, 6);
    const auto both = two_rays_into_one_voxel(true, true);
    all.integrate(both, merge_run);
    apnav::RayBundle one = both;
    one.endpoints.resize(1);
    one.hit.resize(1);
    first_only.integrate(one, merge_run);
    subset.integrate(both, merge_run, sub);
    std::size_t differ_from_all = 0;
    all.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t st) {
      differ_from_all += subset.state(c) != st;
      EXPECT_EQ(subset.state(c), first_only.state(c)) << merge_run << " cell " << c.transpose();
    });
    first_only.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t st) { EXPECT_EQ(subset.state(c), st); });
    EXPECT_GT(differ_from_all, 0u) << "the two paths must differ for the test to say anything";
    EXPECT_EQ(subset.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kOccupied);
  }
}

TEST(Mapping, OneRayPerEndpointVoxelKeepsEveryHitVoxelOccupied) {
  // A ray without a return ends in the voxel first; the later hit there still makes it occupied and
  // is walked, so the voxel's free space comes from both.
  apnav::RollingVoxelMap subset(0.1, 6), all(0.1, 6);
  const auto rays = two_rays_into_one_voxel(false, true);
  subset.integrate(rays, 8, apnav::RaySubset::kOnePerEndpointVoxel);
  all.integrate(rays, 8);
  all.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t st) { EXPECT_EQ(subset.state(c), st) << c.transpose(); });
  EXPECT_EQ(subset.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kOccupied);
  // Rays into different voxels are all walked: a rendered frame's occupied voxels are all rays'.
  Camera c;
  auto w = world_of({box_at(Vec3(2.5, 0, 0), Vec3(1.0, 4, 4))});
  apnav::VehicleState v;
  auto p = c.render(w, v);
  apnav::RayBundle frame;
  apnav::rays_from_depth(p.depth, p.depth.T_W_C, 3.0f, frame);
  apnav::RollingVoxelMap fa(0.1, 6), fs(0.1, 6);
  fa.integrate(frame, 8);
  fs.integrate(frame, 8, apnav::RaySubset::kOnePerEndpointVoxel);
  std::size_t occupied = 0;
  fa.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t st) {
    if (st != LocalGrid::kOccupied) return;
    ++occupied;
    EXPECT_EQ(fs.state(cell), LocalGrid::kOccupied) << cell.transpose();
  });
  fs.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t st) {
    if (st == LocalGrid::kOccupied) EXPECT_EQ(fa.state(cell), LocalGrid::kOccupied) << cell.transpose();
  });
  EXPECT_GT(occupied, 100u);
  EXPECT_EQ(fs.state_at(Vec3(1.0, 0.05, 0.05)), LocalGrid::kFree);
}

TEST(Mapping, OneRayPerEndpointVoxelInTheObservationGrid) {
  // The ground truth's bookkeeping walks the same subset: the second ray's own cells stay unobserved.
  const Eigen::AlignedBox3d box(Vec3(-1, -1, -1), Vec3(2, 1, 1));
  apnav::ObservationGrid all, subset;
  all.reset(box, 0.1);
  subset.reset(box, 0.1);
  const auto rays = two_rays_into_one_voxel(true, true);
  apnav::RayBundle one = rays;
  one.endpoints.resize(1);
  one.hit.resize(1);
  apnav::ObservationGrid first_only;
  first_only.reset(box, 0.1);
  const auto n_all = all.integrate(rays, 8);
  const auto n_sub = subset.integrate(rays, 8, apnav::RaySubset::kOnePerEndpointVoxel);
  EXPECT_EQ(n_sub, first_only.integrate(one, 8));
  EXPECT_LT(n_sub, n_all);
  EXPECT_EQ(subset.observed(), first_only.observed());
}

TEST(Mapping, OneRayPerEndpointVoxelIsAMappingKey) {
  auto gt = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.ground_truth", "one_ray_per_endpoint_voxel: true\n");
  EXPECT_NE(gt, nullptr);
  EXPECT_THROW((void)apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.local_map", "one_ray_per_endpoint_voxel: 3\n"),
               apnav::ConfigError);
}

// free_space: projection. The voxels whose centres the camera sees in front of the surface are free,
// the hit voxels occupied as the rays make them, and what the wall hides or the view leaves out unknown.
TEST(Mapping, ProjectedFreeSpaceIsTheViewInFrontOfTheSurface) {
  Camera c;
  auto w = world_of({box_at(Vec3(2.5, 0, 0), Vec3(1.0, 4, 4))});  // face at x = 2.0
  apnav::VehicleState v;
  auto p = c.render(w, v);
  apnav::RayBundle rays;
  apnav::rays_from_depth(p.depth, p.depth.T_W_C, 3.0f, rays);
  apnav::RollingVoxelMap projected(0.1, 6), walked(0.1, 6);
  projected.integrate_projected(rays, p.depth, p.depth.T_W_C, 3.0f);
  walked.integrate(rays, 0);  // exact traversal
  EXPECT_EQ(projected.state_at(Vec3(1.0, 0.05, 0.05)), LocalGrid::kFree);
  EXPECT_EQ(projected.state_at(Vec3(1.9, 0.05, 0.05)), LocalGrid::kFree);
  EXPECT_EQ(projected.state_at(Vec3(1.5, 0.65, -0.45)), LocalGrid::kFree);
  EXPECT_EQ(projected.state_at(Vec3(2.05, 0.05, 0.05)), LocalGrid::kOccupied);
  EXPECT_EQ(projected.state_at(Vec3(2.45, 0.05, 0.05)), LocalGrid::kUnknown);  // behind the wall
  EXPECT_EQ(projected.state_at(Vec3(-1.0, 0.05, 0.05)), LocalGrid::kUnknown);  // behind the camera
  EXPECT_EQ(projected.state_at(Vec3(1.0, 1.55, 0.05)), LocalGrid::kUnknown);   // 59 deg off the axis: outside the 87 deg view
  EXPECT_FLOAT_EQ(projected.log_odds(projected.cell_of(Vec3(1.0, 0.05, 0.05))), apnav::RollingVoxelMap::kMiss);  // one miss a frame
  // The same occupied voxels as the rays', and free space that agrees with theirs on nearly every voxel.
  std::size_t touched = 0, agree = 0, occupied = 0;
  walked.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t st) {
    ++touched;
    agree += projected.state(cell) == st;
    if (st == LocalGrid::kOccupied) {
      ++occupied;
      EXPECT_EQ(projected.state(cell), LocalGrid::kOccupied) << cell.transpose();
    }
  });
  projected.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t st) {
    touched += walked.state(cell) == LocalGrid::kUnknown;
    if (st == LocalGrid::kOccupied) EXPECT_EQ(walked.state(cell), LocalGrid::kOccupied) << cell.transpose();
  });
  EXPECT_GT(occupied, 100u);
  EXPECT_GT(static_cast<double>(agree), 0.97 * static_cast<double>(touched)) << agree << " of " << touched;
  // All it reads of the rays is their hits: at a range of 2.2 m, which the wall's centre is within
  // (1.9 m) and its corners are not, the bundle of the hits alone makes the same map as all rays.
  {
    apnav::RayBundle all, hits;
    apnav::rays_from_depth(p.depth, p.depth.T_W_C, 2.2f, all);
    apnav::rays_from_depth(p.depth, p.depth.T_W_C, 2.2f, hits, 1, /*hits_only=*/true);
    EXPECT_LT(hits.endpoints.size(), all.endpoints.size());
    EXPECT_GT(hits.endpoints.size(), 0u);
    apnav::RollingVoxelMap from_all(0.1, 6), from_hits(0.1, 6);
    from_all.integrate_projected(all, p.depth, p.depth.T_W_C, 2.2f);
    from_hits.integrate_projected(hits, p.depth, p.depth.T_W_C, 2.2f);
    std::size_t differ = 0, known = 0;
    from_all.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t st) {
      ++known;
      differ += from_hits.state(cell) != st || from_hits.log_odds(cell) != from_all.log_odds(cell);
    });
    from_hits.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t) { differ += from_all.state(cell) == LocalGrid::kUnknown; });
    EXPECT_EQ(differ, 0u) << "of " << known;
    EXPECT_GT(known, 1000u);
  }
  // A second frame: one more miss in front, the wall's voxels still hit.
  projected.integrate_projected(rays, p.depth, p.depth.T_W_C, 3.0f);
  EXPECT_FLOAT_EQ(projected.log_odds(projected.cell_of(Vec3(1.0, 0.05, 0.05))), 2 * apnav::RollingVoxelMap::kMiss);
  EXPECT_FLOAT_EQ(projected.log_odds(projected.cell_of(Vec3(2.05, 0.05, 0.05))), 2 * apnav::RollingVoxelMap::kHit);
}

TEST(Mapping, ProjectedFreeSpaceStopsAtTheHitOrTheRangeAndNotThroughInvalidPixels) {
  // One wide pixel (fx = 1: +-26.6 deg) along +x from the origin.
  apnav::DepthFrame f;
  f.width = 1;
  f.height = 1;
  f.fx = f.fy = 1;
  f.cx = f.cy = 0.5f;
  Pose T = Pose::Identity();
  T.linear() = apnav::optical_in_link().toRotationMatrix();
  auto integrate = [&](float depth) {
    f.metres = {depth};
    apnav::RayBundle rays;
    apnav::rays_from_depth(f, T, 3.0f, rays);
    apnav::RollingVoxelMap map(0.1, 6);
    map.integrate_projected(rays, f, T, 3.0f);
    return map;
  };
  const auto open = integrate(std::numeric_limits<float>::infinity());  // no return: free to the range
  EXPECT_EQ(open.state_at(Vec3(2.85, 0.05, 0.05)), LocalGrid::kFree);
  EXPECT_EQ(open.state_at(Vec3(2.55, 1.05, 0.55)), LocalGrid::kFree);   // 2.8 m away, inside the pixel
  EXPECT_EQ(open.state_at(Vec3(3.15, 0.05, 0.05)), LocalGrid::kUnknown);
  EXPECT_EQ(open.state_at(Vec3(2.65, 1.25, 0.65)), LocalGrid::kUnknown);  // 3.0 m: past the range
  EXPECT_EQ(open.state_at(Vec3(1.05, 0.75, 0.05)), LocalGrid::kUnknown);  // 35 deg: outside the pixel
  const auto wall = integrate(1.0f);  // a return at 1 m
  EXPECT_EQ(wall.state_at(Vec3(0.55, 0.05, 0.05)), LocalGrid::kFree);
  EXPECT_EQ(wall.state_at(Vec3(0.95, 0.25, 0.05)), LocalGrid::kFree);
  EXPECT_EQ(wall.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kOccupied);  // the hit's voxel (the ray's endpoint 1.0 m)
  EXPECT_EQ(wall.state_at(Vec3(1.25, 0.05, 0.05)), LocalGrid::kUnknown);
  std::size_t known = 0;
  integrate(std::numeric_limits<float>::quiet_NaN()).for_each_known([&](const Eigen::Vector3i&, std::uint8_t) { ++known; });
  EXPECT_EQ(known, 0u);  // an invalid pixel frees nothing
}

// Projection judges a frame's cells a column at a time and hands the maps the column's runs: the
// local map's rings cut them where they wrap (every 64 cells, here at z = 6.4 m), the observed-voxel
// grid at its 64-bit words. Two maps of one size and origin fed the same frames must then know the
// same cells, on both sides of the wrap, and the grid count each once.
TEST(Mapping, ProjectedColumnsMarkTheSameCellsInTheLocalMapAndTheObservedGrid) {
  Camera c;
  const Vec3 at(6.4, 6.4, 6.42);  // the optical centre 6.45 m up: the view spans the wrap
  const auto w = world_of({box_at(at + Vec3(2.2, 0.3, -0.8), Vec3(0.6, 1.5, 1.0)),
                           box_at(at + Vec3(1.5, -1.2, 0.4), Vec3(0.4, 0.4, 2.0)),
                           box_at(at + Vec3(2.6, 0, -1.9), Vec3(8, 8, 0.2))});
  apnav::VehicleState v;
  v.position = at;
  apnav::RollingVoxelMap map(0.1, 6);
  map.recenter(at);
  apnav::ObservationGrid grid;
  grid.reset(Eigen::AlignedBox3d(Vec3::Zero(), Vec3::Constant(12.8)), 0.1);
  std::uint64_t fresh = 0;
  for (const GimbalState g : {GimbalState{0.0, 0.0}, GimbalState{apnav::kPi / 4, 0.5}, GimbalState{-0.5, -0.6}}) {
    Perception p = c.render(w, v, g);
    apnav::RayBundle rays;
    apnav::rays_from_depth(p.depth, p.depth.T_W_C, 3.0f, rays);
    map.integrate_projected(rays, p.depth, p.depth.T_W_C, 3.0f);
    fresh += grid.integrate_projected(rays, p.depth, p.depth.T_W_C, 3.0f);
  }
  std::uint64_t known = 0, occupied = 0, below = 0, above = 0;
  map.for_each_known([&](const Eigen::Vector3i& cell, std::uint8_t st) {
    ++known;
    occupied += st == LocalGrid::kOccupied;
    (cell.z() < 64 ? below : above) += 1;
    EXPECT_TRUE(grid.is_observed(cell)) << cell.transpose();
  });
  EXPECT_EQ(known, fresh);  // every cell the grid counted is one the map knows, each once
  EXPECT_EQ(grid.observed(), fresh);
  EXPECT_GT(occupied, 500u);
  EXPECT_GT(below, 2000u);
  EXPECT_GT(above, 2000u);
}

TEST(Mapping, FreeSpaceIsAMappingKey) {
  for (const char* plugin : {"apnav.mapping.local_map", "apnav.mapping.ground_truth"}) {
    EXPECT_NE(apnav::test::make_plugin<apnav::Mapper>(plugin, "free_space: projection\n"), nullptr);
    auto message = [&](const std::string& yaml) {
      try {
        (void)apnav::test::make_plugin<apnav::Mapper>(plugin, yaml);
      } catch (const apnav::ConfigError& e) {
        return std::string(e.what());
      }
      return std::string();
    };
    EXPECT_THAT(message("free_space: sideways\n"), HasSubstr("free_space")) << plugin;
    EXPECT_THAT(message("free_space: projection\none_ray_per_endpoint_voxel: true\n"),
                HasSubstr("free_space: projection walks none")) << plugin;
  }
}

TEST(Mapping, RollingRegionForgetsWhatItLeaves) {
  apnav::RollingVoxelMap map(0.1, 6);
  map.integrate(single_ray(Vec3(0.05, 0.05, 0.05), Vec3(1.05, 0.05, 0.05), true), 0);
  map.recenter(Vec3(2.0, 0, 0));
  EXPECT_EQ(map.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kOccupied);  // still inside
  map.recenter(Vec3(5.0, 0, 0));
  EXPECT_EQ(map.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kUnknown);   // left the region
  map.recenter(Vec3(0.0, 0, 0));
  EXPECT_EQ(map.state_at(Vec3(1.05, 0.05, 0.05)), LocalGrid::kUnknown);   // and does not come back
}

TEST(LocalGrid, FollowsYawButNotRollOrPitchInTheVehicleFrame) {
  // One occupied voxel 0.5 m ahead of the robot in world +x.
  apnav::RollingVoxelMap map(0.1, 6);
  const Vec3 robot(0.05, 0.05, 0.05);
  map.integrate(single_ray(robot, robot + Vec3(0.5, 0, 0), true), 0);
  auto occupied_cell = [](const LocalGrid& g) {
    for (int i = 0; i < 21; ++i)
      for (int j = 0; j < 21; ++j)
        for (int k = 0; k < 21; ++k)
          if (g.at(i, j, k) == LocalGrid::kOccupied) return Eigen::Vector3i(i, j, k);
    return Eigen::Vector3i(-1, -1, -1);
  };
  LocalGrid g;
  map.extract_yaw_aligned(robot, 0.0, g);
  EXPECT_EQ(occupied_cell(g), Eigen::Vector3i(15, 10, 10));
  EXPECT_EQ(g.at(12, 10, 10), LocalGrid::kFree);
  map.extract_yaw_aligned(robot, apnav::kPi / 2, g);  // facing +y: the voxel is to the right (-y)
  EXPECT_EQ(occupied_cell(g), Eigen::Vector3i(10, 5, 10));

  // Through the plugin: roll and pitch leave the vehicle-frame grid unchanged; body mode follows them.
  auto make = [](const std::string& frame) {
    auto m = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.local_map", "grid_frame: " + frame);
    return m;
  };
  Camera c;
  auto w = world_of({box_at(Vec3(1.6, 0, 0), Vec3(0.2, 0.6, 0.6))});
  for (const std::string frame : {"vehicle", "body"}) {
    auto mapper = make(frame);
    std::vector<LocalGrid> grids;
    for (double tilt : {0.0, 0.3}) {
      auto st = mapper->make_state();
      apnav::VehicleState v;
      v.attitude = apnav::quat_from_euler(tilt, -tilt, 0.7);
      apnav::EpisodeLayout layout;
      apnav::MappingContext ctx{&w, &layout, &v};
      apnav::Rng rng(1);
      mapper->reset(*st, ctx, rng);
      // Same depth frame both times (rendered level), so only the extraction frame differs.
      apnav::VehicleState level;
      Perception p = c.render(w, level);
      mapper->update(*st, ctx, p, rng);
      grids.push_back(p.local_grid);
      // The grid says which axes it has (the braking reward reads velocities in them), up to the
      // simulated odometry's yaw drift of one step.
      const apnav::Quat want = frame == "body" ? v.attitude : apnav::quat_from_euler(0.0, 0.0, 0.7);
      EXPECT_LT(p.local_grid_attitude.angularDistance(want), 2e-3) << frame << " tilt " << tilt;
      EXPECT_GT(p.local_grid_attitude.angularDistance(apnav::Quat::Identity()), 0.5);
    }
    if (frame == "vehicle") EXPECT_TRUE(grids[0].cells == grids[1].cells);
    else EXPECT_FALSE(grids[0].cells == grids[1].cells);
  }
}

namespace {
// The ground-truth tests' scene: a wall whose face is 2 m ahead (x = 2.0) in a 6 x 6 x 4 m volume.
struct WallInAVolume {
  apnav::World w = world_of({box_at(Vec3(2.5, 0, 0), Vec3(1.0, 4, 4))});
  apnav::EpisodeLayout layout;
  apnav::VehicleState v;
  apnav::MappingContext ctx{&w, &layout, &v};
  WallInAVolume() { layout.bounds = Eigen::AlignedBox3d(Vec3(-1, -3, -2), Vec3(5, 3, 2)); }
};
}  // namespace

TEST(GroundTruth, CountsNewlyObservedVoxelsOnce) {
  auto gt = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.ground_truth");
  Camera c;
  WallInAVolume scene;
  auto& [w, layout, v, ctx] = scene;
  auto st = gt->make_state();
  apnav::Rng rng(1);
  gt->reset(*st, ctx, rng);
  Perception p = c.render(w, v);
  gt->update(*st, ctx, p, rng);
  EXPECT_EQ(p.exploration.total_voxels, 60u * 60u * 40u);
  EXPECT_GT(p.exploration.new_voxels, 1000u);
  EXPECT_EQ(p.exploration.observed_voxels, p.exploration.new_voxels);
  const double f1 = p.exploration.explored_fraction();
  gt->update(*st, ctx, p, rng);  // the same view again: nothing new
  EXPECT_EQ(p.exploration.new_voxels, 0u);
  EXPECT_DOUBLE_EQ(p.exploration.explored_fraction(), f1);
  // Looking the other way adds more.
  Perception q = c.render(w, v, GimbalState{0.0, apnav::kPi / 4});
  gt->update(*st, ctx, q, rng);
  EXPECT_GT(q.exploration.new_voxels, 0u);
}

TEST(GroundTruth, ProjectedFreeSpaceCountsNewlyObservedVoxelsOnce) {
  Camera c;
  WallInAVolume scene;
  auto& [w, layout, v, ctx] = scene;
  apnav::Rng rng(1);
  std::uint64_t by_rays = 0;
  {
    auto gt = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.ground_truth", "pixel_stride: 1\nmerge_run: 0\n");
    auto st = gt->make_state();
    gt->reset(*st, ctx, rng);
    Perception p = c.render(w, v);
    gt->update(*st, ctx, p, rng);
    by_rays = p.exploration.new_voxels;
  }
  auto gt = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.ground_truth", "free_space: projection\n");
  auto st = gt->make_state();
  gt->reset(*st, ctx, rng);
  Perception p = c.render(w, v);
  gt->update(*st, ctx, p, rng);
  EXPECT_EQ(p.exploration.observed_voxels, p.exploration.new_voxels);
  // The voxels in front of the wall within 3 m and the wall's own: within 3 % of the exact rays'.
  EXPECT_NEAR(static_cast<double>(p.exploration.new_voxels), static_cast<double>(by_rays), 0.03 * static_cast<double>(by_rays));
  ASSERT_NE(p.observed, nullptr);
  auto cell = [&](const Vec3& q) {
    const Vec3 g = (q - layout.bounds.min()) / 0.1;
    return Eigen::Vector3i(static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())), static_cast<int>(std::floor(g.z())));
  };
  EXPECT_TRUE(p.observed->is_observed(cell(Vec3(1.0, 0.05, 0.05))));
  EXPECT_TRUE(p.observed->is_observed(cell(Vec3(2.05, 0.05, 0.05))));  // the wall
  EXPECT_FALSE(p.observed->is_observed(cell(Vec3(2.45, 0.05, 0.05))));
  gt->update(*st, ctx, p, rng);  // the same view again: nothing new
  EXPECT_EQ(p.exploration.new_voxels, 0u);
  Perception q = c.render(w, v, GimbalState{0.0, apnav::kPi / 4});
  gt->update(*st, ctx, q, rng);
  EXPECT_GT(q.exploration.new_voxels, 0u);
}

TEST(CriticFeatures, ClearanceAlongTheYawFrameRaysAndTheVelocity) {
  // A wall whose face is at y = 2; the vehicle at the origin heads +y (yaw 90 deg).
  const auto w = world_of({box_at(Vec3(0, 2.5, 0), Vec3(40, 1.0, 40))});
  apnav::VehicleState v;
  v.attitude = apnav::quat_from_euler(0, 0, M_PI / 2);
  apnav::PrivilegedView pv;
  pv.world = &w;
  pv.vehicle = &v;
  float f[apnav::kCriticFeatureDim];
  apnav::critic_features(pv, f);
  const double range = apnav::kCriticRayRange;
  EXPECT_NEAR(f[0], 2.0 / range, 1e-4);                        // level, along the heading
  EXPECT_NEAR(f[2], 2.0 / std::cos(M_PI / 4) / range, 1e-4);   // level, 45 deg left of it
  EXPECT_FLOAT_EQ(f[4], 1.0f);                                  // level, to the left (-x): open
  EXPECT_FLOAT_EQ(f[8], 1.0f);                                  // level, behind: open
  EXPECT_NEAR(f[16], 2.0 / std::cos(35 * M_PI / 180) / range, 1e-4);  // 35 deg up, along the heading
  EXPECT_NEAR(f[24], 2.0 / std::cos(35 * M_PI / 180) / range, 1e-4);  // 35 deg down
  EXPECT_NEAR(f[apnav::kClearanceRays - 1], 2.0 / range, 1e-4);  // still: the velocity ray is the heading
  EXPECT_FLOAT_EQ(f[apnav::kClearanceRays], 0.0f);
  // Flying backwards at 1.5 m/s: the velocity ray looks behind, the speed is recorded.
  v.velocity = Vec3(0, -1.5, 0);
  apnav::critic_features(pv, f);
  EXPECT_FLOAT_EQ(f[apnav::kClearanceRays - 1], 1.0f);
  EXPECT_NEAR(f[apnav::kClearanceRays], 1.5f, 1e-6);
  // Beyond the range every clearance reads 1.
  v.position = Vec3(0, -10, 0);
  apnav::critic_features(pv, f);
  for (int k = 0; k < apnav::kClearanceRays; ++k) EXPECT_FLOAT_EQ(f[k], 1.0f) << "ray " << k;
}

// ---------------------------------------------------------------- the authors' map
namespace {

// A one-pixel frame looking along the camera's optical axis, taken at `origin` with the optical axis
// along world +x (planar depth = range on the axis).
apnav::DepthFrame axis_frame(float depth) {
  apnav::DepthFrame f;
  f.width = f.height = 1;
  f.fx = f.fy = 100;
  f.cx = f.cy = 0.5f;
  f.metres = {depth};
  Pose T = Pose::Identity();
  T.linear() = apnav::optical_in_link().toRotationMatrix();  // optical z -> world x
  T.translation() = Vec3(0.03, 0.03, 0.03);
  f.T_W_C = T;
  return f;
}

}  // namespace

TEST(ReferenceMap, OneRayMarksItsSamplesFreeAndItsHitOccupied) {
  // The authors' box: index = int((p + (6, 4, 3)) * 10). From (0.03, 0.03, 0.03) along +x the
  // samples' x coordinate runs 60.3 + 0.2 k (k = 0..100) for a hit at 2 m: points 60..80 at
  // y = 40, z = 30, the last one (the hit, at 80.3) occupied.
  apnav::ReferenceMap m;
  m.reset({});
  EXPECT_EQ(m.total(), 597861u);
  const auto f = axis_frame(2.0f);
  EXPECT_EQ(m.integrate(f, f.T_W_C), 21u);
  EXPECT_EQ(m.known(), 21u);
  EXPECT_EQ(m.state(59, 40, 30), apnav::ReferenceMap::kUnknown);
  EXPECT_EQ(m.state(60, 40, 30), apnav::ReferenceMap::kFree);
  EXPECT_EQ(m.state(79, 40, 30), apnav::ReferenceMap::kFree);
  EXPECT_EQ(m.state(80, 40, 30), apnav::ReferenceMap::kOccupied);
  EXPECT_EQ(m.state(81, 40, 30), apnav::ReferenceMap::kUnknown);
  EXPECT_EQ(m.integrate(f, f.T_W_C), 0u);  // the same ray again: nothing new
  EXPECT_NEAR(m.known_fraction(), 21.0 / 597861.0, 1e-12);
}

TEST(ReferenceMap, RaysWithoutAHitMarkAnOccupiedBorderPointAndFreeSpaceStopsAtFiveMetres) {
  // No return: free to 5 m (x = 60.3 + 0.5 k: points 60..110), the end 1000 m away clamps onto the
  // border point x = 120 and is marked occupied (the authors' artefact).
  apnav::ReferenceMap m;
  m.reset({});
  const auto none = axis_frame(std::numeric_limits<float>::infinity());
  EXPECT_EQ(m.integrate(none, none.T_W_C), 52u);
  EXPECT_EQ(m.state(110, 40, 30), apnav::ReferenceMap::kFree);
  EXPECT_EQ(m.state(111, 40, 30), apnav::ReferenceMap::kUnknown);
  EXPECT_EQ(m.state(120, 40, 30), apnav::ReferenceMap::kOccupied);
  // A hit at 5.5 m: free only to 5 m, the hit (x = 115.3) occupied, the points between unknown.
  apnav::ReferenceMap h;
  h.reset({});
  const auto far = axis_frame(5.5f);
  EXPECT_EQ(h.integrate(far, far.T_W_C), 52u);
  EXPECT_EQ(h.state(112, 40, 30), apnav::ReferenceMap::kUnknown);
  EXPECT_EQ(h.state(115, 40, 30), apnav::ReferenceMap::kOccupied);
  // Beyond the 10 m hit range a return counts as none.
  apnav::ReferenceMap b;
  b.reset({});
  const auto beyond = axis_frame(10.5f);
  b.integrate(beyond, beyond.T_W_C);
  EXPECT_EQ(b.state(120, 40, 30), apnav::ReferenceMap::kOccupied);
  EXPECT_EQ(b.known(), 52u);
}

TEST(ReferenceMap, AFrameOfABoxMatchesTheAuthorsLoopWrittenOut) {
  // The camera in front of a wall; every pixel through the authors' loop, written out as they
  // write it (p = o + (0.01 i) r_free d, then the index formula), against the plugin.
  auto plugin = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.reference_map");
  Camera c;
  auto w = world_of({box_at(Vec3(2.5, 0, 0), Vec3(1.0, 3, 3))});  // face at x = 2.0, 3 m square
  apnav::EpisodeLayout layout;
  layout.bounds = Eigen::AlignedBox3d(Vec3(-5, -3, -2), Vec3(5, 3, 2));
  apnav::VehicleState v;
  apnav::MappingContext ctx{&w, &layout, &v};
  auto st = plugin->make_state();
  apnav::Rng rng(1);
  plugin->reset(*st, ctx, rng);
  Perception p = c.render(w, v, GimbalState{0.0, 0.3});
  plugin->update(*st, ctx, p, rng);
  ASSERT_TRUE(p.has_exploration_reference);

  std::vector<std::uint8_t> map(121 * 81 * 61, 0);
  const Eigen::Vector3f lo(-6, -4, -3), ext(12, 8, 6), top(120, 80, 60);
  auto index = [&](const Eigen::Vector3f& q) {
    Eigen::Vector3i c;
    for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::clamp((q[k] - lo[k]) / ext[k] * top[k], 0.0f, top[k]));
    return (static_cast<std::size_t>(c.x()) * 81 + static_cast<std::size_t>(c.y())) * 61 + static_cast<std::size_t>(c.z());
  };
  const apnav::DepthFrame& f = p.depth;
  const Eigen::Matrix3f R = f.T_W_C.linear().cast<float>();
  const Eigen::Vector3f o = f.T_W_C.translation().cast<float>();
  int hits = 0, misses = 0;
  for (int vv = 0; vv < f.height; ++vv)
    for (int u = 0; u < f.width; ++u) {
      const float z = f.metres[static_cast<std::size_t>(vv * f.width + u)];
      if (std::isnan(z)) continue;  // no range to mark with (nearer than the camera's minimum)
      const Eigen::Vector3f ray((u + 0.5f - f.cx) / f.fx, (vv + 0.5f - f.cy) / f.fy, 1.0f);
      const Eigen::Vector3f d = R * ray.normalized();
      const float range = z * ray.norm();
      const float r = range <= 10.0f ? range : 1000.0f;
      (range <= 10.0f ? hits : misses) += 1;
      const float r_free = std::min(r, 5.0f);
      for (int i = 0; i <= 100; ++i) map[index(o + (0.01f * static_cast<float>(i)) * r_free * d)] |= 1;
      map[index(o + r * d)] = 2;
    }
  ASSERT_GT(hits, 1000);
  ASSERT_GT(misses, 1000);  // the camera looks past the wall's edge too
  std::uint64_t known = 0;
  for (auto x : map) known += x > 0;
  // The two compute the same points in float with the operations in another order: a handful may
  // fall on the other side of a point's boundary.
  EXPECT_NEAR(static_cast<double>(p.exploration_reference.observed_voxels), static_cast<double>(known), 1e-3 * known);
  EXPECT_EQ(p.exploration_reference.total_voxels, 597861u);
}

TEST(Mapping, RaysLongerThanThreeMetresAreIntegrated) {
  // 8 m (6.3 m for the robot's map) at 0.1 m: past the 64^3 ring's 31 cells; the plugins take a larger ring.
  auto gt = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.ground_truth", "max_range: 8\nmerge_run: 0\n");
  auto lm = apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.local_map",
                                                     "max_range: 6.3\nregion_log2: 7\nodometry_drift: {position_walk: 0, yaw_walk: 0}\n");
  Camera c;
  // The face in the middle of a voxel (x = 6.05), not on a voxel boundary nor at a maximum range: a
  // depth a rounding off either (CPUs with and without AVX-512 render the last bit differently)
  // would move the hit to the next voxel or make it no return.
  auto w = world_of({box_at(Vec3(6.55, 0, 0), Vec3(1.0, 8, 8))});
  apnav::EpisodeLayout layout;
  layout.bounds = Eigen::AlignedBox3d(Vec3(-1, -5, -5), Vec3(9, 5, 5));
  apnav::VehicleState v;
  apnav::MappingContext ctx{&w, &layout, &v};
  apnav::Rng rng(1);
  auto gs = gt->make_state(), ls = lm->make_state();
  gt->reset(*gs, ctx, rng);
  lm->reset(*ls, ctx, rng);
  Perception p = c.render(w, v);
  gt->update(*gs, ctx, p, rng);
  lm->update(*ls, ctx, p, rng);
  ASSERT_NE(p.observed, nullptr);
  ASSERT_NE(p.own_map, nullptr);
  // Observed along the axis up to the wall at 6.05 m, nothing behind it; the robot's map (128^3
  // cells: +-6.4 m) free to the wall and occupied at it.
  auto cell = [&](double x) {
    return Eigen::Vector3i(static_cast<int>(std::floor((x - layout.bounds.min().x()) / 0.1)),
                           static_cast<int>(std::floor((0.05 - layout.bounds.min().y()) / 0.1)),
                           static_cast<int>(std::floor((0.05 - layout.bounds.min().z()) / 0.1)));
  };
  EXPECT_TRUE(p.observed->is_observed(cell(5.05)));
  EXPECT_TRUE(p.observed->is_observed(cell(6.05)));
  EXPECT_FALSE(p.observed->is_observed(cell(6.25)));
  EXPECT_EQ(p.own_map->state_at(Vec3(5.95, 0.05, 0.05)), LocalGrid::kFree);
  EXPECT_EQ(p.own_map->state_at(Vec3(6.05, 0.05, 0.05)), LocalGrid::kOccupied);
  // The limit is stated: 13 m at 0.1 m is refused with the cells and metres.
  EXPECT_THAT([] {
    try {
      (void)apnav::test::make_plugin<apnav::Mapper>("apnav.mapping.ground_truth", "max_range: 13\n");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  }(), HasSubstr("at most 127 cells"));
}

TEST(CameraAxisStats, AScriptedTrajectory) {
  // Flying along +x: looking ahead (0 deg), 45 deg to the side, straight down (90 deg), and a slow
  // step that does not count.
  apnav::CameraAxisStats s;
  s.add(Vec3(1, 0, 0), Vec3(1, 0, 0));
  s.add(Vec3(1, 1, 0), Vec3(0.5, 0, 0));
  s.add(Vec3(0, 0, -1), Vec3(0.3, 0, 0));
  s.add(Vec3(0, 1, 0), Vec3(0.1, 0, 0));  // 0.1 m/s: below 0.2, no direction of flight
  EXPECT_EQ(s.steps, 3);
  EXPECT_NEAR(s.mean_deg(), (0.0 + 45.0 + 90.0) / 3.0, 1e-9);
  EXPECT_EQ(s.off_axis_steps, 2);
  EXPECT_NEAR(s.off_axis_share(), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(s.hist[0], 1);
  EXPECT_EQ(s.hist[4], 1);
  EXPECT_EQ(s.hist[9], 1);
}

TEST(VoxelizedWorld, ClearanceIsTheDistanceToTheNearestOccupiedVoxel) {
  // A 2 cm cube at the centre of a 2.1 m box: its voxel occupied, its neighbours one step away
  // (0.1, 0.1 sqrt 2, 0.1 sqrt 3 m), a voxel 3 cells out along x 0.3 m, the faces half a voxel.
  apnav::World w;
  apnav::WorldObject cube;
  cube.size = apnav::Vec3::Constant(0.02);
  cube.T_W_O = apnav::Pose::Identity();
  cube.T_W_O.translation() = apnav::Vec3(1.05, 1.05, 1.05);
  w.add(cube);
  w.finalize();
  apnav::VoxelizedWorld vw;
  vw.build(w, Eigen::AlignedBox3d(apnav::Vec3::Zero(), apnav::Vec3::Constant(2.1)), 0.1, 0.9);
  ASSERT_EQ(vw.dims(), Eigen::Vector3i(21, 21, 21));
  EXPECT_EQ(vw.occupied_count(), 1u);
  EXPECT_EQ(vw.clearance({10, 10, 10}), 0.0f);
  EXPECT_NEAR(vw.clearance({11, 10, 10}), 0.1, 1e-6);
  EXPECT_NEAR(vw.clearance({11, 11, 10}), 0.1 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(vw.clearance({9, 11, 9}), 0.1 * std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(vw.clearance({13, 10, 10}), 0.3, 1e-6);
  EXPECT_NEAR(vw.clearance({0, 10, 10}), 0.05, 1e-6);  // a face: next to the occupied outside
  EXPECT_NEAR(vw.clearance({1, 10, 10}), 0.15, 1e-6);
  EXPECT_NEAR(vw.clearance({5, 5, 5}), 0.55, 1e-6);    // 5 steps from a face voxel: nearer than the cube
}

TEST(VoxelizedWorld, ClearanceIsTheHeapDijkstrasToTheBit) {
  // The expert's grid (0.1 m, capped at 0.9 m) of corridors with 30 obstacles, against the heap
  // Dijkstra it replaced: every voxel the same float.
  auto gen = apnav::test::make_plugin<apnav::WorldGenerator>("apnav.world.corridor", "num_obstacles: 30\n");
  for (int seed = 1; seed <= 3; ++seed) {
    apnav::World w;
    apnav::EpisodeLayout layout;
    apnav::Rng rng(static_cast<std::uint64_t>(seed));
    gen->generate(rng, w, layout);
    w.finalize();
    apnav::VoxelizedWorld vw;
    for (int build = 0; build < 2; ++build) {  // a second build into the same object: nothing left over
      vw.build(w, layout.bounds, 0.1, 0.9);
      const auto want = apnav::test::heap_clearance(vw, 0.9f);
      const Eigen::Vector3i d = vw.dims();
      std::size_t differ = 0, capped = 0;
      for (int x = 0; x < d.x(); ++x)
        for (int y = 0; y < d.y(); ++y)
          for (int z = 0; z < d.z(); ++z) {
            const float got = vw.clearance({x, y, z});
            differ += got != want[vw.index({x, y, z})];
            capped += got == 0.9f;
          }
      EXPECT_EQ(differ, 0u) << "seed " << seed;
      EXPECT_GT(vw.occupied_count(), 1000u) << "seed " << seed;
      EXPECT_GT(capped, 0u) << "seed " << seed << ": the cap never reached, the test would not see it";
    }
  }
}
