// The robot as its URDF describes it: mass, inertia, collision geometry, joints and frames.
// Everything the simulator knows about the vehicle comes from here, nothing is hard-coded.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "apnav/math.hpp"

namespace apnav {

struct CollisionShape {
  enum class Type { kBox, kSphere, kCylinder };
  Type type = Type::kBox;
  Vec3 size = Vec3::Zero();  ///< box: full extents; sphere: (radius, -, -); cylinder: (radius, length, -)
  Pose T_B_S = Pose::Identity();  ///< shape pose in the body (base_link) frame
  std::string link;  ///< link it belongs to
};

struct JointInfo {
  std::string name;
  std::string type;  ///< revolute, continuous, prismatic, fixed, floating, planar
  std::string parent;
  std::string child;
  Pose T_parent_joint = Pose::Identity();
  Vec3 axis = Vec3::UnitX();
  bool limited = false;
  double lower = 0.0;
  double upper = 0.0;
  double max_velocity = 0.0;  ///< 0 = not given
};

struct LinkInfo {
  std::string name;
  bool has_inertial = false;
  double mass = 0.0;
  Vec3 com = Vec3::Zero();        ///< in the link frame
  Mat3 inertia = Mat3::Zero();    ///< about the link's CoM, in the link frame
  std::string parent_joint;       ///< empty for the root
};

class RobotModel {
 public:
  /// Reads and validates a URDF. Throws ModelError naming the file and what is wrong: unreadable
  /// or malformed XML, a joint naming a missing link, a root link without <inertial>, a negative
  /// mass, a non-physical inertia, no collision geometry.
  static RobotModel load(const std::filesystem::path& urdf);
  /// Same from XML text; `source` names it in messages.
  static RobotModel parse(const std::string& xml, const std::string& source);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& base_link() const { return base_link_; }

  /// Total mass of all links (kg).
  [[nodiscard]] double mass() const { return mass_; }
  /// Composite centre of mass in the body frame, joints at zero.
  [[nodiscard]] const Vec3& center_of_mass() const { return com_; }
  /// Composite inertia about the centre of mass, in body axes, joints at zero (kg m^2).
  [[nodiscard]] const Mat3& inertia() const { return inertia_; }
  /// Collision shapes of the links rigidly attached to the base, in the body frame.
  [[nodiscard]] const std::vector<CollisionShape>& collision_shapes() const { return collision_; }
  /// Radius of a sphere about the body origin that contains every collision shape.
  [[nodiscard]] double bounding_radius() const { return bounding_radius_; }

  [[nodiscard]] const std::vector<LinkInfo>& links() const { return links_; }
  [[nodiscard]] const std::vector<JointInfo>& joints() const { return joints_; }
  /// Throws ModelError listing the joints that exist.
  [[nodiscard]] const JointInfo& joint(std::string_view name) const;
  [[nodiscard]] const LinkInfo& link(std::string_view name) const;
  [[nodiscard]] bool has_link(std::string_view name) const;
  [[nodiscard]] bool has_joint(std::string_view name) const;

  /// Pose of `link` in the body frame with every movable joint at zero.
  [[nodiscard]] Pose link_pose(std::string_view link) const;
  /// Joints on the path from the base to `link`, base first.
  [[nodiscard]] std::vector<const JointInfo*> chain_to(std::string_view link) const;

  /// A one-paragraph human summary (apnav check).
  [[nodiscard]] std::string summary() const;

 private:
  std::string name_;
  std::string source_;
  std::string base_link_;
  double mass_ = 0.0;
  Vec3 com_ = Vec3::Zero();
  Mat3 inertia_ = Mat3::Zero();
  double bounding_radius_ = 0.0;
  std::vector<CollisionShape> collision_;
  std::vector<LinkInfo> links_;
  std::vector<JointInfo> joints_;
};

}  // namespace apnav
