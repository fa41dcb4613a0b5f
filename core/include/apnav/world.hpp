// The world of one environment: static geometry (primitives and triangle meshes) shared by collision
// checking and, later, ray casting, plus the episode's start, goal and navigable bounds.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apnav/math.hpp"
#include "apnav/ray_scene.hpp"

namespace apnav {

/// Triangles in the mesh's own frame (metres, z up after import).
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string source;  ///< file it came from, for messages
  [[nodiscard]] Eigen::AlignedBox3d bounds() const;
  /// Collision BVH, built on first use and shared by every world holding this mesh.
  mutable std::shared_ptr<void> collision_bvh;
  /// Embree scene of this mesh (instanced by every world holding it), built on first use.
  mutable std::shared_ptr<void> ray_scene;
};

/// What an object is, for pictures and statistics (collision treats all alike).
enum class ObjectClass : std::uint8_t { kWall, kObstacle, kPanel, kStructure };

struct WorldObject {
  enum class Shape : std::uint8_t { kBox, kSphere, kCylinder, kMesh };
  Shape shape = Shape::kBox;
  Vec3 size = Vec3::Zero();  ///< box: full extents; sphere: (r, -, -); cylinder: (r, length, -)
  Pose T_W_O = Pose::Identity();
  ObjectClass cls = ObjectClass::kObstacle;
  std::shared_ptr<const TriangleMesh> mesh;  ///< for kMesh; shared between envs
  [[nodiscard]] Eigen::AlignedBox3d world_bounds() const;
};

/// Where an episode starts and ends.
struct EpisodeLayout {
  Vec3 start = Vec3::Zero();
  double start_yaw = 0.0;
  Vec3 goal = Vec3::Zero();
  Eigen::AlignedBox3d bounds{Vec3::Zero(), Vec3::Zero()};  ///< navigable interior (for maps, exploration)
};

class RobotModel;

/// Geometry + collision structures. Build with add(), then finalize() before collision queries.
class World {
 public:
  World();
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  void clear();
  void add(WorldObject object);
  [[nodiscard]] const std::vector<WorldObject>& objects() const { return objects_; }
  /// Builds the FCL collision objects and broadphase and the Embree ray-casting scene. Mesh BVHs
  /// and mesh ray scenes are built once per mesh and shared between every world holding it.
  void finalize();
  /// Ray casting of the same geometry (valid after finalize()).
  [[nodiscard]] const RayScene& ray_scene() const { return rays_; }

 private:
  friend class RobotCollider;
  struct Collision;
  std::vector<WorldObject> objects_;
  std::unique_ptr<Collision> collision_;
  RayScene rays_;
};

/// The robot's collision shapes as FCL objects, one instance per env (FCL objects carry the pose).
class RobotCollider {
 public:
  explicit RobotCollider(const RobotModel& robot);
  ~RobotCollider();
  RobotCollider(RobotCollider&&) noexcept;
  RobotCollider& operator=(RobotCollider&&) noexcept;

  /// True when any robot shape at pose T_W_B touches any world object.
  [[nodiscard]] bool collides(const World& world, const Pose& T_W_B);

  /// Where a robot at T_W_B touches the world (world frame): a point of the contact and the unit
  /// normal from the robot into the touched object; none when nothing touches. Dearer than
  /// collides() (FCL computes the contact), so asked once, after a collision.
  struct Contact {
    Vec3 point_W = Vec3::Zero();
    Vec3 normal_W = Vec3::UnitX();
  };
  [[nodiscard]] std::optional<Contact> contact(const World& world, const Pose& T_W_B);

 private:
  std::optional<Contact> first_contact(const World& world, const Pose& T_W_B, bool locate);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a mesh file with assimp (OBJ, STL, DAE, glTF/GLB, PLY...), triangulated, all nodes'
/// transforms applied, converted to z-up metres. `up_axis` is "z", "y" or "auto" (glTF and DAE are
/// y-up after import, everything else taken as z-up). Throws ModelError naming the file when it is
/// missing, unreadable, corrupt or holds no triangles. assimp runs in a child process that may take
/// `import_seconds` (limits::kMeshImportSeconds, 8 s, by default; the fuzz harness gives it less).
std::shared_ptr<const TriangleMesh> load_mesh(const std::filesystem::path& file, double scale = 1.0,
                                              const std::string& up_axis = "auto", double import_seconds = 0.0);

/// Writes meshes with assimp (format from the extension: .obj, .stl, .ply, .glb ...).
void export_mesh(const TriangleMesh& mesh, const std::filesystem::path& file);

/// Triangulates a box of full extents `size` at `T`, appending to `mesh`.
void append_box(TriangleMesh& mesh, const Vec3& size, const Pose& T);

}  // namespace apnav
