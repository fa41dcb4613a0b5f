#include "apnav/mapping/voxel_map.hpp"

#include <fmt/format.h>

#include "apnav/memory.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

namespace apnav {
namespace {

// The marks of a frame's voxels (FrameStamps, 2 bits): 0 unvisited, 1 freed, 2 occupied (a hit
// ended there) and, with RaySubset::kOnePerEndpointVoxel, a ray without a return ended there.
constexpr std::uint32_t kEndedHere = 3;

// Amanatides & Woo: cells of the segment a -> b (coordinates in cell units) from a's cell up to,
// not including, b's cell. visit(x, y, z) returns false to stop. Plain ints and floats in the loop:
// this is the hottest code of the simulator.
template <class Visit>
inline void walk(const Eigen::Vector3f& a, const Eigen::Vector3f& b, Visit&& visit) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  auto axis = [](float a0, float b0, int& c, int& step, float& t_max, float& t_delta) {
    c = static_cast<int>(std::floor(a0));
    const float d = b0 - a0;
    if (d > 0) {
      step = 1;
      t_delta = 1.0f / d;
      t_max = (static_cast<float>(c) + 1.0f - a0) * t_delta;
    } else if (d < 0) {
      step = -1;
      t_delta = -1.0f / d;
      t_max = (a0 - static_cast<float>(c)) * t_delta;
    } else {
      step = 0;
      t_delta = inf;
      t_max = inf;
    }
    return std::abs(static_cast<int>(std::floor(b0)) - c);
  };
  // Scalars, not arrays indexed by the stepping axis: they stay in registers.
  int x, y, z, sx, sy, sz;
  float tx, ty, tz, dx, dy, dz;
  int n = axis(a.x(), b.x(), x, sx, tx, dx) + axis(a.y(), b.y(), y, sy, ty, dy) + axis(a.z(), b.z(), z, sz, tz, dz);
  for (; n > 0; --n) {
    if (!visit(x, y, z, n)) return;
    if (tx < ty) {
      if (tx < tz) {
        x += sx;
        tx += dx;
      } else {
        z += sz;
        tz += dz;
      }
    } else if (ty < tz) {
      y += sy;
      ty += dy;
    } else {
      z += sz;
      tz += dz;
    }
  }
}

Eigen::Vector3i floor_cell(const Eigen::Vector3f& g) {
  return {static_cast<int>(std::floor(g.x())), static_cast<int>(std::floor(g.y())), static_cast<int>(std::floor(g.z()))};
}

// The free-space cells of every ray of `rays` (coordinates scaled by inv_res relative to `offset`),
// exact (origin -> endpoint) or coherent (endpoint -> origin, stopping at a cell marked free this
// frame). `on_free(cell)` is called for cells not yet marked this frame and must mark them.
// `subset`, when given, lists the rays to walk (mark_endpoints); else all are.
template <class Marks, class OnFree>
void free_space_with(const RayBundle& rays, const Eigen::Vector3f& offset, float inv_res, int merge_run,
                     const std::vector<std::uint32_t>* subset, const Marks& marks, OnFree&& on_free) {
  const bool coherent = merge_run > 0;
  const Eigen::Vector3f o = (rays.origin - offset) * inv_res;
  const std::size_t count = subset != nullptr ? subset->size() : rays.endpoints.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = subset != nullptr ? (*subset)[k] : k;
    const Eigen::Vector3f e = (rays.endpoints[i] - offset) * inv_res;
    if (!coherent) {
      walk(o, e, [&](int x, int y, int z, int) {
        const std::size_t s = marks.slot(x, y, z);
        if (const std::uint32_t m = marks.get(s); m == 0 || m == kEndedHere) {
          marks.set(s, 1);
          on_free(x, y, z);
        }
        return true;
      });
      continue;
    }
    // Backwards: the cells of e -> o, without e's own cell, then o's cell. Stop after a run of
    // merge_run cells other rays of this frame already freed: the paths have merged.
    bool stopped = false;
    bool first = true;
    int run = 0;
    walk(e, o, [&](int x, int y, int z, int /*remaining*/) {
      if (first) {  // the endpoint's cell: not free space
        first = false;
        return true;
      }
      const std::size_t s = marks.slot(x, y, z);
      const std::uint32_t m = marks.get(s);
      if (m == 1) {
        if (++run >= merge_run) {
          stopped = true;
          return false;
        }
        return true;
      }
      run = 0;
      if (m != 2) {  // unvisited (0, or kEndedHere): free
        marks.set(s, 1);
        on_free(x, y, z);
      }
      return true;
    });
    if (!stopped) {
      const Eigen::Vector3i oc = floor_cell(o);
      if (oc != floor_cell(e)) {
        const std::size_t s = marks.slot(oc.x(), oc.y(), oc.z());
        if (const std::uint32_t m = marks.get(s); m == 0 || m == kEndedHere) {
          marks.set(s, 1);
          on_free(oc.x(), oc.y(), oc.z());
        }
      }
    }
  }
}


// The default 64^3 ring with its size as constants: the hottest loop shifts by immediates
// (bench_perception, merge_run 8: 468 frames/s against 445 with the ring size in registers).
struct DefaultRing {
  FrameStamps::View v;
  [[nodiscard]] std::size_t slot(int x, int y, int z) const { return FrameStamps::slot(x, y, z, 6, 63); }
  [[nodiscard]] std::uint32_t get(std::size_t s) const { return v.get(s); }
  void set(std::size_t s, std::uint32_t mark) const { v.set(s, mark); }
};

template <class OnFree>
void free_space(const RayBundle& rays, const Eigen::Vector3f& offset, float inv_res, int merge_run,
                const std::vector<std::uint32_t>* walk, FrameStamps& stamps, OnFree&& on_free) {
  const FrameStamps::View marks = stamps.view();  // locals in the loop (see FrameStamps::View)
  if (marks.log2 == 6)
    free_space_with(rays, offset, inv_res, merge_run, walk, DefaultRing{marks}, on_free);
  else
    free_space_with(rays, offset, inv_res, merge_run, walk, marks, on_free);
}

// The frame's endpoints, before any free space is walked (so that a voxel both hit and passed
// through in one frame counts as hit): each hit's voxel is marked 2 in `marks` and handed once to
// on_hit(cell), which returns false to leave it (outside the map: not marked, the ray still walked).
// With RaySubset::kOnePerEndpointVoxel `walk` lists the first ray of the frame ending in each voxel:
// the rays a frame sends into one voxel leave a common origin, so their paths lie within a voxel of
// each other all the way. A ray without a return marks its end kEndedHere (free space still frees
// it); a later hit there still makes the voxel occupied and is walked, so the occupied voxels are
// exactly all the rays'.
// Returns the rays to walk for free_space: nullptr (all of them) or `walk`.
template <class OnHit>
const std::vector<std::uint32_t>* mark_endpoints(const RayBundle& rays, const Eigen::Vector3f& offset, float inv_res,
                                                 const FrameStamps::View& marks, RaySubset subset,
                                                 std::vector<std::uint32_t>& walk, OnHit&& on_hit) {
  const bool one_per_voxel = subset == RaySubset::kOnePerEndpointVoxel;
  walk.clear();
  // Neighbouring pixels mostly end in the same voxel: the previous ray's voxel is checked first,
  // without a load from the ring (whose lookups miss the cache).
  Eigen::Vector3i last(std::numeric_limits<int>::min(), 0, 0);
  std::uint32_t last_mark = 0;
  for (std::size_t i = 0; i < rays.endpoints.size(); ++i) {
    const bool hit = rays.hit[i] != 0;
    if (!hit && !one_per_voxel) continue;
    const Eigen::Vector3i c = floor_cell((rays.endpoints[i] - offset) * inv_res);
    if (c == last && (last_mark == 2 || !hit)) continue;  // a ray that ended in this voxel covers it
    const std::size_t s = marks.slot(c.x(), c.y(), c.z());
    const std::uint32_t m = marks.get(s);
    if (hit) {
      if (m == 2) {  // an earlier hit ended here
        last = c;
        last_mark = 2;
        continue;
      }
      if (on_hit(c)) {
        marks.set(s, 2);
        last = c;
        last_mark = 2;
      }
    } else {
      last = c;
      last_mark = m == 0 ? kEndedHere : m;
      if (m != 0) continue;
      marks.set(s, kEndedHere);
    }
    if (one_per_voxel) walk.push_back(static_cast<std::uint32_t>(i));
  }
  return one_per_voxel ? &walk : nullptr;
}

// A frame's marks live only while one map integrates it, so one ring per thread (of each size)
// serves all the maps it steps, and stays in the cache from one env's frame to the next.
FrameStamps& frame_marks(int log2) {
  thread_local std::array<std::unique_ptr<FrameStamps>, 9> rings;  // log2: 6 to 8 (FrameStamps::log2_for)
  auto& ring = rings.at(static_cast<std::size_t>(log2));
  if (!ring) ring = std::make_unique<FrameStamps>(log2);
  ring->next_frame();
  return *ring;
}

// Cells of a column judged at a time (a column within the range ball has at most 2 * 127 + 2; a
// multiple of judge_column's 8 lanes).
constexpr int kColumnChunk = 256;

// What judge_column needs of a column (x, y) and the camera. Cell z's centre lies at dz(z) =
// (z_offset + (z + 0.5) res) - camera_z above the optical centre, its optical-frame position at
// base + dz(z) * axis: each cell's from its own z (no running sum), so a cell's verdict does not
// depend on the lane or chunk it falls in.
struct ColumnView {
  float base_x, base_y, base_z;  // the column's horizontal offset from the optical centre, optical frame
  float axis_x, axis_y, axis_z;  // the world's z axis in the optical frame
  float z_offset, camera_z, res;
  float fx, fy, cx, cy, width, height, widen_u, widen_v;
  const float* depth;
  int stride;  // pixels per image row
};

// Eight lanes of floats and of 32-bit masks (GCC's vector extensions: AVX registers in the AVX2
// clone, two SSE registers in the baseline one; the same IEEE operations, the same bits, in both).
using Floats8 = float __attribute__((vector_size(32)));
using Masks8 = std::int32_t __attribute__((vector_size(32)));

// in_front[k] = 1 where cell z_first + k is in view (the voxel reaching into the image, the centre
// in front of the camera) and in front of its pixel's planar depth, else 0, for k < n rounded up
// to 8 (in_front has room for them; cells past n are judged like the others and not read). An AVX2
// clone where the CPU has it, without FMA: the products and sums round as in the baseline build.
__attribute__((target_clones("avx2", "default"))) void judge_column(const ColumnView& view, int z_first, int n,
                                                                    std::uint8_t* __restrict in_front) {
  // Locals: a byte stored through in_front may alias any member, which would be reloaded after it.
  const ColumnView c = view;
  const float* __restrict const depth = c.depth;
  const Floats8 lane = {0, 1, 2, 3, 4, 5, 6, 7}, zero = {};
  const Floats8 one = zero + 1.0f, last_u = zero + (c.width - 1.0f), last_v = zero + (c.height - 1.0f);
  for (int k = 0; k < n; k += 8) {
    const Floats8 z = static_cast<float>(z_first + k) + lane;  // exact: cells are far below 2^24
    const Floats8 dz = (c.z_offset + (z + 0.5f) * c.res) - c.camera_z;
    const Floats8 px = c.base_x + dz * c.axis_x, py = c.base_y + dz * c.axis_y, pz = c.base_z + dz * c.axis_z;
    // The closed-form clip can be a rounding off at the edges: each cell's pixel is checked.
    const Floats8 iz = one / pz;
    const Floats8 u = c.fx * px * iz + c.cx, v = c.fy * py * iz + c.cy;
    const Floats8 mu = c.widen_u * iz, mv = c.widen_v * iz;
    const Masks8 in_view = (pz > zero) & (u >= -mu) & (u < c.width + mu) & (v >= -mv) & (v < c.height + mv);
    // Out of view the pixel read is the first one (u, v may be anything there, NaN included).
    const Floats8 u0 = u > zero ? u : zero, v0 = v > zero ? v : zero;
    const Floats8 uc = in_view ? (u0 < last_u ? u0 : last_u) : zero;
    const Floats8 vc = in_view ? (v0 < last_v ? v0 : last_v) : zero;
    const Masks8 pixel = __builtin_convertvector(vc, Masks8) * c.stride + __builtin_convertvector(uc, Masks8);
    Floats8 d;
    for (int l = 0; l < 8; ++l) d[l] = depth[pixel[l]];
    const Masks8 flag = in_view & (pz < d);
    for (int l = 0; l < 8; ++l) in_front[k + l] = static_cast<std::uint8_t>(flag[l] & 1);
  }
}

// A projected frame's misses on a run of consecutive ring slots of the local map: a cell in front
// of the surface and not hit this frame (its mark is not hit_mark) takes a miss. Plain arrays
// without branches.
void miss_run(float* __restrict log_odds, std::uint8_t* __restrict state, const std::uint8_t* __restrict marks,
              const std::uint8_t* __restrict in_front, int n, std::uint8_t hit_mark) {
  for (int j = 0; j < n; ++j) {
    const bool miss = (in_front[j] != 0) & (marks[j] != hit_mark);
    const float before = log_odds[j];
    const float l = miss ? std::max(before + RollingVoxelMap::kMiss, RollingVoxelMap::kMin) : before;  // a miss only lowers
    log_odds[j] = l;
    const std::uint8_t now = l > 0.0f ? LocalGrid::kOccupied : LocalGrid::kFree;
    state[j] = miss ? now : state[j];
  }
}

// Bits k of `word` = in_front[k] (0 or 1) for k < n <= 64; in_front holds whole groups of 8.
std::uint64_t flag_bits(const std::uint8_t* in_front, int n) {
  static_assert(std::endian::native == std::endian::little, "eight flags are read as one little-endian word");
  std::uint64_t word = 0;
  for (int b = 0; b < n; b += 8) {
    std::uint64_t eight;
    std::memcpy(&eight, in_front + b, sizeof eight);
    // Byte i's 0 or 1 lands on bit 56 + i and no two products overlap: the top byte is the 8 flags.
    word |= ((eight * 0x0102040810204080ull) >> 56) << b;
  }
  return n < 64 ? word & ((std::uint64_t{1} << n) - 1) : word;
}

// Projective free space: for every column (x, y) of cells of [lo, hi) (cells of `res` from
// `offset`) that reaches into the view of the camera at T_W_C, calls visit(x, y, z0, n, in_front)
// with in_front[k] = 1 where cell (x, y, z0 + k) is in view (its centre within max_range of the optical
// centre, the voxel reaching into the image) and lies in front of the planar depth its pixel
// measured (no return: free to max_range; an invalid pixel frees nothing), else 0. Each column along
// z is clipped to the view's four side planes and the range ball in closed form, so only the
// frustum's cells are looked at, z fastest (the maps' slot order), with no ray walked.
// prefetch(x, y, z0, z1) is told each column's cells one column ahead.
// A column is judged first and updated after, both without branches: the judging runs in vector
// lanes (judge_column), a map's update never waits on the projection of the next cell, and the
// cells in and out of the surface's shadow (the flag flips where a column passes behind it) cost no
// mispredicted branch (perf put the per-cell loop's branch on the flag among its costliest
// instructions).
template <class Visit, class Prefetch>
void project_free_space(const DepthFrame& f, const Pose& T_W_C, float max_range, const Eigen::Vector3f& offset,
                        float res, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, Visit&& visit,
                        Prefetch&& prefetch) {
  if (f.width <= 0 || f.height <= 0 || !(f.fx > 0) || !(f.fy > 0) || !(max_range > 0)) return;
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Eigen::Vector3f o = T_W_C.translation().cast<float>();
  const float W = static_cast<float>(f.width), H = static_cast<float>(f.height);
  // The image's sides as planes through the optical centre: n . (p - o) >= 0 inside (u >= 0, u <= W, ...).
  const std::array<Eigen::Vector3f, 4> side = {R * Eigen::Vector3f(f.fx, 0, f.cx), R * Eigen::Vector3f(-f.fx, 0, W - f.cx),
                                              R * Eigen::Vector3f(0, f.fy, f.cy), R * Eigen::Vector3f(0, -f.fy, H - f.cy)};
  // A voxel is in view when it reaches into the image, not only its centre: the image's edges move
  // out by half a voxel's diagonal (sqrt(3) / 2 of a voxel) and such a voxel reads the nearest edge
  // pixel. With the centre alone, a frame's free space missed the voxels the edge rays cross (the
  // rays' map knew 15 % more voxels of a frame; with the margin the two agree on 97.8 %: test
  // Mapping.ProjectedFreeSpaceIsTheViewInFrontOfTheSurface).
  const float half_diagonal = 0.5f * std::sqrt(3.0f) * res;
  const std::array<float, 4> widen = {half_diagonal * f.fx, half_diagonal * f.fx, half_diagonal * f.fy, half_diagonal * f.fy};
  // The pyramid to depth max_range holds the view within the range ball.
  Eigen::AlignedBox3f box(o);
  for (const float u : {0.0f, W})
    for (const float v : {0.0f, H}) box.extend(o + R * Eigen::Vector3f((u - f.cx) / f.fx, (v - f.cy) / f.fy, 1.0f) * max_range);
  const float inv = 1.0f / res;
  Eigen::Vector3i c0, c1;  // inclusive
  for (int k = 0; k < 3; ++k) {
    c0[k] = std::max(lo[k], static_cast<int>(std::floor((box.min()[k] - offset[k]) * inv)));
    c1[k] = std::min(hi[k] - 1, static_cast<int>(std::floor((box.max()[k] - offset[k]) * inv)));
  }
  const Eigen::Matrix3f Rt = R.transpose();
  const float r2 = max_range * max_range;
  ColumnView view{};
  view.axis_x = Rt(0, 2);
  view.axis_y = Rt(1, 2);
  view.axis_z = Rt(2, 2);
  view.z_offset = offset.z();
  view.camera_z = o.z();
  view.res = res;
  view.fx = f.fx;
  view.fy = f.fy;
  view.cx = f.cx;
  view.cy = f.cy;
  view.width = W;
  view.height = H;
  view.widen_u = widen[0];
  view.widen_v = widen[2];
  view.depth = f.metres.data();
  view.stride = f.width;
  std::array<std::uint8_t, kColumnChunk> in_front;
  // The cells [z0, z1] of column (x, y) inside the view: false if none.
  auto column = [&](float dx, int y, int& z0, int& z1) {
    const float dy = offset.y() + (static_cast<float>(y) + 0.5f) * res - o.y();
    const float rem = r2 - dx * dx - dy * dy;
    if (rem < 0) return false;
    float dz_lo = -std::sqrt(rem), dz_hi = -dz_lo;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3f& n = side[static_cast<std::size_t>(k)];
      const float b = -(n.x() * dx + n.y() * dy) - widen[static_cast<std::size_t>(k)];  // n.z dz >= b
      if (n.z() > 0) dz_lo = std::max(dz_lo, b / n.z());
      else if (n.z() < 0) dz_hi = std::min(dz_hi, b / n.z());
      else if (b > 0) return false;
    }
    if (dz_lo > dz_hi) return false;
    // The cells whose centres offset.z + (z + 0.5) res - o.z lie in [dz_lo, dz_hi].
    z0 = std::max(c0.z(), static_cast<int>(std::ceil((o.z() + dz_lo - offset.z()) * inv - 0.5f)));
    z1 = std::min(c1.z(), static_cast<int>(std::floor((o.z() + dz_hi - offset.z()) * inv - 0.5f)));
    return z0 <= z1;
  };
  for (int x = c0.x(); x <= c1.x(); ++x) {
    const float dx = offset.x() + (static_cast<float>(x) + 0.5f) * res - o.x();
    int z0 = 0, z1 = -1;
    bool inside = column(dx, c0.y(), z0, z1);
    for (int y = c0.y(); y <= c1.y(); ++y) {
      // The next column's range first, so that its cells are fetched while this one's are visited:
      // in training each env's map has left the cache by its next frame.
      int next_z0 = 0, next_z1 = -1;
      const bool next_inside = y < c1.y() && column(dx, y + 1, next_z0, next_z1);
      if (next_inside) prefetch(x, y + 1, next_z0, next_z1);
      if (inside) {
        const float dy = offset.y() + (static_cast<float>(y) + 0.5f) * res - o.y();
        view.base_x = Rt(0, 0) * dx + Rt(0, 1) * dy;
        view.base_y = Rt(1, 0) * dx + Rt(1, 1) * dy;
        view.base_z = Rt(2, 0) * dx + Rt(2, 1) * dy;
        for (int first = z0; first <= z1; first += kColumnChunk) {
          const int n = std::min(kColumnChunk, z1 - first + 1);
          judge_column(view, first, n, in_front.data());
          visit(x, y, first, n, in_front.data());
        }
      }
      inside = next_inside;
      z0 = next_z0;
      z1 = next_z1;
    }
  }
}
}  // namespace

void PixelRays::update(const DepthFrame& f) {
  const std::array<float, 6> k{static_cast<float>(f.width), static_cast<float>(f.height), f.fx, f.fy, f.cx, f.cy};
  if (k == key && dirs.size() == f.metres.size()) return;
  key = k;
  dirs.clear();
  norms.clear();
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const Eigen::Vector3f d((static_cast<float>(u) + 0.5f - f.cx) / f.fx, (static_cast<float>(v) + 0.5f - f.cy) / f.fy,
                              1.0f);
      norms.push_back(d.norm());
      dirs.push_back(d.normalized());
    }
}

void rays_from_depth(const DepthFrame& f, const Pose& T_W_C, float max_range, RayBundle& out, int stride, bool hits_only) {
  out.clear();
  out.endpoints.reserve(f.metres.size());
  out.hit.reserve(f.metres.size());
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  out.origin = T_W_C.translation().cast<float>();
  out.pixels.for_each_range(f, stride, [&](std::size_t i, float range) {
    const bool hit = range <= max_range;
    if (hits_only && !hit) return;
    out.endpoints.push_back(out.origin + (R * out.pixels.dirs[i]) * (hit ? range : max_range));
    out.hit.push_back(hit ? 1 : 0);
  });
}

std::string RayIntegrationSettings::validate() const {
  if (projected() && one_ray_per_endpoint_voxel)
    return "one_ray_per_endpoint_voxel chooses the rays free space is walked along; free_space: projection walks none "
           "(set one of the two)";
  if (max_range / resolution > kMaxRayCells)
    return "max_range / resolution must be at most " + std::to_string(kMaxRayCells) + " cells (" +
           std::to_string(kMaxRayCells * resolution) + " m at this resolution)";
  return {};
}

// ---------------------------------------------------------------- RollingVoxelMap
RollingVoxelMap::RollingVoxelMap(double resolution, int log2_side)
    : res_(resolution), log2_(log2_side), side_(1 << log2_side), mask_((1 << log2_side) - 1) {
  const std::size_t n = std::size_t{1} << (3 * log2_side);
  state_.assign(n, LocalGrid::kUnknown);
  log_odds_.assign(n, 0.0f);
  lo_ = Eigen::Vector3i::Constant(-side_ / 2);
}

void RollingVoxelMap::reset() {
  std::fill(state_.begin(), state_.end(), LocalGrid::kUnknown);
  std::fill(log_odds_.begin(), log_odds_.end(), 0.0f);
}

Eigen::Vector3i RollingVoxelMap::cell_of(const Vec3& p) const {
  return {static_cast<int>(std::floor(p.x() / res_)), static_cast<int>(std::floor(p.y() / res_)),
          static_cast<int>(std::floor(p.z() / res_))};
}

bool RollingVoxelMap::in_region(const Eigen::Vector3i& c) const {
  const Eigen::Vector3i r = c - lo_;
  return r.x() >= 0 && r.y() >= 0 && r.z() >= 0 && r.x() < side_ && r.y() < side_ && r.z() < side_;
}

std::uint8_t RollingVoxelMap::state(const Eigen::Vector3i& c) const {
  return in_region(c) ? state_[slot(c)] : std::uint8_t{LocalGrid::kUnknown};
}

float RollingVoxelMap::log_odds(const Eigen::Vector3i& c) const { return in_region(c) ? log_odds_[slot(c)] : 0.0f; }

void RollingVoxelMap::clear_slab(int axis, int g) {
  // Slots are x-major (x, y, z): an x slab is one block, a y slab `side` runs, a z slab single cells.
  const std::size_t n = static_cast<std::size_t>(side_);
  const std::size_t i = static_cast<std::size_t>(g & mask_);
  auto clear = [&](std::size_t first, std::size_t count) {
    std::fill_n(state_.begin() + static_cast<std::ptrdiff_t>(first), count, LocalGrid::kUnknown);
    std::fill_n(log_odds_.begin() + static_cast<std::ptrdiff_t>(first), count, 0.0f);
  };
  if (axis == 0) {
    clear(i * n * n, n * n);
  } else if (axis == 1) {
    for (std::size_t x = 0; x < n; ++x) clear((x * n + i) * n, n);
  } else {
    for (std::size_t xy = 0; xy < n * n; ++xy) clear(xy * n + i, 1);
  }
}

void RollingVoxelMap::recenter(const Vec3& p) {
  const Eigen::Vector3i want = cell_of(p) - Eigen::Vector3i::Constant(side_ / 2);
  for (int k = 0; k < 3; ++k) {
    const int shift = want[k] - lo_[k];
    if (shift == 0) continue;
    if (std::abs(shift) >= side_) {
      reset();
    } else if (shift > 0) {
      for (int g = lo_[k]; g < lo_[k] + shift; ++g) clear_slab(k, g);  // cells leaving at the low side
    } else {
      for (int g = lo_[k] + side_ + shift; g < lo_[k] + side_; ++g) clear_slab(k, g);
    }
    lo_[k] = want[k];
  }
}

void RollingVoxelMap::update(std::size_t s, bool hit) {
  float& l = log_odds_[s];
  l = std::clamp(l + (hit ? kHit : kMiss), kMin, kMax);
  state_[s] = l > 0.0f ? LocalGrid::kOccupied : LocalGrid::kFree;
}

void RollingVoxelMap::integrate(const RayBundle& rays, int merge_run, RaySubset subset) {
  FrameStamps& stamps = frame_marks(marks_log2_);
  const float inv = static_cast<float>(1.0 / res_);
  const auto* walk = mark_endpoints(rays, Eigen::Vector3f::Zero(), inv, stamps.view(), subset, walk_, [&](const Eigen::Vector3i& c) {
    if (!in_region(c)) return false;
    update(slot(c), true);
    return true;
  });
  // The walk only lists the freed voxels' slots; their log-odds are updated after it, in a loop
  // whose iterations do not depend on each other, so the CPU overlaps their cache misses (the
  // walk's branches kept it from running ahead: the load of a voxel's log-odds was 16 % of the map's
  // cycles under perf). The same updates: a frame frees each voxel once and never one it hit.
  const Eigen::Vector3i lo = lo_;
  const int side = side_, mask = mask_, log2 = log2_;
  freed_.clear();
  free_space(rays, Eigen::Vector3f::Zero(), inv, merge_run, walk, stamps, [&](int x, int y, int z) {
    if (static_cast<unsigned>(x - lo.x()) >= static_cast<unsigned>(side) ||
        static_cast<unsigned>(y - lo.y()) >= static_cast<unsigned>(side) ||
        static_cast<unsigned>(z - lo.z()) >= static_cast<unsigned>(side))
      return;
    freed_.push_back(static_cast<std::uint32_t>((static_cast<std::size_t>(x & mask) << (2 * log2)) |
                                                (static_cast<std::size_t>(y & mask) << log2) |
                                                static_cast<std::size_t>(z & mask)));
  });
  // Locals, not members, in the loop: a uint8_t store may alias any member, so through `this` the
  // compiler would reload them after every byte stored.
  float* const log_odds = log_odds_.data();
  std::uint8_t* const state = state_.data();
  for (const std::uint32_t s : freed_) {
    const float l = std::max(log_odds[s] + kMiss, kMin);  // a miss only lowers: no upper clamp needed
    log_odds[s] = l;
    state[s] = l > 0.0f ? LocalGrid::kOccupied : LocalGrid::kFree;
  }
}

void RollingVoxelMap::integrate_projected(const RayBundle& rays, const DepthFrame& frame, const Pose& T_W_C, float max_range) {
  FrameStamps& stamps = frame_marks(marks_log2_);
  const FrameStamps::View marks = stamps.view();
  const float inv = static_cast<float>(1.0 / res_);
  mark_endpoints(rays, Eigen::Vector3f::Zero(), inv, marks, RaySubset::kAll, walk_, [&](const Eigen::Vector3i& c) {
    if (!in_region(c)) return false;
    update(slot(c), true);
    return true;
  });
  // Locals in the loop (see integrate). A voxel hit this frame takes no miss: occupied wins.
  float* const log_odds = log_odds_.data();
  std::uint8_t* const state = state_.data();
  const int mask = mask_, log2 = log2_;
  // A mark of this frame's hit, as the ring stores it (FrameStamps::View::get(slot) == 2).
  const std::uint8_t hit_mark = static_cast<std::uint8_t>((marks.frame << 2) | 2u);
  project_free_space(frame, T_W_C, max_range, Eigen::Vector3f::Zero(), static_cast<float>(res_), lo_,
                     lo_ + Eigen::Vector3i::Constant(side_), [&](int x, int y, int z0, int n, const std::uint8_t* in_front) {
                       // Both rings hold a column contiguously but for its wrap in z: the column's
                       // runs between wraps are plain arrays.
                       const std::size_t base = FrameStamps::slot(x, y, 0, log2, mask);
                       const std::size_t mark_base = marks.slot(x, y, 0);
                       for (int k = 0; k < n;) {
                         const int z = z0 + k;
                         const int run = std::min({n - k, mask + 1 - (z & mask), marks.mask + 1 - (z & marks.mask)});
                         const std::size_t s = base + static_cast<std::size_t>(z & mask);
                         miss_run(log_odds + s, state + s, marks.stamp + mark_base + static_cast<std::size_t>(z & marks.mask),
                                  in_front + k, run, hit_mark);
                         k += run;
                       }
                     },
                     [&](int x, int y, int z0, int z1) {
                       // A column is contiguous in the ring but for its wrap in z: a line per 16 floats.
                       for (int z = z0; z <= z1 + 15; z += 16) {
                         const std::size_t s = FrameStamps::slot(x, y, std::min(z, z1), log2, mask);
                         __builtin_prefetch(log_odds + s, 1);
                         __builtin_prefetch(state + s, 1);
                       }
                     });
}

void RollingVoxelMap::extract_yaw_aligned(const Vec3& p, double yaw, LocalGrid& out) const {
  constexpr int S = LocalGrid::kSide, C = LocalGrid::kCenter;
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double inv = 1.0 / res_;
  const int iz0 = static_cast<int>(std::floor(p.z() * inv)) - C;  // the z column is axis-aligned
  const bool z_inside = iz0 >= lo_.z() && iz0 + S <= lo_.z() + side_;
  const int z_first = std::min(S, side_ - (iz0 & mask_));  // cells before the ring wraps
  auto ifloor = [](double v) {
    const int i = static_cast<int>(v);
    return i - (v < static_cast<double>(i) ? 1 : 0);
  };
  // Cell coordinates (in cells) of grid column (i, j), stepped incrementally.
  const double x00 = p.x() * inv - C * (cy - sy), y00 = p.y() * inv - C * (sy + cy);
  for (int i = 0; i < S; ++i) {
    double gx = x00 + i * cy, gy = y00 + i * sy;
    for (int j = 0; j < S; ++j, gx -= sy, gy += cy) {
      const int ix = ifloor(gx), iy = ifloor(gy);
      std::uint8_t* dst = out.cells.data() + LocalGrid::index(i, j, 0);
      const Eigen::Vector3i col(ix, iy, iz0);
      if (z_inside && in_region(col)) {
        // Up to two contiguous runs in the ring buffer.
        const std::size_t base = slot(col);
        std::copy_n(state_.data() + base, z_first, dst);
        if (z_first < S)
          std::copy_n(state_.data() + (base - static_cast<std::size_t>(iz0 & mask_)), S - z_first, dst + z_first);
      } else {
        for (int k = 0; k < S; ++k) dst[k] = state(Eigen::Vector3i(ix, iy, iz0 + k));
      }
    }
  }
}

void RollingVoxelMap::extract_rotated(const Vec3& p, const Mat3& R, LocalGrid& out) const {
  constexpr int S = LocalGrid::kSide, C = LocalGrid::kCenter;
  for (int i = 0; i < S; ++i)
    for (int j = 0; j < S; ++j)
      for (int k = 0; k < S; ++k) {
        const Vec3 w = p + R * (Vec3(i - C, j - C, k - C) * res_);
        out.cells[static_cast<std::size_t>(LocalGrid::index(i, j, k))] = state_at(w);
      }
}

// ---------------------------------------------------------------- ObservationGrid
void ObservationGrid::reset(const Eigen::AlignedBox3d& bounds, double resolution) {
  res_ = resolution;
  origin_ = bounds.min();
  const Eigen::Vector3i dims = grid_dims((bounds.sizes() / res_ + Vec3::Constant(0.5)).array().floor(), "observed-voxel grid");
  const std::uint64_t cells = static_cast<std::uint64_t>(dims.x()) * static_cast<std::uint64_t>(dims.y()) *
                              static_cast<std::uint64_t>(dims.z());
  // Checked only when the grid grows: resets of the same world reuse the bits without a look at /proc.
  if ((cells + 63) / 64 > bits_.capacity())
    checked_grid_cells(dims, 1.0 / 8.0,
                       fmt::format("the observed-voxel grid of one env at {} m over {:.4g} x {:.4g} x {:.4g} m", res_,
                                   bounds.sizes().x(), bounds.sizes().y(), bounds.sizes().z()),
                       "give the world smaller bounds or map it at a coarser resolution");
  dims_ = dims;
  bits_.assign(static_cast<std::size_t>((cells + 63) / 64), 0);
  observed_ = 0;
}

bool ObservationGrid::is_observed(const Eigen::Vector3i& c) const {
  if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return false;
  const std::size_t i = (static_cast<std::size_t>(c.x()) * dims_.y() + c.y()) * dims_.z() + c.z();
  return (bits_[i >> 6] >> (i & 63)) & 1u;
}

std::uint32_t ObservationGrid::integrate(const RayBundle& rays, int merge_run, RaySubset subset) {
  FrameStamps& stamps = frame_marks(marks_log2_);
  std::uint32_t fresh = 0;
  const float inv = static_cast<float>(1.0 / res_);
  const Eigen::Vector3f off = origin_.cast<float>();
  auto mark = [&](const Eigen::Vector3i& c) {
    if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return;
    const std::size_t i = (static_cast<std::size_t>(c.x()) * dims_.y() + c.y()) * dims_.z() + c.z();
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if ((bits_[i >> 6] & bit) == 0) {
      bits_[i >> 6] |= bit;
      ++fresh;
    }
  };
  const auto* walk = mark_endpoints(rays, off, inv, stamps.view(), subset, walk_, [&](const Eigen::Vector3i& c) {
    mark(c);
    return true;
  });
  free_space(rays, off, inv, merge_run, walk, stamps, [&](int x, int y, int z) { mark(Eigen::Vector3i(x, y, z)); });
  observed_ += fresh;
  return fresh;
}

std::uint32_t ObservationGrid::integrate_projected(const RayBundle& rays, const DepthFrame& frame, const Pose& T_W_C,
                                                   float max_range) {
  FrameStamps& stamps = frame_marks(marks_log2_);
  std::uint32_t fresh = 0;
  const float inv = static_cast<float>(1.0 / res_);
  const Eigen::Vector3f off = origin_.cast<float>();
  std::uint64_t* const bits = bits_.data();
  const std::size_t ny = static_cast<std::size_t>(dims_.y()), nz = static_cast<std::size_t>(dims_.z());
  mark_endpoints(rays, off, inv, stamps.view(), RaySubset::kAll, walk_, [&](const Eigen::Vector3i& c) {
    if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) return true;
    const std::size_t i = (static_cast<std::size_t>(c.x()) * ny + static_cast<std::size_t>(c.y())) * nz + static_cast<std::size_t>(c.z());
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    fresh += (bits[i >> 6] & bit) == 0;
    bits[i >> 6] |= bit;
    return true;
  });
  // A column's cells are consecutive bits: its flags are gathered 64 at a time into a word, which
  // lands on at most two of the grid's words, each word's new bits counted once.
  auto merge = [&](std::uint64_t& w, std::uint64_t add) {
    fresh += static_cast<std::uint32_t>(std::popcount(add & ~w));
    w |= add;
  };
  auto mark_column = [&](int x, int y, int z0, int n, const std::uint8_t* in_front) {
    const std::size_t i0 = (static_cast<std::size_t>(x) * ny + static_cast<std::size_t>(y)) * nz + static_cast<std::size_t>(z0);
    for (int k = 0; k < n; k += 64) {
      const std::uint64_t word = flag_bits(in_front + k, std::min(64, n - k));
      const std::size_t i = i0 + static_cast<std::size_t>(k);
      const unsigned shift = static_cast<unsigned>(i & 63);
      merge(bits[i >> 6], word << shift);
      if (shift != 0 && (word >> (64 - shift)) != 0) merge(bits[(i >> 6) + 1], word >> (64 - shift));
    }
  };
  project_free_space(frame, T_W_C, max_range, off, static_cast<float>(res_), Eigen::Vector3i::Zero(), dims_, mark_column,
                     [&](int x, int y, int z0, int z1) {
                       const std::size_t i = (static_cast<std::size_t>(x) * ny + static_cast<std::size_t>(y)) * nz;
                       __builtin_prefetch(bits + ((i + static_cast<std::size_t>(z0)) >> 6), 1);
                       __builtin_prefetch(bits + ((i + static_cast<std::size_t>(z1)) >> 6), 1);
                     });
  observed_ += fresh;
  return fresh;
}

}  // namespace apnav
