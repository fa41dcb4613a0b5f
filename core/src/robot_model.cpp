#include "apnav/robot_model.hpp"

#include <console_bridge/console.h>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <locale>
#include <map>
#include <mutex>
#include <sstream>

#include "apnav/error.hpp"
#include "apnav/files.hpp"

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

// The numeric attributes apnav uses, by element. urdfdom reads "nan" and "inf" as numbers (or as 0),
// so each is checked here to be a list of finite numbers before urdfdom sees the file.
const std::vector<const char*>* numeric_attributes(std::string_view element) {
  static const std::vector<const char*> mass{"value"}, inertia{"ixx", "ixy", "ixz", "iyy", "iyz", "izz"},
      origin{"xyz", "rpy"}, box{"size"}, radius{"radius"}, cylinder{"radius", "length"}, axis{"xyz"},
      limit{"lower", "upper", "effort", "velocity"};
  if (element == "mass") return &mass;
  if (element == "inertia") return &inertia;
  if (element == "origin") return &origin;
  if (element == "box") return &box;
  if (element == "sphere") return &radius;
  if (element == "cylinder") return &cylinder;
  if (element == "axis") return &axis;
  if (element == "limit") return &limit;
  return nullptr;
}

bool finite_numbers(const std::string& text) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  std::string token;
  bool any = false;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(v)) return false;
    any = true;
  }
  return any;
}

// Where the element sits, for messages: "link 'arm'", "joint 'j1'" or the element's own name.
std::string owner_of(const TiXmlElement* e) {
  for (const TiXmlNode* n = e; n != nullptr; n = n->Parent()) {
    const TiXmlElement* el = n->ToElement();
    if (el == nullptr) continue;
    const std::string v = el->ValueStr();
    if ((v == "link" || v == "joint") && el->Attribute("name") != nullptr)
      return fmt::format("{} '{}'", v, el->Attribute("name"));
  }
  return "robot";
}

// Bounds and numbers checked on the raw XML, before urdfdom: nesting (its parser recurses per
// level), the number of links, and every numeric attribute that apnav uses.
void check_robot_xml(const std::string& xml, const std::string& source) {
  if (std::string why = xml_nesting_problem(xml, limits::kXmlDepth); !why.empty())
    throw ModelError(source + ": " + why);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    throw ModelError(fmt::format("{}: not a valid URDF: XML error at line {}: {}", source, doc.ErrorRow(),
                                 doc.ErrorDesc()));
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || robot->ValueStr() != "robot")
    throw ModelError(source + ": not a valid URDF: the top element must be <robot>");
  int links = 0;
  for (const TiXmlElement* l = robot->FirstChildElement("link"); l != nullptr; l = l->NextSiblingElement("link"))
    if (++links > limits::kRobotLinks)
      throw ModelError(fmt::format("{}: more than {} links; apnav reads robots of at most {}", source,
                                   limits::kRobotLinks, limits::kRobotLinks));
  // The joints must make the links a tree: a joint whose parent is its own child, or a ring of
  // joints, would leave urdfdom's model a cycle of shared pointers (never freed) and the chain to
  // the root endless (both found by fuzzing). Each chain is walked once (visited links are done).
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* pl = p != nullptr ? p->Attribute("link") : nullptr;
    const char* cl = c != nullptr ? c->Attribute("link") : nullptr;
    if (pl != nullptr && cl != nullptr) parent_of[cl] = pl;
  }
  std::map<std::string, int> state;  // 1: on the chain being walked, 2: leads to a root
  for (const auto& [child, parent] : parent_of) {
    std::vector<std::string> chain;
    for (std::string cur = child;;) {
      int& st = state[cur];
      if (st == 2) break;
      if (st == 1)
        throw ModelError(fmt::format("{}: the joints form a loop through link '{}'; a URDF's links must form a tree",
                                     source, cur));
      st = 1;
      chain.push_back(cur);
      const auto up = parent_of.find(cur);
      if (up == parent_of.end()) break;
      cur = up->second;
    }
    for (const auto& l : chain) state[l] = 2;
  }
  // Depth-first over every element, without recursion.
  std::vector<const TiXmlElement*> todo{robot};
  while (!todo.empty()) {
    const TiXmlElement* e = todo.back();
    todo.pop_back();
    if (const auto* attrs = numeric_attributes(e->ValueStr()))
      for (const char* a : *attrs)
        if (const char* v = e->Attribute(a); v != nullptr && !finite_numbers(v))
          throw ModelError(fmt::format("{}: {} (line {}): <{} {}=\"{}\">: expected finite numbers", source,
                                       owner_of(e), e->Row(), e->ValueStr(), a, v));
    for (const TiXmlElement* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) todo.push_back(c);
  }
}

}  // namespace

RobotModel RobotModel::load(const std::filesystem::path& urdf) {
  return parse(read_whole_file_or_throw<ModelError>(urdf, limits::kRobotFileBytes, "robot file"),
               urdf.string());
}

RobotModel RobotModel::parse(const std::string& text, const std::string& source) {
  // TinyXML 2.6 (under urdfdom too) steps over a UTF-8 lead byte's whole sequence, past the string's
  // end when the text stops inside one (fuzzing found the over-read): NUL padding keeps that inside
  // the buffer, and the parsers stop at the first NUL as before.
  std::string xml = text;
  xml.append(64, '\0');
  check_robot_xml(xml, source);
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

  // Every link's pose in the base frame (joints at zero) and whether only fixed joints lead to it,
  // each computed once from its parent's: walking every link's chain would be quadratic in a long one.
  const std::size_t n_links = r.links_.size();
  std::vector<Pose> link_T(n_links, Pose::Identity());
  std::vector<char> link_rigid(n_links, 1), known(n_links, 0);
  auto index_of = [&](const std::string& name) { return static_cast<std::size_t>(&r.link(name) - r.links_.data()); };
  std::vector<std::size_t> walk;
  for (std::size_t i = 0; i < n_links; ++i) {
    std::size_t cur = i;
    while (!known[cur] && r.links_[cur].name != r.base_link_ && !r.links_[cur].parent_joint.empty()) {
      walk.push_back(cur);  // ends: check_robot_xml refused loops
      cur = index_of(r.joint(r.links_[cur].parent_joint).parent);
    }
    known[cur] = 1;
    for (; !walk.empty(); walk.pop_back()) {
      const std::size_t k = walk.back();
      const JointInfo& j = r.joint(r.links_[k].parent_joint);
      link_T[k] = link_T[cur] * j.T_parent_joint;
      link_rigid[k] = static_cast<char>(link_rigid[cur] && j.type == "fixed");
      known[k] = 1;
      cur = k;
    }
  }

  // Composite mass properties, joints at zero.
  double m = 0;
  Vec3 mc = Vec3::Zero();
  for (std::size_t i = 0; i < n_links; ++i) {
    const LinkInfo& l = r.links_[i];
    if (!l.has_inertial) continue;
    m += l.mass;
    mc += l.mass * (link_T[i] * l.com);
  }
  r.mass_ = m;
  r.com_ = mc / m;
  r.inertia_.setZero();
  for (std::size_t i = 0; i < n_links; ++i) {
    const LinkInfo& l = r.links_[i];
    if (!l.has_inertial) continue;
    const Pose& T = link_T[i];
    const Mat3 R = T.linear();
    const Vec3 d = T * l.com - r.com_;
    r.inertia_ += R * l.inertia * R.transpose() + l.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }

  // Collision shapes of links rigidly attached to the base.
  for (const auto& [name, l] : model->links_) {
    const std::size_t li = index_of(name);
    if (!link_rigid[li]) continue;
    const Pose T_B_L = link_T[li];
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

namespace {
// joints_ and links_ are sorted by name (parse), so lookups are binary searches.
template <class Info>
const Info* find_by_name(const std::vector<Info>& v, std::string_view name) {
  auto it = std::lower_bound(v.begin(), v.end(), name, [](const Info& a, std::string_view n) { return a.name < n; });
  return it != v.end() && it->name == name ? &*it : nullptr;
}
}  // namespace

const JointInfo& RobotModel::joint(std::string_view name) const {
  if (const JointInfo* j = find_by_name(joints_, name)) return *j;
  std::string list;
  for (const auto& j : joints_) list += (list.empty() ? "" : ", ") + j.name;
  throw ModelError(fmt::format("{}: no joint named '{}' (joints: {})", source_, name, list.empty() ? "none" : list));
}

const LinkInfo& RobotModel::link(std::string_view name) const {
  if (const LinkInfo* l = find_by_name(links_, name)) return *l;
  std::string list;
  for (const auto& l : links_) list += (list.empty() ? "" : ", ") + l.name;
  throw ModelError(fmt::format("{}: no link named '{}' (links: {})", source_, name, list));
}

bool RobotModel::has_link(std::string_view name) const { return find_by_name(links_, name) != nullptr; }
bool RobotModel::has_joint(std::string_view name) const { return find_by_name(joints_, name) != nullptr; }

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
