// apnav.action_filter.clearance: a safety layer on what the policy itself observes. The occupied
// cells of the robot's 21^3 local grid (apnav.mapping.local_map, the grid the policy sees) within
// `influence` of the robot are sorted by the direction from the robot's collision box to them (the
// dominant axis of that direction: ahead, behind, left, right, above, below), and the nearest cell
// of each direction bounds the commanded velocity's component toward it: at a gap g between the box
// and the cell, at most sqrt(2 a (g' - margin)), the speed from which deceleration a stops the robot
// `margin` short of it (zero at g' <= margin), where g' is g less the distance the robot covers
// toward the cell at its present velocity in `response_time` (the velocity controller's lag). The
// command becomes the admissible velocity closest to it (a small quadratic programme: the component
// along a wall is kept, so the robot slides past instead of stopping). Only the nearest cell per direction counts: the cells of one flat wall
// beside the nearest one would each bound a slide along the wall that never brings it nearer.
// Nothing privileged is read, so it runs unchanged on a robot (apnav node policy). Apply after
// apnav.action_filter.scale (it works in m/s in the vehicle frame).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "apnav/error.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/sim/grid_clearance.hpp"

namespace apnav::plugins {

struct ClearanceConfig {
  double margin = 0.1;
  double deceleration = 1.0;
  double response_time = 0.2;
  double influence = 1.0;
  bool unknown_is_occupied = false;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("margin", margin, "gap to an occupied cell at which the speed toward it reaches zero (m)", at_least(0.0));
    a("deceleration", deceleration, "the speed toward a cell is at most sqrt(2 deceleration (gap - margin)) (m/s^2)",
      greater_than(0.0));
    a("response_time", response_time,
      "the gap is first shortened by the robot's present speed toward the cell times this (s): the controller's lag",
      at_least(0.0));
    a("influence", influence,
      "cells farther than this from the robot's centre are ignored (m); the grid reaches 10 cells each way",
      greater_than(0.0));
    a("unknown_is_occupied", unknown_is_occupied, "treat never-observed cells as occupied (more cautious)");
  }
};

class ClearanceActionFilter final : public ActionFilter {
 public:
  using Config = ClearanceConfig;
  explicit ClearanceActionFilter(const Config& c) : c_(c) {}

  // The box of the robot's collision shapes about its body origin (half extents), for the gaps.
  void bind(const RobotModel& robot) override {
    Vec3 h = Vec3::Zero();
    for (const CollisionShape& s : robot.collision_shapes()) {
      Vec3 half;
      switch (s.type) {
        case CollisionShape::Type::kBox: half = 0.5 * s.size; break;
        case CollisionShape::Type::kSphere: half = Vec3::Constant(s.size.x()); break;
        case CollisionShape::Type::kCylinder: half = Vec3(s.size.x(), s.size.x(), 0.5 * s.size.y()); break;
      }
      for (int corner = 0; corner < 8; ++corner) {
        const Vec3 local((corner & 1) ? half.x() : -half.x(), (corner & 2) ? half.y() : -half.y(),
                         (corner & 4) ? half.z() : -half.z());
        h = h.cwiseMax((s.T_B_S * local).cwiseAbs());
      }
    }
    if (h.isZero())
      throw ModelError(robot.source() + ": apnav.action_filter.clearance needs the robot's collision geometry");
    half_extents_ = h;
  }

  [[nodiscard]] PerceptionProducts reads() const override { return perception_product::kLocalGrid; }

  void apply(const ActionContext& ctx, std::span<const float> /*raw*/, Command& cmd) const override {
    if (ctx.perception == nullptr || !ctx.perception->has_local_grid || ctx.perception->local_grid_resolution <= 0)
      throw ConfigError(
          "apnav.action_filter.clearance: no local grid this step; it needs the robot's grid (mapping: "
          "apnav.mapping.local_map)");
    const Perception& p = *ctx.perception;
    const double res = p.local_grid_resolution;
    // The grid's axes in the vehicle frame (the command's: yaw-aligned, level): the identity for a
    // vehicle-frame grid; a body-frame grid adds the robot's roll and pitch.
    const Quat q = p.local_grid_attitude;
    const Mat3 R = Eigen::AngleAxisd(-yaw_of(q), Vec3::UnitZ()).toRotationMatrix() * q.toRotationMatrix();
    constexpr int S = LocalGrid::kSide, C = LocalGrid::kCenter;
    const double influence2 = c_.influence * c_.influence;
    std::array<Bound, 6> nearest;  // per direction class (+x, -x, +y, -y, +z, -z)
    nearest.fill(Bound{Vec3::Zero(), 0.0, std::numeric_limits<double>::infinity()});
    for (int i = 0; i < S; ++i)
      for (int j = 0; j < S; ++j)
        for (int k = 0; k < S; ++k) {
          const std::uint8_t s = p.local_grid.at(i, j, k);
          if (s != LocalGrid::kOccupied && !(c_.unknown_is_occupied && s == LocalGrid::kUnknown)) continue;
          const Vec3 offset = R * (Vec3(i - C, j - C, k - C) * res);
          if (offset.squaredNorm() > influence2) continue;
          const CellClearance cc = cell_clearance(offset, half_extents_, res);
          Bound b{cc.normal, 0.0, cc.gap};
          int axis = 0;
          b.normal.cwiseAbs().maxCoeff(&axis);
          const int cls = 2 * axis + (b.normal[axis] < 0 ? 1 : 0);
          if (b.gap < nearest[static_cast<std::size_t>(cls)].gap) nearest[static_cast<std::size_t>(cls)] = b;
        }
    // The directions with a cell, first in the array; each one's allowed speed with the lag.
    const auto end = std::remove_if(nearest.begin(), nearest.end(), [](const Bound& b) { return !std::isfinite(b.gap); });
    const int count = static_cast<int>(end - nearest.begin());
    if (count == 0) return;
    const Vec3 now = ctx.vehicle != nullptr
                         ? Vec3(Eigen::AngleAxisd(-yaw_of(ctx.vehicle->attitude), Vec3::UnitZ()) * ctx.vehicle->velocity)
                         : Vec3::Zero();  // the present velocity in the vehicle frame
    for (auto b = nearest.begin(); b != end; ++b) {
      const double gap = b->gap - c_.response_time * std::max(0.0, now.dot(b->normal));
      b->allowed = std::sqrt(2.0 * c_.deceleration * std::max(0.0, gap - c_.margin));
    }
    // The admissible velocity nearest the command: min |v - v_cmd|^2 subject to n_i . v <= allowed_i,
    // by Hildreth's dual coordinate ascent (exact for these few constraints in a few sweeps).
    Vec3 v = cmd.velocity;
    std::array<double, 6> lambda{};
    for (int sweep = 0; sweep < 100; ++sweep) {
      double largest = 0.0;
      for (int b = 0; b < count; ++b) {
        const Bound& c = nearest[static_cast<std::size_t>(b)];
        double& l = lambda[static_cast<std::size_t>(b)];
        const double next = std::max(0.0, l + (c.normal.dot(v) - c.allowed));
        v -= (next - l) * c.normal;
        largest = std::max(largest, std::abs(next - l));
        l = next;
      }
      if (largest < 1e-12) break;
    }
    cmd.velocity = v;
  }

 private:
  struct Bound {
    Vec3 normal;
    double allowed;
    double gap;
  };

  Config c_;
  Vec3 half_extents_ = Vec3::Zero();
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ClearanceActionFilter, "apnav.action_filter.clearance",
             "bounds the velocity toward occupied cells of the robot's own local grid (a safety layer)")
