#include "apnav/world.hpp"

#include <fmt/format.h>

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <mutex>

#include "apnav/error.hpp"
#include "apnav/robot_model.hpp"

namespace apnav {
namespace {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

std::mutex& bvh_mutex() {
  static std::mutex m;
  return m;
}

// Mesh BVHs are built once and kept with the mesh, so a thousand envs sharing a station hall share
// one BVH.
std::shared_ptr<fcl::CollisionGeometryd> mesh_bvh(const TriangleMesh& mesh) {
  std::lock_guard lock(bvh_mutex());
  if (mesh.collision_bvh) return std::static_pointer_cast<fcl::CollisionGeometryd>(mesh.collision_bvh);
  auto bvh = std::make_shared<Bvh>();
  std::vector<fcl::Vector3d> v;
  v.reserve(mesh.vertices.size());
  for (const auto& p : mesh.vertices) v.emplace_back(p.cast<double>());
  std::vector<fcl::Triangle> t;
  t.reserve(mesh.triangles.size());
  for (const auto& tri : mesh.triangles)
    t.emplace_back(static_cast<std::size_t>(tri[0]), static_cast<std::size_t>(tri[1]), static_cast<std::size_t>(tri[2]));
  bvh->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
  bvh->addSubModel(v, t);
  bvh->endModel();
  bvh->computeLocalAABB();
  mesh.collision_bvh = bvh;
  return bvh;
}

std::shared_ptr<fcl::CollisionGeometryd> geometry_of(const WorldObject& o) {
  switch (o.shape) {
    case WorldObject::Shape::kBox: return std::make_shared<fcl::Boxd>(o.size.x(), o.size.y(), o.size.z());
    case WorldObject::Shape::kSphere: return std::make_shared<fcl::Sphered>(o.size.x());
    case WorldObject::Shape::kCylinder: return std::make_shared<fcl::Cylinderd>(o.size.x(), o.size.y());
    case WorldObject::Shape::kMesh: return mesh_bvh(*o.mesh);
  }
  return nullptr;
}

fcl::Transform3d to_fcl(const Pose& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

Vec3 box_half_extent(const Mat3& R, const Vec3& half) { return R.cwiseAbs() * half; }

}  // namespace

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d b;
  for (const auto& v : vertices) b.extend(v.cast<double>());
  return b;
}

Eigen::AlignedBox3d WorldObject::world_bounds() const {
  const Vec3 c = T_W_O.translation();
  const Mat3& R = T_W_O.linear();
  switch (shape) {
    case Shape::kBox: {
      const Vec3 h = box_half_extent(R, 0.5 * size);
      return {c - h, c + h};
    }
    case Shape::kSphere: return {c - Vec3::Constant(size.x()), c + Vec3::Constant(size.x())};
    case Shape::kCylinder: {
      const Vec3 h = box_half_extent(R, Vec3(size.x(), size.x(), 0.5 * size.y()));
      return {c - h, c + h};
    }
    case Shape::kMesh: {
      Eigen::AlignedBox3d b;
      for (const auto& v : mesh->vertices) b.extend(T_W_O * v.cast<double>());
      return b;
    }
  }
  return {};
}

// ---------------------------------------------------------------- World
struct World::Collision {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
};

World::World() = default;
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

void World::clear() {
  objects_.clear();
  collision_.reset();
}

void World::add(WorldObject object) {
  if (object.shape == WorldObject::Shape::kMesh && !object.mesh)
    throw ModelError("world object of shape mesh has no mesh");
  objects_.push_back(std::move(object));
  collision_.reset();
}

void World::finalize() {
  auto c = std::make_unique<Collision>();
  c->objects.reserve(objects_.size());
  std::vector<fcl::CollisionObjectd*> raw;
  for (const auto& o : objects_) {
    auto obj = std::make_unique<fcl::CollisionObjectd>(geometry_of(o), to_fcl(o.T_W_O));
    obj->computeAABB();
    raw.push_back(obj.get());
    c->objects.push_back(std::move(obj));
  }
  c->manager.registerObjects(raw);
  c->manager.setup();
  collision_ = std::move(c);
  rays_.build(objects_);
}

// ---------------------------------------------------------------- RobotCollider
struct RobotCollider::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> shapes;
  std::vector<Pose> T_B_S;
};

RobotCollider::RobotCollider(const RobotModel& robot) : impl_(std::make_unique<Impl>()) {
  for (const auto& s : robot.collision_shapes()) {
    std::shared_ptr<fcl::CollisionGeometryd> g;
    switch (s.type) {
      case CollisionShape::Type::kBox: g = std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z()); break;
      case CollisionShape::Type::kSphere: g = std::make_shared<fcl::Sphered>(s.size.x()); break;
      case CollisionShape::Type::kCylinder: g = std::make_shared<fcl::Cylinderd>(s.size.x(), s.size.y()); break;
    }
    impl_->shapes.push_back(std::make_unique<fcl::CollisionObjectd>(g));
    impl_->T_B_S.push_back(s.T_B_S);
  }
}
RobotCollider::~RobotCollider() = default;
RobotCollider::RobotCollider(RobotCollider&&) noexcept = default;
RobotCollider& RobotCollider::operator=(RobotCollider&&) noexcept = default;

// The first contact of any robot shape with any world object; with `locate`, FCL also computes
// where it is (else the contact is left at its defaults).
std::optional<RobotCollider::Contact> RobotCollider::first_contact(const World& world, const Pose& T_W_B, bool locate) {
  if (!world.collision_) throw Error("World::finalize() must be called before collision queries");
  struct Data {
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    const fcl::CollisionGeometryd* robot = nullptr;
    std::optional<Contact> contact;
  } data;
  data.request.enable_contact = locate;
  auto callback = [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* p) -> bool {
    auto* d = static_cast<Data*>(p);
    d->result.clear();
    fcl::collide(a, b, d->request, d->result);
    if (!d->result.isCollision()) return false;
    d->contact = Contact{};
    if (d->request.enable_contact && d->result.numContacts() > 0) {
      const auto& c = d->result.getContact(0);
      d->contact->point_W = c.pos;
      // FCL's normal points from o1 to o2: into the world object when o1 is the robot.
      d->contact->normal_W = (c.o1 == d->robot ? 1.0 : -1.0) * c.normal.normalized();
    }
    return true;  // stops the traversal
  };
  for (std::size_t i = 0; i < impl_->shapes.size() && !data.contact; ++i) {
    auto& obj = *impl_->shapes[i];
    const Pose T = T_W_B * impl_->T_B_S[i];
    obj.setTransform(T.linear(), T.translation());
    obj.computeAABB();
    data.robot = obj.collisionGeometry().get();
    world.collision_->manager.collide(&obj, &data, callback);
  }
  return data.contact;
}

bool RobotCollider::collides(const World& world, const Pose& T_W_B) { return first_contact(world, T_W_B, false).has_value(); }

std::optional<RobotCollider::Contact> RobotCollider::contact(const World& world, const Pose& T_W_B) {
  return first_contact(world, T_W_B, true);
}

}  // namespace apnav
