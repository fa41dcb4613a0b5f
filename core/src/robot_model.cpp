#include "apnav/robot_model.hpp"

#include <console_bridge/console.h>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>

#include "apnav/error.hpp"

namespace apnav {
namespace {

// urdfdom reports parse problems through console_bridge; collect them for our error message.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

Pose to_pose(const urdf::Pose& p) {
  Pose T = Pose::Identity();
  T.linear() = Quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return T;
}

std::string joint_type(int t) {
  switch (t) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

}  // namespace

RobotModel RobotModel::load(const std::filesystem::path& urdf) {
  std::error_code ec;
  if (!std::filesystem::exists(urdf, ec)) throw ModelError(urdf.string() + ": robot file not found");
  std::ifstream in(urdf);
  if (!in) throw ModelError(urdf.string() + ": robot file cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), urdf.string());
}

RobotModel RobotModel::parse(const std::string& xml, const std::string& source) {
  urdf::ModelInterfaceSharedPtr model;
  {
    static std::mutex m;  // console_bridge's handler is global
    std::lock_guard lock(m);
    CollectingHandler handler;
    console_bridge::useOutputHandler(&handler);
    model = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!model) {
      throw ModelError(source + ": not a valid URDF" +
                       (handler.messages.empty() ? std::string() : ": " + handler.messages));
    }
  }

  RobotModel r;
  r.name_ = model->getName();
  r.source_ = source;
  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw ModelError(source + ": URDF has no root link");
  r.base_link_ = root->name;

  for (const auto& [name, j] : model->joints_) {
    JointInfo info;
    info.name = name;
    info.type = joint_type(j->type);
    info.parent = j->parent_link_name;
    info.child = j->child_link_name;
    info.T_parent_joint = to_pose(j->parent_to_joint_origin_transform);
    info.axis = Vec3(j->axis.x, j->axis.y, j->axis.z);
    if (info.axis.norm() > 0) info.axis.normalize();
    if (j->limits && (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::PRISMATIC)) {
      info.limited = true;
      info.lower = j->limits->lower;
      info.upper = j->limits->upper;
      info.max_velocity = j->limits->velocity;
      if (info.lower > info.upper)
        throw ModelError(fmt::format("{}: joint '{}': lower limit {} exceeds upper limit {}", source, name, info.lower,
                                     info.upper));
    }
    r.joints_.push_back(std::move(info));
  }
  std::sort(r.joints_.begin(), r.joints_.end(), [](auto& a, auto& b) { return a.name < b.name; });

  for (const auto& [name, l] : model->links_) {
    LinkInfo info;
    info.name = name;
    if (l->parent_joint) info.parent_joint = l->parent_joint->name;
    if (l->inertial) {
      info.has_inertial = true;
      info.mass = l->inertial->mass;
      info.com = to_pose(l->inertial->origin).translation();
      const Mat3 R = to_pose(l->inertial->origin).linear();
      const auto& in = *l->inertial;
      Mat3 I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      info.inertia = R * I * R.transpose();
      if (!(info.mass >= 0.0))
        throw ModelError(fmt::format("{}: link '{}': mass {} is negative; masses must be >= 0 kg", source, name,
                                     info.mass));
      Eigen::SelfAdjointEigenSolver<Mat3> es(I);
      const Vec3 ev = es.eigenvalues();
      if (ev.minCoeff() < 0.0 || ev(0) + ev(1) < ev(2) * (1 - 1e-9))
        throw ModelError(fmt::format("{}: link '{}': inertia is not physical (principal moments {:.3g}, {:.3g}, "
                                     "{:.3g}: each must be >= 0 and no one larger than the sum of the others)",
                                     source, name, ev(0), ev(1), ev(2)));
    }
    r.links_.push_back(std::move(info));
  }
  std::sort(r.links_.begin(), r.links_.end(), [](auto& a, auto& b) { return a.name < b.name; });

  const LinkInfo& base = r.link(r.base_link_);
  if (!base.has_inertial)
    throw ModelError(fmt::format("{}: root link '{}' has no <inertial>: the simulator needs its mass and inertia",
                                 source, r.base_link_));
  if (!(base.mass > 0.0))
    throw ModelError(fmt::format("{}: root link '{}' has mass {}; expected a positive mass in kg", source,
                                 r.base_link_, base.mass));

  // Composite mass properties, joints at zero.
  double m = 0;
  Vec3 mc = Vec3::Zero();
  for (const auto& l : r.links_) {
    if (!l.has_inertial) continue;
    const Pose T = r.link_pose(l.name);
    m += l.mass;
    mc += l.mass * (T * l.com);
  }
  r.mass_ = m;
  r.com_ = mc / m;
  r.inertia_.setZero();
  for (const auto& l : r.links_) {
    if (!l.has_inertial) continue;
    const Pose T = r.link_pose(l.name);
    const Mat3 R = T.linear();
    const Vec3 d = T * l.com - r.com_;
    r.inertia_ += R * l.inertia * R.transpose() + l.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }

  // Collision shapes of links rigidly attached to the base.
  for (const auto& [name, l] : model->links_) {
    bool rigid = true;
    for (const JointInfo* j : r.chain_to(name)) rigid = rigid && j->type == "fixed";
    if (!rigid) continue;
    const Pose T_B_L = r.link_pose(name);
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry) continue;
      CollisionShape s;
      s.link = name;
      s.T_B_S = T_B_L * to_pose(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          auto b = std::static_pointer_cast<urdf::Box>(c->geometry);
          s.type = CollisionShape::Type::kBox;
          s.size = Vec3(b->dim.x, b->dim.y, b->dim.z);
          break;
        }
        case urdf::Geometry::SPHERE: {
          auto sp = std::static_pointer_cast<urdf::Sphere>(c->geometry);
          s.type = CollisionShape::Type::kSphere;
          s.size = Vec3(sp->radius, 0, 0);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          auto cy = std::static_pointer_cast<urdf::Cylinder>(c->geometry);
          s.type = CollisionShape::Type::kCylinder;
          s.size = Vec3(cy->radius, cy->length, 0);
          break;
        }
        default:
          throw ModelError(fmt::format("{}: link '{}': collision meshes are not supported for the robot; use a "
                                       "box, sphere or cylinder",
                                       source, name));
      }
      // Every dimension the shape uses must be a positive, finite length (NaN fails the test too).
      const int dims = s.type == CollisionShape::Type::kBox ? 3 : s.type == CollisionShape::Type::kCylinder ? 2 : 1;
      for (int k = 0; k < dims; ++k)
        if (!(s.size[k] > 0.0) || !std::isfinite(s.size[k]))
          throw ModelError(fmt::format("{}: link '{}': collision {} has size {} in dimension {}; expected a positive "
                                       "length in metres",
                                       source, name,
                                       s.type == CollisionShape::Type::kBox        ? "box"
                                       : s.type == CollisionShape::Type::kCylinder ? "cylinder (radius, length)"
                                                                                   : "sphere (radius)",
                                       s.size[k], k));
      r.collision_.push_back(s);
    }
  }
  if (r.collision_.empty())
    throw ModelError(fmt::format("{}: no collision geometry on '{}' or the links fixed to it: the simulator "
                                 "cannot detect crashes without one",
                                 source, r.base_link_));
  for (const auto& s : r.collision_) {
    double local = 0;
    switch (s.type) {
      case CollisionShape::Type::kBox: local = 0.5 * s.size.norm(); break;
      case CollisionShape::Type::kSphere: local = s.size.x(); break;
      case CollisionShape::Type::kCylinder: local = std::hypot(s.size.x(), 0.5 * s.size.y()); break;
    }
    r.bounding_radius_ = std::max(r.bounding_radius_, s.T_B_S.translation().norm() + local);
  }
  return r;
}

const JointInfo& RobotModel::joint(std::string_view name) const {
  for (const auto& j : joints_)
    if (j.name == name) return j;
  std::string list;
  for (const auto& j : joints_) list += (list.empty() ? "" : ", ") + j.name;
  throw ModelError(fmt::format("{}: no joint named '{}' (joints: {})", source_, name, list.empty() ? "none" : list));
}

const LinkInfo& RobotModel::link(std::string_view name) const {
  for (const auto& l : links_)
    if (l.name == name) return l;
  std::string list;
  for (const auto& l : links_) list += (list.empty() ? "" : ", ") + l.name;
  throw ModelError(fmt::format("{}: no link named '{}' (links: {})", source_, name, list));
}

bool RobotModel::has_link(std::string_view name) const {
  return std::any_of(links_.begin(), links_.end(), [&](const LinkInfo& l) { return l.name == name; });
}
bool RobotModel::has_joint(std::string_view name) const {
  return std::any_of(joints_.begin(), joints_.end(), [&](const JointInfo& j) { return j.name == name; });
}

std::vector<const JointInfo*> RobotModel::chain_to(std::string_view link_name) const {
  std::vector<const JointInfo*> chain;
  std::string cur(link_name);
  while (cur != base_link_) {
    const LinkInfo& l = link(cur);
    if (l.parent_joint.empty()) break;
    const JointInfo& j = joint(l.parent_joint);
    chain.push_back(&j);
    cur = j.parent;
  }
  std::reverse(chain.begin(), chain.end());
  return chain;
}

Pose RobotModel::link_pose(std::string_view link_name) const {
  Pose T = Pose::Identity();
  for (const JointInfo* j : chain_to(link_name)) T = T * j->T_parent_joint;
  return T;
}

std::string RobotModel::summary() const {
  std::string s = fmt::format("robot '{}' (root link '{}'): mass {:.4g} kg, centre of mass ({:.3g}, {:.3g}, {:.3g}) m\n",
                              name_, base_link_, mass_, com_.x(), com_.y(), com_.z());
  s += fmt::format("  inertia about CoM: diag ({:.4g}, {:.4g}, {:.4g}) kg m^2\n", inertia_(0, 0), inertia_(1, 1),
                   inertia_(2, 2));
  for (const auto& c : collision_) {
    const Vec3 p = c.T_B_S.translation();
    const char* type = c.type == CollisionShape::Type::kBox ? "box" : c.type == CollisionShape::Type::kSphere ? "sphere" : "cylinder";
    s += fmt::format("  collision {} on '{}': size ({:.3g}, {:.3g}, {:.3g}) at ({:.3g}, {:.3g}, {:.3g})\n", type, c.link,
                     c.size.x(), c.size.y(), c.size.z(), p.x(), p.y(), p.z());
  }
  for (const auto& j : joints_) {
    if (j.type == "fixed") continue;
    s += fmt::format("  joint '{}' ({}): {} -> {}, axis ({:.3g}, {:.3g}, {:.3g})", j.name, j.type, j.parent, j.child,
                     j.axis.x(), j.axis.y(), j.axis.z());
    if (j.limited) s += fmt::format(", limits [{:.1f}, {:.1f}] deg", j.lower * 180 / kPi, j.upper * 180 / kPi);
    s += "\n";
  }
  return s;
}

}  // namespace apnav
