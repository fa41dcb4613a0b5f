#include "apnav/learning/dce_encoder.hpp"

#include <cstdlib>
#include <string>

#include "apnav/error.hpp"
#include "compute_threads.hpp"
#include "dce_int8.hpp"
#include "dce_vae.hpp"
#include "fixed_batch.hpp"

namespace apnav::learning {

bool cpu_has_bfloat16() {
  if (__builtin_cpu_supports("avx512bf16") == 0) return false;
  // oneDNN held below its bfloat16 kernels has none.
  const std::string isa = onednn_isa_cap();
  return isa == "ALL" || isa == "AVX512_CORE_BF16" || isa == "AVX512_CORE_AMX";
}
bool int8_inference_available() { return int8_engine_available(); }

struct DceEncoder::Impl {
  std::shared_ptr<VaeNet> vae;
  bool sample = false;
  bool bfloat16 = false;
  std::unique_ptr<Int8TrunkOps> int8;
  void set_precision(DcePrecision p) {
    bfloat16 = p == DcePrecision::kBFloat16;
    if (bfloat16) vae->to(torch::kBFloat16);
    // The calibration's seed is fixed: every process quantizes alike, so latents do not depend on the layout.
    if (p == DcePrecision::kInt8) int8 = std::make_unique<Int8TrunkOps>(*vae, synthetic_depth_images(64, 0x5eed));
  }
  std::pair<torch::Tensor, torch::Tensor> encode(const torch::Tensor& chunk) {
    if (int8) return int8->encode(chunk);
    return vae->encode(bfloat16 ? chunk.to(torch::kBFloat16) : chunk);
  }
  torch::Generator gen;
  torch::Tensor pad;  // the last chunk's images (fixed_chunk)
};

DceEncoder::DceEncoder(const std::filesystem::path& weights, bool sample, std::uint64_t seed, int threads,
                       DcePrecision precision)
    : impl_(std::make_unique<Impl>()) {
  // First (it installs LibTorch's CPU allocator): int8's packed weights, freed through the allocator
  // current at exit, must also have been allocated by it.
  set_compute_threads(threads);
  std::error_code ec;
  if (!std::filesystem::exists(weights, ec)) throw Error(weights.string() + ": DCE weights not found");
  try {
    impl_->vae = load_vae(weights);
  } catch (const std::invalid_argument& e) {
    throw Error(weights.string() + ": not weights of apnav's collision-encoding VAE (" + e.what() + ")");
  } catch (const c10::Error& e) {
    throw Error(weights.string() + ": not weights of apnav's collision-encoding VAE (" +
                std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  impl_->vae->eval();
  impl_->set_precision(precision);
  impl_->sample = sample;
  impl_->gen = at::detail::createCPUGenerator(seed);
}

std::unique_ptr<DceEncoder> DceEncoder::untrained(const std::string& architecture, std::uint64_t seed, int threads,
                                                  DcePrecision precision) {
  set_compute_threads(threads);  // first, as above
  torch::manual_seed(seed);
  std::unique_ptr<DceEncoder> e(new DceEncoder());
  e->impl_ = std::make_unique<Impl>();
  e->impl_->vae = make_vae(parse_dce_architecture(architecture), 64);
  e->impl_->vae->eval();
  e->impl_->set_precision(precision);
  e->impl_->gen = at::detail::createCPUGenerator(seed);
  return e;
}

DceEncoder::~DceEncoder() = default;

int DceEncoder::latent_dim() const { return impl_->vae->latent_; }

void DceEncoder::encode(const float* images, int n, float* latents) {
  torch::NoGradGuard ng;
  // from_blob: no copy of the caller's buffer.
  auto x = torch::from_blob(const_cast<float*>(images), {n, 1, 135, 240});
  const auto dim = static_cast<std::size_t>(latent_dim());
  // In chunks of one size: an image's latent does not depend on how many share the call.
  for (std::int64_t first = 0; first < n; first += kFixedBatch) {
    const std::int64_t rows = std::min<std::int64_t>(kFixedBatch, n - first);
    const auto chunk = fixed_chunk(x, first, impl_->pad);
    auto [mu, logvar] = impl_->encode(chunk);
    mu = mu.narrow(0, 0, rows).to(torch::kFloat);  // no copy in float32
    auto z = impl_->sample ? mu + torch::exp(0.5 * logvar.narrow(0, 0, rows).to(torch::kFloat)) * torch::randn(mu.sizes(), impl_->gen)
                           : mu;
    z = z.contiguous();
    std::copy_n(z.data_ptr<float>(), static_cast<std::size_t>(rows) * dim, latents + static_cast<std::size_t>(first) * dim);
  }
}

}  // namespace apnav::learning
