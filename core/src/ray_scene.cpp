#include "apnav/ray_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// Walls tested analytically: axis-aligned boxes, which is what the worlds' walls are.
bool analytic_wall(const WorldObject& o) {
  return o.cls == ObjectClass::kWall && o.shape == WorldObject::Shape::kBox && o.T_W_O.linear().isIdentity(0.0);
}

// The distance to the first wall along one ray (+inf for none within tfar), as the walls' triangles
// would give it: the faces of an origin's own box are hit from inside.
float first_wall(const std::vector<float>& walls, const float o[3], const float d[3], float tfar) {
  float best = std::numeric_limits<float>::infinity();
  const float inv[3] = {1.0f / d[0], 1.0f / d[1], 1.0f / d[2]};
  for (std::size_t b = 0; b < walls.size(); b += 6) {
    float t0 = -std::numeric_limits<float>::infinity(), t1 = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
      const float ta = (walls[b + a] - o[a]) * inv[a], tb = (walls[b + 3 + a] - o[a]) * inv[a];
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    if (t0 <= t1 && t1 >= 0.0f) best = std::min(best, t0 >= 0.0f ? t0 : t1);
  }
  return best <= tfar ? best : std::numeric_limits<float>::infinity();
}

// The same for the 16 lanes of a packet (inactive lanes too; the caller ignores them).
void first_walls16(const std::vector<float>& walls, const RayPacket16& r, float* t) {
#if defined(__SSE2__)
  const __m128 inf = _mm_set1_ps(std::numeric_limits<float>::infinity()), zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
  for (int q = 0; q < 16; q += 4) {
    const __m128 o[3] = {_mm_loadu_ps(r.ox + q), _mm_loadu_ps(r.oy + q), _mm_loadu_ps(r.oz + q)};
    const __m128 inv[3] = {_mm_div_ps(one, _mm_loadu_ps(r.dx + q)), _mm_div_ps(one, _mm_loadu_ps(r.dy + q)),
                           _mm_div_ps(one, _mm_loadu_ps(r.dz + q))};
    __m128 best = inf;
    for (std::size_t b = 0; b < walls.size(); b += 6) {
      __m128 t0 = _mm_sub_ps(zero, inf), t1 = inf;
      for (int a = 0; a < 3; ++a) {
        const __m128 ta = _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(walls[b + a]), o[a]), inv[a]);
        const __m128 tb = _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(walls[b + 3 + a]), o[a]), inv[a]);
        t0 = _mm_max_ps(t0, _mm_min_ps(ta, tb));
        t1 = _mm_min_ps(t1, _mm_max_ps(ta, tb));
      }
      const __m128 hit = _mm_and_ps(_mm_cmple_ps(t0, t1), _mm_cmpge_ps(t1, zero));
      const __m128 entry = _mm_cmpge_ps(t0, zero);
      const __m128 tw = _mm_or_ps(_mm_and_ps(entry, t0), _mm_andnot_ps(entry, t1));
      best = _mm_min_ps(best, _mm_or_ps(_mm_and_ps(hit, tw), _mm_andnot_ps(hit, inf)));
    }
    const __m128 tfar = _mm_loadu_ps(r.tfar + q);
    const __m128 within = _mm_cmple_ps(best, tfar);
    _mm_storeu_ps(t + q, _mm_or_ps(_mm_and_ps(within, best), _mm_andnot_ps(within, inf)));
  }
#else
  for (int i = 0; i < 16; ++i) {
    const float o[3] = {r.ox[i], r.oy[i], r.oz[i]}, d[3] = {r.dx[i], r.dy[i], r.dz[i]};
    t[i] = first_wall(walls, o, d, r.tfar[i]);
  }
#endif
}

}  // namespace

void* RayScene::native_device() { return device(); }

RayScene::RayScene() = default;
RayScene::~RayScene() {
  if (scene_ != nullptr) rtcReleaseScene(static_cast<RTCScene>(scene_));
}
RayScene::RayScene(RayScene&& o) noexcept : scene_(o.scene_), walls_(std::move(o.walls_)) { o.scene_ = nullptr; }
RayScene& RayScene::operator=(RayScene&& o) noexcept {
  if (this != &o) {
    if (scene_ != nullptr) rtcReleaseScene(static_cast<RTCScene>(scene_));
    scene_ = o.scene_;
    walls_ = std::move(o.walls_);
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

void RayScene::build(const std::vector<WorldObject>& objects, Walls walls) {
  if (scene_ != nullptr) rtcReleaseScene(static_cast<RTCScene>(scene_));
  TriangleMesh prims;
  walls_.clear();
  for (const auto& o : objects) {
    if (o.shape == WorldObject::Shape::kMesh) continue;
    if (walls == Walls::kInBvh || !analytic_wall(o)) {
      triangulate_primitive(o, prims);
      continue;
    }
    // The box's planes exactly where its triangles' float vertices would put them.
    TriangleMesh box;
    triangulate_primitive(o, box);
    Eigen::Vector3f lo = box.vertices[0], hi = box.vertices[0];
    for (const auto& v : box.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    walls_.insert(walls_.end(), {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()});
  }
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
void trace_lanes(const RayPacket16& r, const float* tfar, int first, RTCScene scene, float* t, Trace&& trace) {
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
    rh.ray.tfar[k] = tfar[i];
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
  // t holds the walls' distances on entry: a lane whose BVH hit is nearer takes that instead.
  constexpr float inf = std::numeric_limits<float>::infinity();
  for (int k = 0; k < K; ++k) {
    const int i = first + k;
    t[i] = r.valid[i] == 0 ? inf : rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar[k] : t[i];
  }
}
}  // namespace

bool RayScene::native_packets16() {
  static const bool native = rtcGetDeviceProperty(device(), RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
  return native;
}

void RayScene::intersect16(const RayPacket16& r, float* t, PacketWidth width) const {
  const auto scene = static_cast<RTCScene>(scene_);
  // The walls first; the BVH then searches only nearer than them.
  alignas(16) float tfar[16];
  if (walls_.empty()) {
    std::copy(r.tfar, r.tfar + 16, tfar);
    std::fill(t, t + 16, std::numeric_limits<float>::infinity());
  } else {
    first_walls16(walls_, r, t);
    for (int i = 0; i < 16; ++i) tfar[i] = std::min(r.tfar[i], t[i]);
  }
  if (width == PacketWidth::k16 || (width == PacketWidth::kNative && native_packets16())) {
    trace_lanes<16, RTCRayHit16>(r, tfar, 0, scene, t, [](const int* v, RTCScene s, RTCIntersectContext* c, RTCRayHit16* h) {
      rtcIntersect16(v, s, c, h);
    });
    return;
  }
  // Without AVX-512 Embree runs 16-wide packets through its stream layer, which unpacks and
  // repacks them; its native 8-wide kernels take the two halves (rows 0-1 and 2-3 of a 4 x 4 tile)
  // directly, with the same per-ray arithmetic.
  for (int first : {0, 8})
    trace_lanes<8, RTCRayHit8>(r, tfar, first, scene, t, [](const int* v, RTCScene s, RTCIntersectContext* c, RTCRayHit8* h) {
      rtcIntersect8(v, s, c, h);
    });
}

float RayScene::intersect1(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tfar) const {
  const float wall = walls_.empty() ? std::numeric_limits<float>::infinity() : first_wall(walls_, o.data(), d.data(), tfar);
  tfar = std::min(tfar, wall);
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
  return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? rh.ray.tfar : wall;
}

}  // namespace apnav
