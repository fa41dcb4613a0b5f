#include "dce_int8.hpp"

#include <ATen/core/dispatch/Dispatcher.h>
#include <ATen/core/stack.h>
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

#include "fixed_batch.hpp"

namespace apnav::learning {
namespace {

/// LibTorch's quantized operators have no C++ API of their own: called through the dispatcher.
c10::IValue call_op(const c10::OperatorHandle& op, std::initializer_list<c10::IValue> args) {
  torch::jit::Stack stack(args);
  op.callBoxed(&stack);
  return std::move(stack.at(0));
}

c10::OperatorHandle op(const char* name, const char* overload) {
  return c10::Dispatcher::singleton().findSchemaOrThrow(name, overload);
}

// A range widened by this share each way: the calibration images do not show every extreme.
constexpr double kMargin = 0.05;
// The share of each activation's values at either end its range leaves out (clipped).
constexpr double kTail = 0.001;

/// x (float) to uint8 in x's own layout: LibTorch's quantize_per_tensor takes a scalar path on this
/// build, 7 x slower.
torch::Tensor quantize_as(const torch::Tensor& x, double scale, std::int64_t zero_point) {
  const auto format = x.suggest_memory_format();
  const auto src = x.contiguous(format);
  auto q = at::_empty_affine_quantized(src.sizes(), src.options().dtype(torch::kQUInt8), scale, zero_point, format);
  const float* in = src.data_ptr<float>();
  auto* out = reinterpret_cast<std::uint8_t*>(q.data_ptr<c10::quint8>());
  const float inv = static_cast<float>(1.0 / scale), zp = static_cast<float>(zero_point);
  const std::int64_t n = src.numel();
  // Clamped first, then rounded half up by truncation (no call to nearbyint: the loop vectorizes).
  for (std::int64_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(std::clamp(in[i] * inv + zp, 0.0f, 255.0f) + 0.5f);
  return q;
}

/// out[i] = table[in[i]]: an elementwise function of a uint8 tensor is a table of 256 values.
void lookup_portable(const std::uint8_t* in, std::uint8_t* out, std::int64_t n, const std::uint8_t* table) {
  for (std::int64_t i = 0; i < n; ++i) out[i] = table[in[i]];
}

__attribute__((target("avx512f,avx512bw,avx512vbmi"))) void lookup_vbmi(const std::uint8_t* in, std::uint8_t* out, std::int64_t n,
                                                                        const std::uint8_t* table) {
  // Two 128-entry permutes of 64 bytes, the index's top bit choosing between them: 10 x the scalar loop.
  const __m512i t0 = _mm512_loadu_si512(table), t1 = _mm512_loadu_si512(table + 64);
  const __m512i t2 = _mm512_loadu_si512(table + 128), t3 = _mm512_loadu_si512(table + 192);
  std::int64_t i = 0;
  for (; i + 64 <= n; i += 64) {
    const __m512i x = _mm512_loadu_si512(in + i);
    const __m512i low = _mm512_permutex2var_epi8(t0, x, t1), high = _mm512_permutex2var_epi8(t2, x, t3);
    _mm512_storeu_si512(out + i, _mm512_mask_blend_epi8(_mm512_movepi8_mask(x), low, high));
  }
  lookup_portable(in + i, out + i, n - i, table);
}

void lookup(const std::uint8_t* in, std::uint8_t* out, std::int64_t n, const std::uint8_t* table) {
  static const bool vbmi = __builtin_cpu_supports("avx512vbmi") && __builtin_cpu_supports("avx512bw");
  (vbmi ? lookup_vbmi : lookup_portable)(in, out, n, table);
}

// Whether oneDNN's int8 convolutions here multiply-add in 32 bits (VNNI). Without it (AVX2, or
// oneDNN held to it by ONEDNN_MAX_CPU_ISA) they sum pairs of u8 x s8 products in 16 bits, which
// saturate once two products exceed 32,767: 8-bit weights gave the paper network's latents errors of
// 15 % of the largest latent there (0.9 % with VNNI), so the weights keep 7 bits on such CPUs.
bool int8_has_vnni() {
  if (__builtin_cpu_supports("avx512vnni") == 0 && __builtin_cpu_supports("avxvnni") == 0) return false;
  const std::string isa = onednn_isa_cap();
  return isa == "ALL" || isa == "AVX2_VNNI" || isa == "AVX2_VNNI_2" || isa == "AVX512_CORE_VNNI" ||
         isa == "AVX512_CORE_BF16" || isa == "AVX512_CORE_FP16" || isa == "AVX512_CORE_AMX" || isa == "AVX512_CORE_AMX_FP16";
}

}  // namespace

std::string onednn_isa_cap() {
  for (const char* name : {"ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA"})
    if (const char* cap = std::getenv(name); cap != nullptr && *cap != '\0') return cap;
  return "ALL";
}

bool int8_engine_available() {
  const auto& engines = at::globalContext().supportedQEngines();
  return std::find(engines.begin(), engines.end(), at::QEngine::ONEDNN) != engines.end();
}

torch::Tensor synthetic_depth_images(int n, std::uint64_t seed) {
  constexpr int H = 135, W = 240;
  auto out = torch::empty({n, 1, H, W});
  std::mt19937_64 rng(seed);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  for (int k = 0; k < n; ++k) {
    float* img = out[k].data_ptr<float>();
    switch (k % 8) {
      case 0: std::fill(img, img + H * W, 1.0f); continue;  // open view: no return anywhere
      case 1: std::fill(img, img + H * W, static_cast<float>(uni(0.02, 0.08))); continue;  // a wall at the lens
      default: break;
    }
    // Floor and ceiling receding to the horizon, walls to the sides: depth ~ 1 / distance in pixels.
    const int horizon = pick(45, 90);
    const double floor_k = uni(1.5, 12.0), wall_k = uni(2.0, 20.0);
    const int left = pick(0, 60), right = pick(180, 240);
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        double d = 1.0;
        if (r > horizon) d = std::min(d, floor_k / (r - horizon));
        if (r < horizon) d = std::min(d, 2.5 * floor_k / (horizon - r));
        if (c < left) d = std::min(d, wall_k / (left - c + 1));
        if (c >= right) d = std::min(d, wall_k / (c - right + 1));
        img[r * W + c] = static_cast<float>(std::min(d, 1.0));
      }
    // Obstacles: boxes at every range, their faces slanted.
    const int boxes = pick(1, 9);
    for (int b = 0; b < boxes; ++b) {
      const int r0 = pick(0, H - 10), c0 = pick(0, W - 10);
      const int r1 = std::min(H, r0 + pick(8, 110)), c1 = std::min(W, c0 + pick(6, 120));
      const double d0 = uni(0.02, 0.9), slope = uni(-0.003, 0.003);
      for (int r = r0; r < r1; ++r)
        for (int c = c0; c < c1; ++c) {
          float& px = img[r * W + c];
          px = std::min(px, static_cast<float>(std::clamp(d0 + slope * (c - c0), 0.01, 1.0)));
        }
    }
    // Invalid returns (-1): a patch now and then, as at a surface too near or too oblique.
    if (k % 3 == 0) {
      const int r0 = pick(0, H - 6), c0 = pick(0, W - 6), h = pick(2, 20), w = pick(2, 30);
      for (int r = r0; r < std::min(H, r0 + h); ++r)
        for (int c = c0; c < std::min(W, c0 + w); ++c) img[r * W + c] = -1.0f;
    }
  }
  return out;
}

Int8TrunkOps::Int8TrunkOps(VaeNet& vae, const torch::Tensor& calibration) : vae_(vae) {
  if (!int8_engine_available())
    throw std::runtime_error("this LibTorch has no oneDNN quantized engine (int8 inference needs it)");
  at::globalContext().setQEngine(at::QEngine::ONEDNN);
  torch::NoGradGuard ng;
  torch::Tensor pad;
  for (std::int64_t first = 0; first < calibration.size(0); first += kFixedBatch) (void)encode(fixed_chunk(calibration, first, pad));
  for (auto& p : points_) {
    const double lo = std::min(0.0, p.lo), hi = std::max(0.0, p.hi);
    const double span = std::max(1e-6, (hi - lo) * (1.0 + 2.0 * kMargin));
    p.scale = span / 255.0;
    p.zero_point = std::clamp<std::int64_t>(std::llround((-lo + kMargin * (hi - lo)) / p.scale), 0, 255);
  }
  calibrating_ = false;
  (void)encode(fixed_chunk(calibration, 0, pad));  // packs the weights
}

std::pair<torch::Tensor, torch::Tensor> Int8TrunkOps::encode(const torch::Tensor& x) {
  at_ = 0;
  auto r = vae_.encode_with(*this, x);
  if (at_ != points_.size()) throw std::logic_error("Int8TrunkOps: the trunk's operations changed between calls");
  return r;
}

std::size_t Int8TrunkOps::next() {
  if (at_ == points_.size()) {
    if (!calibrating_) throw std::logic_error("Int8TrunkOps: the trunk's operations changed after calibration");
    points_.emplace_back();
  }
  return at_++;
}


namespace {
/// Widens [lo, hi] to the range of y's middle values: the 0.1 % at either end left out (at a few
/// cells' extremes the step of every other cell would be coarser: the trained encoder's latents
/// were 2 x further from float32's with min and max), found by selection (not a sort) in an even
/// subsample of at most 200,000 values.
void observe(double& lo, double& hi, const torch::Tensor& y) {
  const auto all = y.contiguous().flatten();
  const std::int64_t stride = std::max<std::int64_t>(1, all.size(0) / 200000);
  const float* v = all.data_ptr<float>();
  std::vector<float> sample;
  sample.reserve(static_cast<std::size_t>(all.size(0) / stride + 1));
  for (std::int64_t i = 0; i < all.size(0); i += stride) sample.push_back(v[i]);
  const auto tail = static_cast<std::ptrdiff_t>(kTail * static_cast<double>(sample.size() - 1));
  std::nth_element(sample.begin(), sample.begin() + tail, sample.end());
  lo = std::min(lo, static_cast<double>(sample[static_cast<std::size_t>(tail)]));
  std::nth_element(sample.begin(), sample.end() - 1 - tail, sample.end());
  hi = std::max(hi, static_cast<double>(*(sample.end() - 1 - tail)));
}
}  // namespace

torch::Tensor Int8TrunkOps::conv(torch::nn::Conv2d& c, const torch::Tensor& x) {
  // The trunk's input has a point of its own: its range quantizes it.
  const bool trunk_input = at_ == 0;
  const std::size_t in = trunk_input ? next() : 0, out = next();
  Point& p = points_[out];  // after next(), which may move the points
  if (calibrating_) {
    if (trunk_input) observe(points_[in].lo, points_[in].hi, x);
    auto y = c(x);
    observe(p.lo, p.hi, y);
    return y;
  }
  const torch::Tensor qx = trunk_input ? quantize_as(x, points_[in].scale, points_[in].zero_point) : x;
  if (p.packed.isNone()) {
    const auto& w = c->weight;
    static const double weight_levels = int8_has_vnni() ? 127.0 : 63.0;
    const auto scales = (std::get<0>(w.detach().abs().flatten(1).max(1)) / weight_levels).clamp_min(1e-12).to(torch::kDouble);
    const auto wq = torch::quantize_per_channel(w.detach(), scales, torch::zeros({w.size(0)}, torch::kLong), 0, torch::kQInt8);
    const auto& o = c->options;
    const auto* padding = c10::get_if<torch::ExpandingArray<2>>(&o.padding());
    if (!padding) throw std::logic_error("Int8TrunkOps: a convolution with symbolic padding");
    auto list = [](const torch::ExpandingArray<2>& a) { return c10::List<std::int64_t>({a->at(0), a->at(1)}); };
    static const auto prepack = op("quantized::conv2d_prepack", "");
    p.packed = call_op(prepack, {wq, c10::optional<torch::Tensor>(c->bias.defined() ? c->bias.detach() : torch::Tensor()),
                                 list(o.stride()), list(*padding), list(o.dilation()), o.groups()});
  }
  static const auto qconv = op("quantized::conv2d", "new");
  return call_op(qconv, {qx, p.packed, p.scale, p.zero_point}).toTensor();
}

torch::Tensor Int8TrunkOps::elu(const torch::Tensor& x) {
  Point& p = points_[next()];
  if (calibrating_) {
    auto y = torch::elu(x);
    observe(p.lo, p.hi, y);
    return y;
  }
  // LibTorch's quantized ELU is 50 x slower than the convolution before it on channels-last
  // tensors (76.6 against 1.5 ms, docs/PERFORMANCE.md): a table instead, built for this point's input and output quantization.
  const double in_scale = x.q_scale();
  const std::int64_t in_zero = x.q_zero_point();
  if (p.table.empty() || p.table_input != std::pair{in_scale, in_zero}) {
    p.table.resize(256);
    for (int q = 0; q < 256; ++q) {
      const double v = (q - in_zero) * in_scale, e = v > 0.0 ? v : std::expm1(v);
      p.table[q] = static_cast<std::uint8_t>(std::clamp<double>(std::nearbyint(e / p.scale) + p.zero_point, 0.0, 255.0));
    }
    p.table_input = {in_scale, in_zero};
  }
  const auto format = x.suggest_memory_format();
  const auto src = x.contiguous(format);
  auto y = at::_empty_affine_quantized(src.sizes(), src.options(), p.scale, p.zero_point, format);
  lookup(reinterpret_cast<const std::uint8_t*>(src.data_ptr<c10::quint8>()), reinterpret_cast<std::uint8_t*>(y.data_ptr<c10::quint8>()),
         src.numel(), p.table.data());
  return y;
}

torch::Tensor Int8TrunkOps::add(const torch::Tensor& a, const torch::Tensor& b) {
  Point& p = points_[next()];
  if (calibrating_) {
    auto y = a + b;
    observe(p.lo, p.hi, y);
    return y;
  }
  static const auto qadd = op("quantized::add", "");
  return call_op(qadd, {a, b, p.scale, p.zero_point}).toTensor();
}

torch::Tensor Int8TrunkOps::to_float(const torch::Tensor& x) { return x.is_quantized() ? x.dequantize() : x; }

}  // namespace apnav::learning
