// Depth-encoder cost per image, batch 32: the Deep Collision Encoder's CPU default and paper networks
// (LibTorch, untrained weights: the cost does not depend on their values) against the placeholder
// pooled encoder in the same run. Run: build/bin/bench_dce
#include <malloc.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>
#include <vector>

#include "apnav/config/yaml.hpp"
#include "apnav/learning/dce_encoder.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/stopwatch.hpp"


int main() {
  // As apnav's main does: keep freed memory in the heap, so LibTorch's large activations do not
  // fault in fresh pages on every call.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  constexpr int kBatch = 32, kPixels = 135 * 240;
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // A depth-like pattern (a ramp with nearer blocks) rather than a constant image.
  std::vector<float> images(static_cast<std::size_t>(kBatch) * kPixels), latents(kBatch * 64);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::size_t px = i % kPixels, r = px / 240, c = px % 240;
    images[i] = ((c / 30 + r / 27) % 3 == 0) ? 0.15f + 0.001f * static_cast<float>(r) : 0.3f + 0.7f * static_cast<float>(c) / 240.0f;
  }
  auto dce = apnav::learning::DceEncoder::untrained("cpu", 0, threads);
  const double t_dce = apnav::seconds_per_call([&] { dce->encode(images.data(), kBatch, latents.data()); });
  auto paper = apnav::learning::DceEncoder::untrained("paper", 0, threads);
  const double t_paper = apnav::seconds_per_call([&] { paper->encode(images.data(), kBatch, latents.data()); });

  apnav::PluginRegistry reg(apnav::PluginRegistry::default_search_path());
  auto pooled = reg.create_as<apnav::DepthEncoder>("apnav.encoder.pooled_depth", apnav::config::Node::map(), "encoder");
  std::vector<apnav::DepthFrame> frames(kBatch);
  std::vector<const apnav::DepthFrame*> ptrs;
  for (auto& f : frames) {
    f.width = 240;
    f.height = 135;
    f.metres.assign(kPixels, 4.0f);
    ptrs.push_back(&f);
  }
  const double t_pool = apnav::seconds_per_call([&] { pooled->encode(ptrs, latents); });
  std::printf("dce_encoder_per_image_batch32_%dthreads: %.3f ms vs %.3f ms (pooled placeholder) = %.1fx the cost\n", threads,
              1e3 * t_dce / kBatch, 1e3 * t_pool / kBatch, t_dce / t_pool);
  std::printf("dce_encoder_paper_270x480_per_image_batch32_%dthreads: %.3f ms = %.1fx the CPU default\n", threads,
              1e3 * t_paper / kBatch, t_paper / t_dce);
  // bfloat16 inference (precision: bfloat16), where the CPU runs it natively, against float32 in the same run.
  if (apnav::learning::cpu_has_bfloat16()) {
    for (const char* arch : {"cpu", "paper"}) {
      auto fp32 = apnav::learning::DceEncoder::untrained(arch, 0, threads);
      auto bf16 = apnav::learning::DceEncoder::untrained(arch, 0, threads, apnav::learning::DcePrecision::kBFloat16);
      const double t32 = apnav::seconds_per_call([&] { fp32->encode(images.data(), kBatch, latents.data()); });
      const double t16 = apnav::seconds_per_call([&] { bf16->encode(images.data(), kBatch, latents.data()); });
      std::printf("dce_encoder_%s_bfloat16_per_image_batch32_%dthreads: %.3f ms vs %.3f ms (float32) = %.2fx faster\n", arch,
                  threads, 1e3 * t16 / kBatch, 1e3 * t32 / kBatch, t32 / t16);
    }
  } else {
    std::printf("dce_encoder_bfloat16: not measured (this CPU has no AVX-512 BF16)\n");
  }
  // int8 inference (precision: int8) against float32 in the same run, and how far its latents are.
  if (apnav::learning::int8_inference_available()) {
    std::vector<float> reference(latents.size());
    for (const char* arch : {"cpu", "paper"}) {
      auto fp32 = apnav::learning::DceEncoder::untrained(arch, 0, threads);
      auto int8 = apnav::learning::DceEncoder::untrained(arch, 0, threads, apnav::learning::DcePrecision::kInt8);
      const double t32 = apnav::seconds_per_call([&] { fp32->encode(images.data(), kBatch, reference.data()); });
      const double t8 = apnav::seconds_per_call([&] { int8->encode(images.data(), kBatch, latents.data()); });
      float worst = 0.0f, scale = 0.0f;
      for (std::size_t i = 0; i < latents.size(); ++i) {
        worst = std::max(worst, std::abs(latents[i] - reference[i]));
        scale = std::max(scale, std::abs(reference[i]));
      }
      std::printf("dce_encoder_%s_int8_per_image_batch32_%dthreads: %.3f ms vs %.3f ms (float32) = %.2fx faster; "
                  "latents within %.4f of float32's (largest |latent| %.3f)\n",
                  arch, threads, 1e3 * t8 / kBatch, 1e3 * t32 / kBatch, t32 / t8, worst, scale);
    }
  } else {
    std::printf("dce_encoder_int8: not measured (this LibTorch has no oneDNN quantized engine)\n");
  }
  return 0;
}
