#include "apnav/ray_scene.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <mutex>

#include "apnav/error.hpp"
#include "apnav/world.hpp"

namespace apnav {
namespace {

RTCDevice device() {
  // One device for the process; "threads=1" keeps Embree's builder on the calling thread so apnav's
  // own pool is the only source of parallelism.
  static RTCDevice d = [] {
    RTCDevice dev = rtcNewDevice("threads=1,set_affinity=0");
    if (dev == nullptr) throw Error("Embree: cannot create a device");
    return dev;
  }();
  return d;
}

std::mutex& mesh_mutex() {
  static std::mutex m;
  return m;
}

// Copies triangles into a new Embree geometry attached to `scene`.
void attach_triangles(RTCScene scene, const std::vector<Eigen::Vector3f>& v, const std::vector<Eigen::Vector3i>& t) {
  if (t.empty()) return;
  RTCGeometry g = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = v[i][k];
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), t.size()));
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(t[i][k]);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
}

// Per-mesh child scene for instancing, built on first use and kept with the mesh.
RTCScene mesh_scene(const TriangleMesh& mesh) {
  std::lock_guard lock(mesh_mutex());
  if (!mesh.ray_scene) {
    RTCScene s = rtcNewScene(device());
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    attach_triangles(s, mesh.vertices, mesh.triangles);
    rtcCommitScene(s);
    mesh.ray_scene = std::shared_ptr<void>(s, [](void* p) { rtcReleaseScene(static_cast<RTCScene>(p)); });
  }
  return static_cast<RTCScene>(mesh.ray_scene.get());
}

}  // namespace

void* RayScene::native_device() { return device(); }

RayScene::RayScene() = default;
RayScene::~RayScene() {
  if (scene_ != nullptr) rtcReleaseScene(static_cast<RTCScene>(scene_));
}
RayScene::RayScene(RayScene&& o) noexcept : scene_(o.scene_) { o.scene_ = nullptr; }
RayScene& RayScene::operator=(RayScene&& o) noexcept {
  if (this != &o) {
    if (scene_ != nullptr) rtcReleaseScene(static_cast<RTCScene>(scene_));
    scene_ = o.scene_;
    o.scene_ = nullptr;
  }
  return *this;
}

void triangulate_primitive(const WorldObject& o, TriangleMesh& out) {
  switch (o.shape) {
    case WorldObject::Shape::kBox: append_box(out, o.size, o.T_W_O); break;
    case WorldObject::Shape::kSphere: {
      // Latitude-longitude sphere, 16 x 32 facets (chord error < 0.5 % of the radius).
      const int nlat = 16, nlon = 32;
      const double r = o.size.x();
      const int base = static_cast<int>(out.vertices.size());
      for (int i = 0; i <= nlat; ++i) {
        const double th = kPi * i / nlat;
        for (int j = 0; j < nlon; ++j) {
          const double ph = 2 * kPi * j / nlon;
          const Vec3 p(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
          out.vertices.push_back((o.T_W_O * p).cast<float>());
        }
      }
      for (int i = 0; i < nlat; ++i)
        for (int j = 0; j < nlon; ++j) {
          const int a = base + i * nlon + j, b = base + i * nlon + (j + 1) % nlon;
          const int c = a + nlon, d = b + nlon;
          out.triangles.emplace_back(a, c, b);
          out.triangles.emplace_back(b, c, d);
        }
      break;
    }
    case WorldObject::Shape::kCylinder: {
      const int n = 32;
      const double r = o.size.x(), h = 0.5 * o.size.y();
      const int base = static_cast<int>(out.vertices.size());
      for (int j = 0; j < n; ++j) {
        const double ph = 2 * kPi * j / n;
        for (double z : {-h, h}) out.vertices.push_back((o.T_W_O * Vec3(r * std::cos(ph), r * std::sin(ph), z)).cast<float>());
      }
      out.vertices.push_back((o.T_W_O * Vec3(0, 0, -h)).cast<float>());
      out.vertices.push_back((o.T_W_O * Vec3(0, 0, h)).cast<float>());
      const int cb = base + 2 * n, ct = cb + 1;
      for (int j = 0; j < n; ++j) {
        const int a = base + 2 * j, b = base + 2 * ((j + 1) % n);
        out.triangles.emplace_back(a, b, a + 1);
        out.triangles.emplace_back(b, b + 1, a + 1);
        out.triangles.emplace_back(cb, b, a);
        out.triangles.emplace_back(ct, a + 1, b + 1);
      }
      break;
    }
    case WorldObject::Shape::kMesh: break;
  }
}

void RayScene::build(const std::vector<WorldObject>& objects) {
  if (scene_ != nullptr) rtcReleaseScene(static_cast<RTCScene>(scene_));
  TriangleMesh prims;
  for (const auto& o : objects)
    if (o.shape != WorldObject::Shape::kMesh) triangulate_primitive(o, prims);
  RTCScene scene = rtcNewScene(device());
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
  attach_triangles(scene, prims.vertices, prims.triangles);
  for (const auto& o : objects) {
    if (o.shape != WorldObject::Shape::kMesh) continue;
    RTCGeometry inst = rtcNewGeometry(device(), RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(inst, mesh_scene(*o.mesh));
    Eigen::Matrix4f M = o.T_W_O.matrix().cast<float>();
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, M.data());
    rtcCommitGeometry(inst);
    rtcAttachGeometry(scene, inst);
    rtcReleaseGeometry(inst);
  }
  rtcCommitScene(scene);
  scene_ = scene;
}

namespace {
// Fills an Embree packet of K lanes from lanes [first, first + K) of `r` and traces it.
template <int K, class RayHitK, class Trace>
void trace_lanes(const RayPacket16& r, int first, RTCScene scene, float* t, Trace&& trace) {
  alignas(64) RayHitK rh;
  for (int k = 0; k < K; ++k) {
    const int i = first + k;
    rh.ray.org_x[k] = r.ox[i];
    rh.ray.org_y[k] = r.oy[i];
    rh.ray.org_z[k] = r.oz[i];
    rh.ray.dir_x[k] = r.dx[i];
    rh.ray.dir_y[k] = r.dy[i];
    rh.ray.dir_z[k] = r.dz[i];
    rh.ray.tnear[k] = 0.0f;
    rh.ray.tfar[k] = r.tfar[i];
    rh.ray.time[k] = 0.0f;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  trace(r.valid + first, scene, &ctx, &rh);
  constexpr float inf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < K; ++k) {
    const int i = first + k;
    t[i] = (r.valid[i] != 0 && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) ? rh.ray.tfar[k] : inf;
  }
}
}  // namespace

bool RayScene::native_packets16() {
  static const bool native = rtcGetDeviceProperty(device(), RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
  return native;
}

void RayScene::intersect16(const RayPacket16& r, float* t, PacketWidth width) const {
  const auto scene = static_cast<RTCScene>(scene_);
  if (width == PacketWidth::k16 || (width == PacketWidth::kNative && native_packets16())) {
    trace_lanes<16, RTCRayHit16>(r, 0, scene, t, [](const int* v, RTCScene s, RTCIntersectContext* c, RTCRayHit16* h) {
      rtcIntersect16(v, s, c, h);
    });
    return;
  }
  // Without AVX-512 Embree runs 16-wide packets through its stream layer, which unpacks and
  // repacks them; its native 8-wide kernels take the two halves (rows 0-1 and 2-3 of a 4 x 4 tile)
  // directly, with the same per-ray arithmetic.
  for (int first : {0, 8})
    trace_lanes<8, RTCRayHit8>(r, first, scene, t, [](const int* v, RTCScene s, RTCIntersectContext* c, RTCRayHit8* h) {
      rtcIntersect8(v, s, c, h);
    });
}

float RayScene::intersect1(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tfar) const {
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(static_cast<RTCScene>(scene_), &ctx, &rh);
  return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : std::numeric_limits<float>::infinity();
}

}  // namespace apnav
