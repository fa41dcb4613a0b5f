#include "apnav/mapping/reference_map.hpp"

#include <algorithm>
#include <cmath>

namespace apnav {
namespace {

// The known points are counted once per frame, all 9,342 words of the authors' box. Debian builds
// for baseline x86-64, where __builtin_popcountll is a call into libgcc (1.2 % of `apnav eval`'s
// cycles under perf); a clone for CPUs with POPCNT is picked when the library loads.
__attribute__((target_clones("popcnt", "default"))) std::uint64_t count_bits(const std::uint64_t* w, std::size_t n) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += static_cast<std::uint64_t>(__builtin_popcountll(w[i]));
  return sum;
}

// One ray's samples: their grid indices (a + t * b per axis, clamped, truncated: the authors' index
// formula) and their bits set. A clone for AVX2 computes eight indices at a time where SSE2 (the
// baseline) computes four and emulates the 32-bit multiply.
__attribute__((target_clones("avx2", "default"))) void mark_samples(std::uint64_t* known, std::uint32_t* idx, int n,
                                                                      float step, float r_free, const float* a,
                                                                      const float* b, const float* top, std::int32_t ny,
                                                                      std::int32_t nz) {
  const float ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2], tx = top[0], ty = top[1], tz = top[2];
  // Plain arrays, signed conversions and no stores to members: this loop vectorises.
  for (int k = 0; k < n; ++k) {
    const float t = (step * static_cast<float>(k)) * r_free;
    const float qx = std::min(std::max(ax + t * bx, 0.0f), tx);
    const float qy = std::min(std::max(ay + t * by, 0.0f), ty);
    const float qz = std::min(std::max(az + t * bz, 0.0f), tz);
    idx[k] = static_cast<std::uint32_t>((static_cast<std::int32_t>(qx) * ny + static_cast<std::int32_t>(qy)) * nz +
                                        static_cast<std::int32_t>(qz));
  }
  for (int k = 0; k < n; ++k) known[idx[k] >> 6] |= std::uint64_t{1} << (idx[k] & 63);  // no branch
}

}  // namespace

void ReferenceMap::reset(const ReferenceMapSettings& s) {
  s_ = s;
  min_f_ = s.min.cast<float>();
  top_ = (s.points - Eigen::Vector3i::Ones()).cast<float>();
  scale_ = top_.cwiseQuotient((s.max - s.min).cast<float>());
  const std::size_t words = (static_cast<std::size_t>(total()) + 63) / 64;
  known_bits_.assign(words, 0);
  occupied_bits_.assign(words, 0);
  known_ = 0;
  scratch_.resize(static_cast<std::size_t>(std::max(1, s.samples)));
}

Eigen::Vector3i ReferenceMap::index_of(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f q = ((p - min_f_).cwiseProduct(scale_)).cwiseMax(0.0f).cwiseMin(top_);
  return q.cast<int>();  // truncation, as the authors' int()
}

std::uint8_t ReferenceMap::state(int i, int j, int k) const {
  const std::size_t n = linear({i, j, k});
  const std::uint64_t bit = std::uint64_t{1} << (n & 63);
  if (occupied_bits_[n >> 6] & bit) return kOccupied;
  return (known_bits_[n >> 6] & bit) ? kFree : kUnknown;
}

std::uint32_t ReferenceMap::recount() {
  const std::uint64_t sum = count_bits(known_bits_.data(), known_bits_.size());
  const auto fresh = static_cast<std::uint32_t>(sum - known_);
  known_ = sum;
  return fresh;
}

void ReferenceMap::mark_ray(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float range, bool hit) {
  const float r = hit ? range : s_.no_hit_distance;
  const float r_free = std::min(r, s_.free_range);
  const int n = s_.samples;
  const float step = n > 1 ? 1.0f / static_cast<float>(n - 1) : 0.0f;
  // Grid coordinates of the samples: a + t * b per axis, the index formula with p = o + t * d.
  const float a[3] = {(o.x() - min_f_.x()) * scale_.x(), (o.y() - min_f_.y()) * scale_.y(), (o.z() - min_f_.z()) * scale_.z()};
  const float b[3] = {d.x() * scale_.x(), d.y() * scale_.y(), d.z() * scale_.z()};
  const float top[3] = {top_.x(), top_.y(), top_.z()};
  std::uint64_t* known = known_bits_.data();
  mark_samples(known, scratch_.data(), n, step, r_free, a, b, top, s_.points.y(), s_.points.z());
  const std::size_t e = linear(index_of(o + r * d));
  known[e >> 6] |= std::uint64_t{1} << (e & 63);
  occupied_bits_[e >> 6] |= std::uint64_t{1} << (e & 63);
}

std::uint32_t ReferenceMap::integrate(const DepthFrame& f, const Pose& T_W_C, int stride) {
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Eigen::Vector3f o = T_W_C.translation().cast<float>();
  pixels_.for_each_range(f, stride, [&](std::size_t i, float range) {
    mark_ray(o, R * pixels_.dirs[i], range, range <= s_.hit_range);
  });
  return recount();
}

}  // namespace apnav
