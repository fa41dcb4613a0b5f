// Perception throughput against baselines measured in the same run (docs/PERFORMANCE.md):
//   depth rendering 135 x 240   vs Embree's own rtcIntersect16, and rtcIntersect8, over the same scene and rays
//   map integration (3 m, 0.1 m) vs OctoMap 1.9 inserting the same rays (insertPointCloud), with the
//                                  share of touched voxels on which the two maps agree
//   the fast setup's camera     free space along one ray per endpoint voxel, and by projection, vs along
//                                  every ray: speed, voxels agreeing, and the grid and n_t along a flight
//   local-grid extraction 21^3  vs a per-cell lookup of the same grid
//   the authors' map (apnav.mapping.reference_map) vs their per-pixel loop written out (101 samples,
//                                  the index formula per sample, one byte per point), with the counts
//   the expert's voxelized world    vs the heap Dijkstra its clearance field used before (the same floats)
// Prints "<name>: <ours> vs <baseline> = <ratio>x" lines. Run: build/bin/bench_perception
#include <embree3/rtcore.h>
#include <octomap/octomap.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>

#include "apnav/config/yaml.hpp"
#include "apnav/mapping/reference_map.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/mapping/voxelized_world.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/robot_model.hpp"
#include "../tests/clearance_reference.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Runs f repeatedly for about `seconds`; returns calls per second.
double rate(const std::function<void()>& f, double seconds = 1.5) {
  f();  // warm up
  int n = 0;
  const auto t0 = Clock::now();
  double el = 0;
  do {
    f();
    ++n;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (el < seconds);
  return n / el;
}

struct Fixture {
  apnav::PluginRegistry reg{apnav::PluginRegistry::default_search_path()};
  apnav::RobotModel robot = apnav::RobotModel::load(APNAV_SOURCE_DIR "/robots/apnav_quadrotor.urdf");
  apnav::PluginPtr<apnav::Sensor> camera = reg.create_as<apnav::Sensor>(
      "apnav.sensor.depth_camera", apnav::config::parse_yaml("noise: false\n", "bench"), "sensors.depth");
  apnav::World world;
  apnav::EpisodeLayout layout;
  apnav::VehicleState vehicle;
  apnav::GimbalState gimbal;
  std::unique_ptr<apnav::PluginState> cam_state;
  apnav::Perception perception;

  Fixture() {
    auto gen = reg.create_as<apnav::WorldGenerator>("apnav.world.corridor",
                                                    apnav::config::parse_yaml("num_obstacles: 30\n", "bench"), "world");
    apnav::Rng rng(3);
    gen->generate(rng, world, layout);
    world.finalize();
    camera->bind(robot);
    cam_state = camera->make_state();
    vehicle.position = layout.start;
    vehicle.attitude = apnav::quat_from_euler(0, 0, 0.2);
    gimbal.pitch = 0.1;
    camera->render(*cam_state, {&world, &vehicle, &gimbal}, perception, rng);
  }
};

void report(const char* name, double ours, double base, const char* unit) {
  std::printf("%s: %.0f %s vs %.0f %s = %.2fx\n", name, ours, unit, base, unit, ours / base);
}

}  // namespace

int main() {
  Fixture fx;
  apnav::Rng rng(1);
  const auto& f = fx.perception.depth;
  std::size_t hits = 0;
  for (float z : f.metres) hits += std::isfinite(z) ? 1 : 0;
  std::printf("scene: corridor, %zu objects (6 walls, 30 obstacles); camera %dx%d, %zu of %zu pixels hit\n",
              fx.world.objects().size(), f.width, f.height, hits, f.metres.size());

  // ---- depth rendering vs raw rtcIntersect16 on the same rays (prebuilt packets, no conversion)
  const double ours_fps = rate([&] {
    fx.camera->render(*fx.cam_state, {&fx.world, &fx.vehicle, &fx.gimbal}, fx.perception, rng);
  });
  std::vector<RTCRayHit16> packets;
  struct alignas(64) Valid16 {
    int v[16];
  };
  std::vector<Valid16> valid;
  {
    const Eigen::Matrix3f R = f.T_W_C.linear().cast<float>();
    const Eigen::Vector3f o = f.T_W_C.translation().cast<float>();
    for (int ty = 0; ty < (f.height + 3) / 4; ++ty)
      for (int tx = 0; tx < (f.width + 3) / 4; ++tx) {
        RTCRayHit16 rh{};
        Valid16 v{};
        for (int l = 0; l < 16; ++l) {
          const int u = tx * 4 + (l & 3), w = ty * 4 + (l >> 2);
          v.v[l] = (u < f.width && w < f.height) ? -1 : 0;
          const Eigen::Vector3f d = R * Eigen::Vector3f((u + 0.5f - f.cx) / f.fx, (w + 0.5f - f.cy) / f.fy, 1.0f);
          rh.ray.org_x[l] = o.x(); rh.ray.org_y[l] = o.y(); rh.ray.org_z[l] = o.z();
          rh.ray.dir_x[l] = d.x(); rh.ray.dir_y[l] = d.y(); rh.ray.dir_z[l] = d.z();
          rh.ray.tfar[l] = f.max_range; rh.ray.mask[l] = 0xFFFFFFFFu;
          rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
        }
        packets.push_back(rh);
        valid.push_back(v);
      }
  }
  // The baseline traces every triangle of the world, walls included (apnav's camera tests its
  // axis-aligned walls analytically and keeps them out of its BVH; docs/PERFORMANCE.md).
  apnav::RayScene all_triangles;
  all_triangles.build(fx.world.objects(), apnav::RayScene::Walls::kInBvh);
  const auto scene = static_cast<RTCScene>(all_triangles.native_handle());
  std::printf("  walls tested analytically by the camera: %d; the baseline's BVH holds all the world's triangles\n",
              fx.world.ray_scene().analytic_walls());
  std::vector<RTCRayHit16> work = packets;
  const double embree_fps = rate([&] {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (std::size_t i = 0; i < work.size(); ++i) {
      for (int l = 0; l < 16; ++l) {
        work[i].ray.tfar[l] = f.max_range;
        work[i].hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid[i].v, scene, &ctx, &work[i]);
    }
  });
  report("depth_render_135x240", ours_fps, embree_fps, "frames/s");
  // The same rays as two 8-wide packets per tile (rows 0-1 and 2-3), the width Embree runs
  // natively without AVX-512 and the one the camera uses there (RayScene::native_packets16).
  std::vector<RTCRayHit8> packets8;
  struct alignas(32) Valid8 {
    int v[8];
  };
  std::vector<Valid8> valid8;
  for (std::size_t i = 0; i < packets.size(); ++i)
    for (int first : {0, 8}) {
      RTCRayHit8 rh{};
      Valid8 v{};
      for (int l = 0; l < 8; ++l) {
        const int k = first + l;
        v.v[l] = valid[i].v[k];
        rh.ray.org_x[l] = packets[i].ray.org_x[k]; rh.ray.org_y[l] = packets[i].ray.org_y[k]; rh.ray.org_z[l] = packets[i].ray.org_z[k];
        rh.ray.dir_x[l] = packets[i].ray.dir_x[k]; rh.ray.dir_y[l] = packets[i].ray.dir_y[k]; rh.ray.dir_z[l] = packets[i].ray.dir_z[k];
        rh.ray.mask[l] = 0xFFFFFFFFu;
      }
      packets8.push_back(rh);
      valid8.push_back(v);
    }
  std::vector<RTCRayHit8> work8 = packets8;
  const double embree8_fps = rate([&] {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (std::size_t i = 0; i < work8.size(); ++i) {
      for (int l = 0; l < 8; ++l) {
        work8[i].ray.tfar[l] = f.max_range;
        work8[i].hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect8(valid8[i].v, scene, &ctx, &work8[i]);
    }
  });
  std::printf("  Embree packets: %s natively on this CPU; our camera traces %s\n",
              apnav::RayScene::native_packets16() ? "16-wide" : "8-wide (no AVX-512)",
              apnav::RayScene::native_packets16() ? "one 16-wide packet per tile" : "two 8-wide packets per tile");
  report("depth_render_135x240_vs_rtcIntersect8", ours_fps, embree8_fps, "frames/s");

  // ---- map integration vs OctoMap on the same rays
  apnav::RayBundle rays;
  apnav::rays_from_depth(f, f.T_W_C, 3.0f, rays);
  {
    long cells = 0;
    const Eigen::Vector3f o = rays.origin * 10.0f;
    for (const auto& e : rays.endpoints) {
      const Eigen::Vector3f g = e * 10.0f;
      for (int k = 0; k < 3; ++k) cells += std::abs(int(std::floor(g[k])) - int(std::floor(o[k])));
    }
    std::printf("exact traversal visits %ld cells per frame (%zu rays)\n", cells, rays.endpoints.size());
  }
  apnav::RollingVoxelMap exact_map(0.1, 6), coherent_map(0.1, 6);
  exact_map.recenter(fx.vehicle.position);
  coherent_map.recenter(fx.vehicle.position);
  const double exact_fps = rate([&] {
    exact_map.reset();
    exact_map.integrate(rays, 0);
  });
  const double coherent_fps = rate([&] {
    coherent_map.reset();
    coherent_map.integrate(rays, 8);
  });
  octomap::Pointcloud cloud;
  for (std::size_t i = 0; i < rays.endpoints.size(); ++i) {
    // OctoMap truncates at maxrange itself; give it the full hit point or a far point on the ray.
    const Eigen::Vector3f d = rays.endpoints[i] - rays.origin;
    const Eigen::Vector3f p = rays.hit[i] ? rays.endpoints[i] : Eigen::Vector3f(rays.origin + d * (f.max_range / d.norm()));
    cloud.push_back(p.x(), p.y(), p.z());
  }
  const octomap::point3d origin(rays.origin.x(), rays.origin.y(), rays.origin.z());
  std::unique_ptr<octomap::OcTree> tree;
  const double octo_fps = rate([&] {
    tree = std::make_unique<octomap::OcTree>(0.1);
    tree->insertPointCloud(cloud, origin, 3.0, /*lazy_eval=*/false, /*discretize=*/false);
  });
  report("map_integration_exact", exact_fps, octo_fps, "frames/s");
  report("map_integration_merge_run_8", coherent_fps, octo_fps, "frames/s");

  // Agreement on the voxels either map touched. OctoMap keys are voxel indices offset by 2^15.
  auto agreement = [&](const apnav::RollingVoxelMap& m) {
    std::map<std::array<int, 3>, std::uint8_t> ours, theirs;
    tree->expand();  // undo pruning: one leaf per voxel
    m.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t s) { ours[{c.x(), c.y(), c.z()}] = s; });
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      const octomap::OcTreeKey k = it.getKey();
      theirs[{int(k[0]) - 32768, int(k[1]) - 32768, int(k[2]) - 32768}] =
          tree->isNodeOccupied(*it) ? apnav::LocalGrid::kOccupied : apnav::LocalGrid::kFree;
    }
    std::size_t touched = 0, agree = 0;
    for (const auto& [k, s] : ours) {
      ++touched;
      auto t = theirs.find(k);
      if (t != theirs.end() && t->second == s) ++agree;
    }
    for (const auto& [k, s] : theirs)
      if (!ours.count(k)) ++touched;
    return std::make_pair(agree, touched);
  };
  for (auto [name, map] : {std::pair{"exact", &exact_map}, std::pair{"merge_run_8", &coherent_map}}) {
    auto [agree, touched] = agreement(*map);
    std::printf("map_agreement_%s: %zu of %zu touched voxels agree with OctoMap = %.2f%%\n", name, agree, touched,
                100.0 * static_cast<double>(agree) / static_cast<double>(touched));
  }

  // Every second pixel across and down, against OctoMap on all the rays.
  {
    apnav::RayBundle half;
    apnav::rays_from_depth(f, f.T_W_C, 3.0f, half, 2);
    apnav::RollingVoxelMap m(0.1, 6);
    m.recenter(fx.vehicle.position);
    const double fps = rate([&] { m.reset(); m.integrate(half, 8); });
    report("map_integration_stride_2_merge_run_8", fps, octo_fps, "frames/s");
    auto [agree, touched] = agreement(m);
    std::printf("map_agreement_stride_2_merge_run_8: %zu of %zu touched voxels agree with OctoMap (all rays) = %.2f%%\n",
                agree, touched, 100.0 * static_cast<double>(agree) / static_cast<double>(touched));
    apnav::RollingVoxelMap ex(0.1, 6);
    ex.recenter(fx.vehicle.position);
    ex.integrate(half, 0);
    auto [a2, t2] = agreement(ex);
    std::printf("map_agreement_stride_2_exact: %zu of %zu = %.2f%%\n", a2, t2, 100.0 * static_cast<double>(a2) / static_cast<double>(t2));
  }
  // The fast setup's camera (120 x 68, fragments/fast_setup.yaml): free space along the first ray
  // ending in each voxel only (one_ray_per_endpoint_voxel) against every ray. One frame into a fresh
  // map; then a flight along the corridor (0.1 m and a yaw swing per frame, 80 frames) into a rolling
  // map each way, comparing what the policy and the reward read: the 21^3 grid and n_t per frame.
  {
    auto small_cam = fx.reg.create_as<apnav::Sensor>(
        "apnav.sensor.depth_camera", apnav::config::parse_yaml("noise: false\nwidth: 120\nheight: 68\n", "bench"),
        "sensors.depth");
    small_cam->bind(fx.robot);
    auto small_state = small_cam->make_state();
    apnav::Perception pf;
    small_cam->render(*small_state, {&fx.world, &fx.vehicle, &fx.gimbal}, pf, rng);
    apnav::RayBundle fr;
    apnav::rays_from_depth(pf.depth, pf.depth.T_W_C, 3.0f, fr);
    apnav::RollingVoxelMap all_map(0.1, 6), sub_map(0.1, 6);
    all_map.recenter(fx.vehicle.position);
    sub_map.recenter(fx.vehicle.position);
    const auto sub = apnav::RaySubset::kOnePerEndpointVoxel;
    const double all_fps = rate([&] { all_map.reset(); all_map.integrate(fr, 8); });
    const double sub_fps = rate([&] { sub_map.reset(); sub_map.integrate(fr, 8, sub); });
    report("map_integration_120x68_one_ray_per_endpoint_voxel", sub_fps, all_fps, "frames/s");
    std::map<std::array<int, 3>, std::uint8_t> a, b;
    all_map.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t st) { a[{c.x(), c.y(), c.z()}] = st; });
    sub_map.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t st) { b[{c.x(), c.y(), c.z()}] = st; });
    std::size_t touched = 0, agree = 0;
    for (const auto& [k, st] : a) {
      ++touched;
      const auto t = b.find(k);
      agree += t != b.end() && t->second == st;
    }
    for (const auto& [k, st] : b) touched += a.count(k) == 0;
    std::printf("map_agreement_120x68_one_ray_per_endpoint_voxel: %zu of %zu touched voxels agree with all %zu rays' map "
                "= %.2f%%\n", agree, touched, fr.endpoints.size(), 100.0 * static_cast<double>(agree) / static_cast<double>(touched));

    // The projected map (free_space: projection) of the same frames (every pixel), timed for the map and the grid.
    const double proj_fps = rate([&] {
      sub_map.reset();
      sub_map.integrate_projected(fr, pf.depth, pf.depth.T_W_C, 3.0f);
    });
    report("map_integration_120x68_projected_free_space", proj_fps, all_fps, "frames/s");
    std::printf("  the same against one ray per endpoint voxel (the training setting): %.2fx\n", proj_fps / sub_fps);
    {
      std::size_t touched_p = 0, agree_p = 0;
      for (const auto& [k, st] : a) {
        ++touched_p;
        agree_p += sub_map.state(Eigen::Vector3i(k[0], k[1], k[2])) == st;
      }
      sub_map.for_each_known([&](const Eigen::Vector3i& c, std::uint8_t) { touched_p += a.count({c.x(), c.y(), c.z()}) == 0; });
      std::printf("map_agreement_120x68_projected_free_space: %zu of %zu touched voxels agree with all %zu rays' map = %.2f%%\n",
                  agree_p, touched_p, fr.endpoints.size(), 100.0 * static_cast<double>(agree_p) / static_cast<double>(touched_p));
    }

    apnav::RollingVoxelMap fly_all(0.1, 6), fly_sub(0.1, 6), fly_proj(0.1, 6);
    apnav::ObservationGrid seen_all, seen_sub, seen_proj;
    seen_all.reset(fx.layout.bounds, 0.1);
    seen_sub.reset(fx.layout.bounds, 0.1);
    seen_proj.reset(fx.layout.bounds, 0.1);
    apnav::VehicleState v = fx.vehicle;
    apnav::LocalGrid ga, gb, gp;
    std::size_t cells = 0, same = 0, known_all = 0, known_sub = 0, same_proj = 0, known_proj = 0;
    std::uint64_t n_all = 0, n_sub = 0, n_proj = 0;
    double walked_all = 0, walked_sub = 0, projected = 0, seen_walked_sub = 0, seen_projected = 0;
    const apnav::Vec3 dir = (fx.layout.goal - fx.layout.start).normalized();
    for (int t = 0; t < 80; ++t) {
      const double yaw = std::atan2(dir.y(), dir.x()) + 0.6 * std::sin(0.2 * t);
      v.position = fx.layout.start + dir * (0.1 * t);
      v.attitude = apnav::quat_from_euler(0, 0, yaw);
      small_cam->render(*small_state, {&fx.world, &v, &fx.gimbal}, pf, rng);
      apnav::rays_from_depth(pf.depth, pf.depth.T_W_C, 3.0f, fr);
      fly_all.recenter(v.position);
      fly_sub.recenter(v.position);
      fly_proj.recenter(v.position);
      const auto t0 = Clock::now();
      fly_all.integrate(fr, 8);
      const auto t1 = Clock::now();
      fly_sub.integrate(fr, 8, sub);
      const auto t2 = Clock::now();
      fly_proj.integrate_projected(fr, pf.depth, pf.depth.T_W_C, 3.0f);
      const auto t3 = Clock::now();
      walked_all += std::chrono::duration<double>(t1 - t0).count();
      walked_sub += std::chrono::duration<double>(t2 - t1).count();
      projected += std::chrono::duration<double>(t3 - t2).count();
      n_all += seen_all.integrate(fr, 8);
      const auto t4 = Clock::now();
      n_sub += seen_sub.integrate(fr, 8, sub);
      const auto t5 = Clock::now();
      n_proj += seen_proj.integrate_projected(fr, pf.depth, pf.depth.T_W_C, 3.0f);
      const auto t6 = Clock::now();
      seen_walked_sub += std::chrono::duration<double>(t5 - t4).count();
      seen_projected += std::chrono::duration<double>(t6 - t5).count();
      fly_all.extract_yaw_aligned(v.position, yaw, ga);
      fly_sub.extract_yaw_aligned(v.position, yaw, gb);
      fly_proj.extract_yaw_aligned(v.position, yaw, gp);
      for (int i = 0; i < apnav::LocalGrid::kCells; ++i) {
        cells += 1;
        same += ga.cells[i] == gb.cells[i];
        same_proj += ga.cells[i] == gp.cells[i];
        known_all += ga.cells[i] != apnav::LocalGrid::kUnknown;
        known_sub += gb.cells[i] != apnav::LocalGrid::kUnknown;
        known_proj += gp.cells[i] != apnav::LocalGrid::kUnknown;
      }
    }
    const auto pct = [](auto part, auto whole) { return 100.0 * static_cast<double>(part) / static_cast<double>(whole); };
    std::printf("flight_120x68_projected_free_space (80 frames): local grid cells equal to all rays' %.2f%% (known %.1f%% vs "
                "%.1f%%); n_t summed %llu vs all rays' %llu (%.2f%%); map %.3f ms per frame vs one ray per endpoint voxel "
                "%.3f = %.2fx; ground truth %.3f vs %.3f ms = %.2fx\n",
                pct(same_proj, cells), pct(known_proj, cells), pct(known_all, cells),
                static_cast<unsigned long long>(n_proj), static_cast<unsigned long long>(n_all), pct(n_proj, n_all),
                1e3 * projected / 80, 1e3 * walked_sub / 80, walked_sub / projected, 1e3 * seen_projected / 80,
                1e3 * seen_walked_sub / 80, seen_walked_sub / seen_projected);
    std::printf("flight_120x68_one_ray_per_endpoint_voxel (80 frames): local grid cells equal %.2f%% (known %.1f%% vs all "
                "rays' %.1f%%); n_t summed %llu vs %llu (%.2f%%); map integration %.3f vs %.3f ms per frame = %.2fx\n",
                pct(same, cells), pct(known_sub, cells), pct(known_all, cells), static_cast<unsigned long long>(n_sub),
                static_cast<unsigned long long>(n_all), pct(n_sub, n_all), 1e3 * walked_sub / 80, 1e3 * walked_all / 80,
                walked_all / walked_sub);
  }
  // As a training thread steps its envs: one map per env, each integrating its frame in turn, so
  // that each map's voxels have left the cache by its next frame; against one map integrating the
  // same frames (the line above's setting), whose voxels stay cached.
  {
    constexpr int kEnvs = 64;
    std::vector<apnav::RollingVoxelMap> maps(kEnvs, apnav::RollingVoxelMap(0.1, 6));
    for (auto& m : maps) m.recenter(fx.vehicle.position);
    int next = 0;
    const double round_robin = rate([&] {
      maps[static_cast<std::size_t>(next)].integrate(rays, 8);
      next = (next + 1) % kEnvs;
    });
    apnav::RollingVoxelMap one(0.1, 6);
    one.recenter(fx.vehicle.position);
    const double single = rate([&] { one.integrate(rays, 8); });
    report("map_integration_merge_run_8_64_maps_in_turn", round_robin, single, "frames/s");
  }
  std::printf("merge_run trade-off (frames/s, agreement with OctoMap):");
  for (int run : {1, 2, 4, 6, 8, 12, 16}) {
    apnav::RollingVoxelMap m(0.1, 6);
    m.recenter(fx.vehicle.position);
    const double fps = rate([&] { m.reset(); m.integrate(rays, run); }, 0.5);
    auto [agree, touched] = agreement(m);
    std::printf("  k=%d: %.0f, %.2f%%;", run, fps, 100.0 * static_cast<double>(agree) / static_cast<double>(touched));
  }
  std::printf("\n");
  // ---- local-grid extraction vs per-cell lookups of the same grid
  apnav::LocalGrid grid;
  const double yaw = 0.7;
  const double fast = rate([&] { coherent_map.extract_yaw_aligned(fx.vehicle.position, yaw, grid); }, 0.5);
  const apnav::Mat3 Rz = Eigen::AngleAxisd(yaw, apnav::Vec3::UnitZ()).toRotationMatrix();
  apnav::LocalGrid slow_grid;
  const double slow = rate([&] { coherent_map.extract_rotated(fx.vehicle.position, Rz, slow_grid); }, 0.5);
  std::size_t same = 0;
  for (int i = 0; i < apnav::LocalGrid::kCells; ++i) same += grid.cells[i] == slow_grid.cells[i];
  std::printf("local_grid_extraction: %.2f us vs %.2f us per grid = %.2fx (cells equal: %zu of %d)\n", 1e6 / fast,
              1e6 / slow, fast / slow, same, apnav::LocalGrid::kCells);
  // ---- the authors' map vs their loop written out, one frame into a fresh map each time
  apnav::ReferenceMap ref;
  std::uint64_t ref_known = 0;
  const double ref_fps = rate([&] {
    ref.reset({});
    ref.integrate(f, f.T_W_C);
    ref_known = ref.known();
  });
  std::vector<std::uint8_t> plain(121 * 81 * 61);
  std::uint64_t plain_known = 0;
  const Eigen::Vector3f lo(-6, -4, -3), ext(12, 8, 6), top(120, 80, 60);
  const Eigen::Matrix3f Rc = f.T_W_C.linear().cast<float>();
  const Eigen::Vector3f oc = f.T_W_C.translation().cast<float>();
  auto index = [&](const Eigen::Vector3f& q) {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = static_cast<int>(std::clamp((q[k] - lo[k]) / ext[k] * top[k], 0.0f, top[k]));
    return (static_cast<std::size_t>(c[0]) * 81 + static_cast<std::size_t>(c[1])) * 61 + static_cast<std::size_t>(c[2]);
  };
  const double plain_fps = rate([&] {
    std::fill(plain.begin(), plain.end(), std::uint8_t{0});
    for (int v = 0; v < f.height; ++v)
      for (int u = 0; u < f.width; ++u) {
        const float z = f.metres[static_cast<std::size_t>(v * f.width + u)];
        if (std::isnan(z)) continue;
        const Eigen::Vector3f ray((u + 0.5f - f.cx) / f.fx, (v + 0.5f - f.cy) / f.fy, 1.0f);
        const Eigen::Vector3f d = Rc * ray.normalized();
        const float range = z * ray.norm();
        const float r = range <= 10.0f ? range : 1000.0f, r_free = std::min(r, 5.0f);
        for (int i = 0; i <= 100; ++i) plain[index(oc + (0.01f * static_cast<float>(i)) * r_free * d)] |= 1;
        plain[index(oc + r * d)] = 2;
      }
    plain_known = 0;
    for (auto x : plain) plain_known += x != 0;
  });
  report("reference_map_integration", ref_fps, plain_fps, "frames/s");
  std::printf("reference_map_agreement: %llu known points against the loop's %llu\n",
              static_cast<unsigned long long>(ref_known), static_cast<unsigned long long>(plain_known));
  // ---- the expert's voxelized world (rebuilt at every episode start) vs the heap Dijkstra it had
  apnav::VoxelizedWorld vw;
  const double build_rate = rate([&] { vw.build(fx.world, fx.layout.bounds, 0.1, 0.9); });
  std::vector<float> heap;
  const double heap_rate = rate([&] { heap = apnav::test::heap_clearance(vw, 0.9f); });
  std::size_t same_cells = 0;
  const Eigen::Vector3i dims = vw.dims();
  for (int x = 0; x < dims.x(); ++x)
    for (int y = 0; y < dims.y(); ++y)
      for (int z = 0; z < dims.z(); ++z) same_cells += vw.clearance({x, y, z}) == heap[vw.index({x, y, z})];
  std::printf("expert_world_build (%dx%dx%d voxels, clearance to 0.9 m): %.2f ms (occupancy + bucket-queue clearance) vs "
              "%.2f ms (the heap Dijkstra's clearance alone) = %.2fx; clearance equal in %zu of %d voxels\n",
              dims.x(), dims.y(), dims.z(), 1e3 / build_rate, 1e3 / heap_rate, build_rate / heap_rate, same_cells,
              dims.prod());
  return 0;
}
