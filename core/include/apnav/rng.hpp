// Deterministic random numbers. xoshiro256++ (Blackman & Vigna) seeded through splitmix64: 32 bytes
// of state per env, a few ns per draw, and, unlike std::uniform_real_distribution and
// std::normal_distribution, the same sequence with every standard library, so a seed means the same
// episode everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace apnav {

/// splitmix64 step: also the hash used to derive seeds (seed, env, episode) -> stream.
constexpr std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Mixes several integers into one seed (order matters).
constexpr std::uint64_t derive_seed(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0, std::uint64_t d = 0) {
  std::uint64_t x = a;
  std::uint64_t h = splitmix64(x);
  x ^= b + 0x632be59bd9b4e019ULL;
  h ^= splitmix64(x);
  x ^= c + 0x8cb92ba72f3d8dd7ULL;
  h ^= splitmix64(x) << 1;
  x ^= d + 0x4f1bbcdcbfa53e0bULL;
  h ^= splitmix64(x) << 2;
  return h;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) { this->seed(seed); }

  void seed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : s_) w = splitmix64(x);
    has_spare_ = false;
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint64_t below(std::uint64_t n) { return n == 0 ? 0 : next() % n; }
  bool bernoulli(double p) { return uniform() < p; }

  /// Standard normal (Marsaglia polar method; spare value cached).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

  /// Approximately standard normal from one draw: the sum of four 16-bit uniforms (Irwin-Hall),
  /// centred and scaled to unit variance; bounded to +-3.46. For per-pixel sensor noise, where a
  /// few ns per sample matter and the far tails do not.
  float normal_fast() {
    const std::uint64_t r = next();
    const std::uint32_t s = static_cast<std::uint32_t>(r & 0xFFFF) + static_cast<std::uint32_t>((r >> 16) & 0xFFFF) +
                            static_cast<std::uint32_t>((r >> 32) & 0xFFFF) + static_cast<std::uint32_t>(r >> 48);
    return (static_cast<float>(s) * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4] = {};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace apnav
