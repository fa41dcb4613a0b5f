// Ray casting of a world's geometry with Embree 3. Primitives are triangulated into one geometry per
// scene; meshes are Embree instances of a per-mesh scene built once and shared by every world that
// holds the mesh. Embree runs on the caller's thread only (its own thread pool is disabled).
// Axis-aligned wall boxes (ObjectClass::kWall) stay out of the BVH and are tested analytically
// first: they bound the scene, so nearly every ray would otherwise descend to their large faces,
// which cost Embree as much as all the obstacles together (docs/PERFORMANCE.md).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "apnav/math.hpp"

namespace apnav {

struct WorldObject;
struct TriangleMesh;

/// 16 rays in SoA layout, as Embree's packet API takes them. `valid[i]` is -1 for an active lane.
struct alignas(64) RayPacket16 {
  float ox[16], oy[16], oz[16];
  float dx[16], dy[16], dz[16];
  float tfar[16];
  int valid[16];
  /// One lane: origin, direction, range, and whether it is traced.
  void set(int lane, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float range, bool active = true) {
    ox[lane] = origin.x();
    oy[lane] = origin.y();
    oz[lane] = origin.z();
    dx[lane] = dir.x();
    dy[lane] = dir.y();
    dz[lane] = dir.z();
    tfar[lane] = range;
    valid[lane] = active ? -1 : 0;
  }
};

/// How intersect16 hands a packet to Embree: as Embree runs fastest on this CPU (kNative), or
/// forced to one 16-wide or two 8-wide packets (the same distances; for tests and benchmarks).
enum class PacketWidth { kNative, k8, k16 };

class RayScene {
 public:
  RayScene();
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;

  /// Where the axis-aligned walls go: tested analytically (the default), or triangulated into the
  /// BVH like everything else (what apnav did before; a baseline for benchmarks).
  enum class Walls { kAnalytic, kInBvh };
  void build(const std::vector<WorldObject>& objects, Walls walls = Walls::kAnalytic);
  [[nodiscard]] bool empty() const { return scene_ == nullptr; }

  /// Distance along each ray to the first hit (directions need not be unit: t is in units of the
  /// direction's length); +inf for no hit within tfar or an inactive lane.
  void intersect16(const RayPacket16& rays, float* t, PacketWidth width = PacketWidth::kNative) const;
  /// Whether Embree traces 16-wide packets natively on this CPU (AVX-512); intersect16 otherwise
  /// traces them as two 8-wide packets (Embree's stream layer would repack them: 15-25 % slower
  /// depth frames on an AVX2 CPU, docs/PERFORMANCE.md).
  static bool native_packets16();
  /// One ray; +inf for no hit.
  [[nodiscard]] float intersect1(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tfar) const;

  /// The RTCScene of everything but the analytic walls, for benchmarks that call Embree directly.
  [[nodiscard]] void* native_handle() const { return scene_; }
  /// The process-wide RTCDevice.
  static void* native_device();
  /// How many wall boxes are tested analytically instead of in the BVH.
  [[nodiscard]] int analytic_walls() const { return static_cast<int>(walls_.size() / 6); }

 private:
  void* scene_ = nullptr;
  std::vector<float> walls_;  ///< per analytic wall: min x, y, z, max x, y, z (world frame)
};

/// Appends the triangles of a primitive world object (box, sphere, cylinder) in world coordinates.
void triangulate_primitive(const WorldObject& object, TriangleMesh& out);

}  // namespace apnav
