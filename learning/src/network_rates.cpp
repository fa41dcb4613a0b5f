#include "apnav/learning/network_rates.hpp"

#include "apnav/stopwatch.hpp"

#include "compute_threads.hpp"
#include "flop_count.hpp"
#include "max_pool3d.hpp"

namespace apnav::learning {

NetworkRates measure_network_rates(int threads) {
  set_compute_threads(threads);
  torch::manual_seed(0);
  NetworkRates r;
  {
    constexpr int n = 1024;
    auto a = torch::randn({n, n}), b = torch::randn({n, n}), c = torch::empty({n, n});
    const double t = seconds_per_call([&] { torch::mm_out(c, a, b); }, 1.5);
    r.sgemm_gflops_per_s = 2.0 * n * n * n / t * 1e-9;
  }
  constexpr int kImages = 32;
  auto images = torch::rand({kImages, 1, 135, 240});
  for (auto [arch, out] : {std::pair{DceArchitecture::kPaper, &r.dce_paper}, std::pair{DceArchitecture::kCpu, &r.dce_cpu}}) {
    auto vae = make_vae(arch, 64);
    vae->eval();
    torch::NoGradGuard ng;
    const double per_image = flops::dce_encoder(*vae);
    if (arch == DceArchitecture::kPaper) r.dce_paper_gflop_per_image = per_image * 1e-9;
    out->gflop = per_image * kImages * 1e-9;
    out->seconds = seconds_per_call([&] { (void)vae->encode(images); }, 1.5);
    if (arch == DceArchitecture::kPaper) {
      // The frozen encoder in bfloat16 (oneDNN's AVX-512 BF16 kernels where the CPU has them),
      // checked against fp32 on the same images.
      const auto reference = vae->encode(images).first;
      vae->to(torch::kBFloat16);
      auto half = images.to(torch::kBFloat16);
      r.dce_paper_bf16.gflop = out->gflop;
      r.dce_paper_bf16.seconds = seconds_per_call([&] { (void)vae->encode(half); }, 1.5);
      const auto mu = vae->encode(half).first.to(torch::kFloat);
      r.dce_paper_bf16_max_error = (mu - reference).abs().max().item<double>();
      r.dce_paper_latent_scale = reference.abs().max().item<double>();
    }
  }
  {
    ActorCriticShape s;
    s.state_dim = 17;
    s.grid_side = 21;
    s.grid_channels = {8, 16, 16};
    s.blocks = 2;
    s.strided = false;  // the reference's max-pool
    s.planar = false;
    ActorCriticNet net(s);
    constexpr int kBatch = 512;  // one minibatch of bench_train's paper line: 16 envs x 32 steps
    auto state = torch::randn({kBatch, s.state_dim});
    auto grid = torch::randint(0, 3, {kBatch, s.grid_side * s.grid_side * s.grid_side}).to(torch::kUInt8);
    double first = 0;
    double forward = flops::grid_encoder(*net, &first);
    for (const auto& l : net->mlp) forward += flops::linear(l);
    r.grid3d_gflop_per_sample = forward * 1e-9;
    // Backward: the weight gradient of every layer and the input gradient of all but the first.
    r.grid3d_train.gflop = (3.0 * forward - first) * kBatch * 1e-9;
    r.grid3d_train.seconds = seconds_per_call(
        [&] {
          net->zero_grad();
          net->features(state, grid).sum().backward();
        },
        1.5);
    const auto pooled = torch::randn({kBatch, s.grid_channels[0], s.grid_side, s.grid_side, s.grid_side});
    r.max_pool_torch_s = seconds_per_call([&] { (void)torch::max_pool3d_with_indices(pooled, 3, 2, 1); }, 1.0);
    r.max_pool_apnav_s = seconds_per_call([&] { (void)max_pool3d_with_indices(pooled, 3, 2, 1); }, 1.0);
  }
  return r;
}

}  // namespace apnav::learning
