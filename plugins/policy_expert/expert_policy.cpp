// apnav.policy.expert: the privileged expert. It plans with A* on the ground-truth world
// (voxelised, clearance field, voxels nearer than `robot_radius` to an obstacle blocked, a cost for
// passing close), shortcuts the path by line of sight, follows it with velocity commands toward a
// lookahead point, turns to face its direction of travel and points the camera along the path ahead
// (`camera: path`) or, with `camera: explore`, along the path ahead only while the path has voxels
// the camera has not yet observed, and otherwise toward the direction within the joint limits that
// shows the most unobserved voxels beside it (a teacher that does not teach a fixed camera). It
// replans when pushed off the path. A classical reference row for the results table and the
// teacher for warm-starting learners. Needs the simulator's privileged view of each env.
#include <algorithm>
#include <cmath>
#include <queue>

#include "apnav/error.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/mapping/voxelized_world.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/sim/perception.hpp"
#include "apnav/sim/types.hpp"
#include "apnav/thread_pool.hpp"
#include "apnav/world.hpp"

namespace apnav::plugins {

struct ExpertConfig {
  double resolution = 0.1;
  double robot_radius = 0.55;
  double preferred_clearance = 0.8;
  double clearance_cost = 2.0;
  double lookahead = 0.6;
  double max_speed = 1.0;
  double max_yaw_rate = 1.0;
  double yaw_gain = 2.0;
  double camera_pitch_limit = kPi / 3;
  double camera_yaw_limit = kPi / 4;
  double replan_distance = 0.5;
  double goal_tolerance = 0.4;
  std::string camera = "path";
  double explore_range = 3.0;
  int path_unseen_threshold = 2;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("resolution", resolution, "planning voxel size (m)", between(0.02, 1.0));
    a("robot_radius", robot_radius, "voxels nearer than this to an obstacle (voxel centre to voxel centre) are blocked (m): "
      "the 0.5 m cube's half-diagonal (0.43) plus a voxel of discretisation", greater_than(0.0));
    a("preferred_clearance", preferred_clearance, "passing nearer than this costs extra (m)", greater_than(0.0));
    a("clearance_cost", clearance_cost, "weight of the extra cost", at_least(0.0));
    a("lookahead", lookahead, "distance along the path to the point the expert steers at (m)", greater_than(0.0));
    a("max_speed", max_speed, "speed of raw action 1, as apnav.action_filter.scale maps it (m/s)", greater_than(0.0));
    a("max_yaw_rate", max_yaw_rate, "yaw rate of raw action 1 (rad/s)", greater_than(0.0));
    a("yaw_gain", yaw_gain, "yaw rate per rad of heading error (1/s)", at_least(0.0));
    a("camera_pitch_limit", camera_pitch_limit, "pitch of raw action 1 (rad)", greater_than(0.0));
    a("camera_yaw_limit", camera_yaw_limit, "camera yaw of raw action 1 (rad)", greater_than(0.0));
    a("replan_distance", replan_distance, "replan when this far off the path (m)", greater_than(0.0));
    a("goal_tolerance", goal_tolerance, "the plan ends within this distance of the goal (m)", greater_than(0.0));
    a("camera", camera,
      "path: the camera looks along the path 2 m ahead; explore: along the path while it holds unobserved voxels, "
      "else toward the most unobserved voxels within the joint limits (needs apnav.mapping.ground_truth)",
      one_of({"path", "explore"}));
    a("explore_range", explore_range, "explore: unobserved voxels are counted up to this distance (m)", greater_than(0.0));
    a("path_unseen_threshold", path_unseen_threshold,
      "explore: the camera returns to the path once more than this many of its voxels 2 m ahead are unobserved",
      at_least(0));
  }
};

class ExpertPolicy final : public Policy {
 public:
  using Config = ExpertConfig;
  explicit ExpertPolicy(const Config& c) : c_(c) {}

  void configure(int num_envs) override { envs_.assign(static_cast<std::size_t>(num_envs), EnvPlan{}); }
  void reset(int env, std::uint64_t /*seed*/) override { envs_.at(static_cast<std::size_t>(env)).valid = false; }

  PerceptionProducts reads() const override { return c_.camera == "explore" ? perception_product::kObserved : perception_product::kNone; }

  void act(const ObservationBatch& obs, std::span<float> actions) override {
    if (obs.privileged == nullptr)
      throw Error("apnav.policy.expert needs the simulator's privileged view (it cannot run on a real robot)");
    if (static_cast<std::size_t>(obs.num_envs) > envs_.size())
      throw Error("apnav.policy.expert: configured for " + std::to_string(envs_.size()) + " envs, asked for " +
                  std::to_string(obs.num_envs));
    // Envs in parallel: each has its own plan and world, and a new episode's planning (voxelising
    // the world, A*) takes milliseconds.
    pool_.parallel_for(obs.num_envs, [&](int i) {
      EnvPlan& e = envs_[static_cast<std::size_t>(i)];
      const PrivilegedView& pv = obs.privileged[i];
      if (!e.valid || e.episode != pv.episode || e.world != pv.world) prepare(e, pv);
      control(e, pv, actions.subspan(static_cast<std::size_t>(i) * kActionDim, kActionDim));
    });
  }

 private:
  struct EnvPlan {
    bool valid = false;
    std::uint64_t episode = 0;
    const World* world = nullptr;
    VoxelizedWorld grid;
    std::vector<Vec3> path;
    std::size_t progress = 0;  // index of the path segment the robot is on
    double look_yaw = 0.0, look_pitch = 0.0;  // explore: the camera direction being looked at (body yaw frame)
    double look_score = 0.0;
  };

  void prepare(EnvPlan& e, const PrivilegedView& pv) {
    e.valid = true;
    e.episode = pv.episode;
    e.world = pv.world;
    e.grid.build(*pv.world, pv.layout->bounds, c_.resolution, std::max(c_.preferred_clearance, c_.robot_radius) + 0.1);
    plan(e, pv.vehicle->position, pv.layout->goal);
  }

  bool free_line(const VoxelizedWorld& g, const Vec3& a, const Vec3& b) const {
    const double len = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * c_.resolution))));
    for (int k = 0; k <= n; ++k)
      if (g.clearance_at(a + (b - a) * (double(k) / n)) < c_.robot_radius) return false;
    return true;
  }

  void plan(EnvPlan& e, const Vec3& start, const Vec3& goal) {
    const VoxelizedWorld& g = e.grid;
    e.path.clear();
    e.progress = 0;
    const Eigen::Vector3i s = g.cell_of(start), t = g.cell_of(goal);
    if (!g.inside(s) || !g.inside(t)) {
      e.path = {start, goal};
      return;
    }
    const std::size_t n = static_cast<std::size_t>(g.dims().prod());
    std::vector<float> cost(n, std::numeric_limits<float>::infinity());
    std::vector<std::int32_t> parent(n, -1);
    using Item = std::pair<float, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    const std::size_t si = g.index(s);
    cost[si] = 0.0f;
    open.emplace(0.0f, static_cast<std::uint32_t>(si));
    const int sz = g.dims().z(), sx = g.dims().y() * g.dims().z();
    // A robot spawned (or pushed) close to an obstacle may leave its blocked surroundings.
    auto passable = [&](const Eigen::Vector3i& c) {
      return g.clearance(c) >= c_.robot_radius || (g.center(c) - start).norm() < 0.5 || (g.center(c) - goal).norm() < 0.5;
    };
    std::int64_t reached = -1;
    while (!open.empty()) {
      const auto [f, i] = open.top();
      open.pop();
      const Eigen::Vector3i c(static_cast<int>(i / static_cast<std::uint32_t>(sx)),
                              static_cast<int>((i / static_cast<std::uint32_t>(sz)) % static_cast<std::uint32_t>(g.dims().y())),
                              static_cast<int>(i % static_cast<std::uint32_t>(sz)));
      const Vec3 pc = g.center(c);
      if (f > cost[i] + static_cast<float>((pc - goal).norm()) + 1e-4f) continue;  // stale entry
      if ((pc - goal).norm() <= c_.goal_tolerance) {
        reached = i;
        break;
      }
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            if (dx == 0 && dy == 0 && dz == 0) continue;
            const Eigen::Vector3i nc(c.x() + dx, c.y() + dy, c.z() + dz);
            if (!g.inside(nc) || !passable(nc)) continue;
            const double step = c_.resolution * std::sqrt(double(dx * dx + dy * dy + dz * dz));
            const double near = std::max(0.0, c_.preferred_clearance - g.clearance(nc)) / c_.preferred_clearance;
            const float nd = cost[i] + static_cast<float>(step * (1.0 + c_.clearance_cost * near));
            const std::size_t j = g.index(nc);
            if (nd < cost[j]) {
              cost[j] = nd;
              parent[j] = static_cast<std::int32_t>(i);
              open.emplace(nd + static_cast<float>((g.center(nc) - goal).norm()), static_cast<std::uint32_t>(j));
            }
          }
    }
    if (reached < 0) {  // no plan: head straight for the goal and let the replanning retry
      e.path = {start, goal};
      return;
    }
    std::vector<Vec3> raw;
    for (std::int64_t i = reached; i >= 0; i = parent[static_cast<std::size_t>(i)]) {
      const std::uint32_t u = static_cast<std::uint32_t>(i);
      raw.push_back(g.center({static_cast<int>(u / static_cast<std::uint32_t>(sx)),
                              static_cast<int>((u / static_cast<std::uint32_t>(sz)) % static_cast<std::uint32_t>(g.dims().y())),
                              static_cast<int>(u % static_cast<std::uint32_t>(sz))}));
      if (static_cast<std::size_t>(i) == si) break;
    }
    std::reverse(raw.begin(), raw.end());
    raw.front() = start;
    raw.push_back(goal);
    // Shortcut by line of sight.
    e.path.push_back(raw.front());
    std::size_t k = 0;
    while (k + 1 < raw.size()) {
      std::size_t far = k + 1;
      for (std::size_t j = raw.size() - 1; j > k + 1; --j)
        if (free_line(g, raw[k], raw[j])) {
          far = j;
          break;
        }
      e.path.push_back(raw[far]);
      k = far;
    }
  }

  // Closest point on the path from segment `from` on, and the point `ahead` metres further along.
  Vec3 lookahead(EnvPlan& e, const Vec3& p, double ahead, double* off_path) const {
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_seg = e.progress;
    double best_t = 0;
    for (std::size_t s = e.progress; s + 1 < e.path.size() && s < e.progress + 4; ++s) {
      const Vec3 a = e.path[s], b = e.path[s + 1];
      const double len2 = (b - a).squaredNorm();
      const double t = len2 > 0 ? std::clamp((p - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
      const double d = (a + t * (b - a) - p).norm();
      if (d < best) {
        best = d;
        best_seg = s;
        best_t = t;
      }
    }
    e.progress = best_seg;
    *off_path = best;
    Vec3 q = e.path[best_seg] + best_t * (e.path[best_seg + 1] - e.path[best_seg]);
    double left = ahead;
    for (std::size_t s = best_seg; s + 1 < e.path.size(); ++s) {
      const Vec3 b = e.path[s + 1];
      const double d = (b - q).norm();
      if (d >= left) return q + (b - q) * (left / d);
      left -= d;
      q = b;
    }
    return e.path.back();
  }

  void control(EnvPlan& e, const PrivilegedView& pv, std::span<float> a) {
    const VehicleState& v = *pv.vehicle;
    double off = 0;
    Vec3 target = lookahead(e, v.position, c_.lookahead, &off);
    if (off > c_.replan_distance) {
      plan(e, v.position, pv.layout->goal);
      target = lookahead(e, v.position, c_.lookahead, &off);
    }
    Vec3 dir = target - v.position;
    if (dir.norm() > 1e-6) dir.normalize();
    const double clearance = e.grid.clearance_at(v.position);
    const double speed = c_.max_speed * std::clamp((clearance - 0.25) / 0.35, 0.5, 1.0);
    const double yaw = yaw_of(v.attitude);
    const Vec3 v_world = dir * speed;
    const Vec3 v_vehicle = Eigen::AngleAxisd(-yaw, Vec3::UnitZ()) * v_world;
    // Face the direction of travel (where the camera looks), slowly when the motion is vertical.
    const double horiz = std::hypot(dir.x(), dir.y());
    const double heading = horiz > 0.2 ? std::atan2(dir.y(), dir.x()) : yaw;
    const double yaw_rate = std::clamp(c_.yaw_gain * wrap_angle(heading - yaw), -c_.max_yaw_rate, c_.max_yaw_rate);
    // Camera: toward the path 2 m ahead.
    double off2 = 0;
    const std::size_t keep = e.progress;
    const Vec3 far = lookahead(e, v.position, 2.0, &off2) - v.position;
    e.progress = keep;
    double cam_yaw = std::clamp(wrap_angle(std::atan2(far.y(), far.x()) - yaw), -c_.camera_yaw_limit, c_.camera_yaw_limit);
    double cam_pitch = std::clamp(-std::atan2(far.z(), std::hypot(far.x(), far.y())), -c_.camera_pitch_limit,
                                  c_.camera_pitch_limit);
    const ObservationGrid* seen = pv.perception != nullptr ? pv.perception->observed : nullptr;
    if (c_.camera == "explore" && seen != nullptr && path_unseen(e, *seen, v.position) <= c_.path_unseen_threshold)
      explore_direction(e, *seen, v.position, yaw, cam_yaw, cam_pitch);
    else
      e.look_score = 0.0;
    a[0] = static_cast<float>(v_vehicle.x() / c_.max_speed);
    a[1] = static_cast<float>(v_vehicle.y() / c_.max_speed);
    a[2] = static_cast<float>(v_vehicle.z() / c_.max_speed);
    a[3] = static_cast<float>(yaw_rate / c_.max_yaw_rate);
    a[4] = static_cast<float>(cam_pitch / c_.camera_pitch_limit);
    a[5] = static_cast<float>(cam_yaw / c_.camera_yaw_limit);
  }

  // Unobserved voxels on the path's next 2 m (points every 0.2 m and 0.3 m to either side).
  int path_unseen(EnvPlan& e, const ObservationGrid& seen, const Vec3& p) const {
    const std::size_t keep = e.progress;
    int n = 0;
    for (double s = 0.2; s <= 2.0 + 1e-9; s += 0.2) {
      double off = 0;
      const Vec3 q = lookahead(e, p, s, &off);
      const Vec3 d = q - p;
      const Vec3 side = Vec3(-d.y(), d.x(), 0.0).normalized() * 0.3;
      for (const Vec3& x : {q, Vec3(q + side), Vec3(q - side)})
        if (e.grid.clearance_at(x) > 0.05 && !seen.is_observed_at(x)) ++n;
    }
    e.progress = keep;
    return n;
  }

  // Unobserved voxels in the camera's view along body-yaw-frame direction (yaw, pitch): 9 rays
  // (the axis and 8 at +-20 deg), sampled every 0.25 m up to explore_range, each stopping at an
  // obstacle.
  int unseen_in_view(const EnvPlan& e, const ObservationGrid& seen, const Vec3& p, double heading, double pitch) const {
    int n = 0;
    constexpr double kSpread = 20.0 * kPi / 180.0;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        const double h = heading + a * kSpread, el = -(pitch + b * kSpread);
        const Vec3 d(std::cos(el) * std::cos(h), std::cos(el) * std::sin(h), std::sin(el));
        for (double r = 0.5; r <= c_.explore_range + 1e-9; r += 0.25) {
          const Vec3 x = p + r * d;
          if (e.grid.clearance_at(x) <= 0.05) break;  // inside an obstacle or outside the bounds
          if (!seen.is_observed_at(x)) ++n;
        }
      }
    return n;
  }

  // The joint-limited direction that shows the most unobserved voxels; the current one is kept
  // unless another shows a third more (no dithering between near-equal views).
  void explore_direction(EnvPlan& e, const ObservationGrid& seen, const Vec3& p, double yaw, double& cam_yaw,
                         double& cam_pitch) const {
    double best = -1, best_yaw = cam_yaw, best_pitch = cam_pitch;
    for (int i = -3; i <= 3; ++i)
      for (int j = -2; j <= 2; ++j) {
        const double cy = c_.camera_yaw_limit * i / 3.0, cp = c_.camera_pitch_limit * 0.5 * j / 2.0;
        const double score = unseen_in_view(e, seen, p, yaw + cy, cp);
        if (score > best) best = score, best_yaw = cy, best_pitch = cp;
      }
    const double current = unseen_in_view(e, seen, p, yaw + e.look_yaw, e.look_pitch);
    if (e.look_score <= 0.0 || best > 1.33 * current + 1.0) {
      e.look_yaw = best_yaw;
      e.look_pitch = best_pitch;
    }
    e.look_score = std::max(best, 1.0);
    if (best <= 0) return;  // nothing unobserved in reach: keep looking along the path
    cam_yaw = e.look_yaw;
    cam_pitch = e.look_pitch;
  }

  Config c_;
  ThreadPool pool_;
  std::vector<EnvPlan> envs_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ExpertPolicy, "apnav.policy.expert",
             "privileged expert: A* on the ground-truth map, path following, camera along the path")
