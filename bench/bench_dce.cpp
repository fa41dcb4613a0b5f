// Depth-encoder cost per image, batch 32: the Deep Collision Encoder's CPU default and paper networks
// (LibTorch, untrained weights: the cost does not depend on their values) against the placeholder
// pooled encoder in the same run. Run: build/bin/bench_dce
#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>
#include <vector>

#include "apnav/config/yaml.hpp"
#include "apnav/learning/dce_encoder.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/plugin/task_plugins.hpp"

namespace {
double per_call_s(const std::function<void()>& f) {
  f();
  int n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double el = 0;
  do {
    f();
    ++n;
    el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (el < 2.0);
  return el / n;
}
}  // namespace

int main() {
  constexpr int kBatch = 32, kPixels = 135 * 240;
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<float> images(static_cast<std::size_t>(kBatch) * kPixels, 0.4f), latents(kBatch * 64);
  auto dce = apnav::learning::DceEncoder::untrained("cpu", 0, threads);
  const double t_dce = per_call_s([&] { dce->encode(images.data(), kBatch, latents.data()); });
  auto paper = apnav::learning::DceEncoder::untrained("paper", 0, threads);
  const double t_paper = per_call_s([&] { paper->encode(images.data(), kBatch, latents.data()); });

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
  const double t_pool = per_call_s([&] { pooled->encode(ptrs, latents); });
  std::printf("dce_encoder_per_image_batch32_%dthreads: %.3f ms vs %.3f ms (pooled placeholder) = %.1fx the cost\n", threads,
              1e3 * t_dce / kBatch, 1e3 * t_pool / kBatch, t_dce / t_pool);
  std::printf("dce_encoder_paper_270x480_per_image_batch32_%dthreads: %.3f ms = %.1fx the CPU default\n", threads,
              1e3 * t_paper / kBatch, t_paper / t_dce);
  return 0;
}
