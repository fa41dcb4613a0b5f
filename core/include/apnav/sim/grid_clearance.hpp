// Clearance between the robot's box and a cell of its local grid, shared by the plugins that keep
// the robot off what its grid holds (apnav.reward.braking, apnav.action_filter.clearance).
#pragma once

#include "apnav/math.hpp"

namespace apnav {

struct CellClearance {
  double gap = 0.0;            ///< from the box to the cell's cube (m); 0 when they touch or overlap
  Vec3 normal = Vec3::Zero();  ///< unit direction from the box's nearest point to the cell
};

/// The box of half extents `half` about the origin against the cube of side `res` centred at
/// `offset` (both in the same axes): the distance between them, and the direction from the box to
/// the cell (where they touch or overlap: the axis along which the cell is least inside).
inline CellClearance cell_clearance(const Vec3& offset, const Vec3& half, double res) {
  const Vec3 outside = offset.cwiseAbs() - (half + Vec3::Constant(0.5 * res));
  const Vec3 d = outside.cwiseMax(0.0).cwiseProduct(offset.cwiseSign());
  CellClearance c;
  c.gap = d.norm();
  if (c.gap > 1e-12) {
    c.normal = d / c.gap;
    return c;
  }
  int axis = 0;
  outside.maxCoeff(&axis);
  c.normal[axis] = offset[axis] < 0 ? -1.0 : 1.0;
  c.gap = 0.0;
  return c;
}

}  // namespace apnav
