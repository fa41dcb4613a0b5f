// Training throughput on this machine: where an env step's time goes (physics, render, local map,
// ground truth, depth encoder, policy inference, learner) and end-to-end env steps/s of `apnav
// train` for the CPU default and for the paper's architecture, PPO and APPO, in the same run.
// Run: build/bin/bench_train [SCENARIO] [--fast-only | --mpi-only | --rates-only | --paper-only | --steps-only]
// (default: configs/variants/active_grid_nt.yaml; --fast-only: the fast setup's lines alone, two
// minutes instead of seven; --help says what each prints). The MPI lines run the `apnav` beside it.
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apnav/learning/actor_critic.hpp"
#include "apnav/learning/dce_dataset.hpp"
#include "apnav/learning/dce_encoder.hpp"
#include "apnav/learning/dce_train.hpp"
#include "apnav/learning/network_rates.hpp"
#include "apnav/learning/train.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/vec_env.hpp"
#include "apnav/thread_pool.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Counting heap allocations of 64 KiB and more: this executable's malloc family interposes glibc's
// for every library (LibTorch included) and forwards to it.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_large{0};
inline void note(std::size_t n) {
  if (n >= 64 * 1024 && g_counting.load(std::memory_order_relaxed)) g_large.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace
extern "C" {
void* malloc(std::size_t n) {
  note(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note(a * b);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note(n);
  return __libc_realloc(p, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note(n);
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
void* memalign(std::size_t align, std::size_t n) {
  note(n);
  return __libc_memalign(align, n);
}
}

namespace {

constexpr int kEnvs = 32;

/// kEnvs envs of the scenario with `sets`, on one thread, reset.
struct OneCoreEnv {
  apnav::Scenario scenario;
  apnav::VecEnv env;
  OneCoreEnv(const fs::path& file, const std::vector<std::string>& sets, apnav::PluginRegistry& reg,
             const apnav::RobotModel& robot, bool training = false)
      : scenario(apnav::Scenario::load(file, sets, reg)), env(scenario, robot, options(training)) {
    env.reset();
  }
  /// `training`: as apnav train runs it, without the maps nothing it learns from reads.
  static apnav::VecEnv::Options options(bool training) {
    apnav::VecEnv::Options o;
    o.num_envs = kEnvs;
    o.threads = 1;
    o.skip_unread_mappers = training;
    return o;
  }
};

/// ms of one core per env step for the scenario with `sets`, stepping random actions on one thread.
double env_step_ms(const fs::path& file, const std::vector<std::string>& sets, apnav::PluginRegistry& reg,
                   const apnav::RobotModel& robot, int steps = 40, double* large_allocations_per_step = nullptr,
                   bool training = false) {
  OneCoreEnv fixture(file, sets, reg, robot, training);
  apnav::VecEnv& env = fixture.env;
  std::vector<float> a(static_cast<std::size_t>(kEnvs) * 6, 0.0f);
  for (std::size_t i = 0; i < a.size(); i += 6) a[i] = 0.5f;
  for (int s = 0; s < 5; ++s) {
    env.step(a);
    (void)env.observations();
  }
  const long large_before = g_large.load();
  g_counting = true;
  const auto t0 = Clock::now();
  for (int s = 0; s < steps; ++s) {
    env.step(a);
    (void)env.observations();  // the observation (encoder, grid) is part of a step
  }
  const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count() / (steps * kEnvs);
  g_counting = false;
  if (large_allocations_per_step) *large_allocations_per_step = static_cast<double>(g_large.load() - large_before) / steps;
  return ms;
}

/// The scenario's env step stage by stage, each stage added to the one before: physics, control
/// and rewards; the depth render and encoder; the local map and grid; the ground truth and n_t.
struct StageCosts {
  double physics = 0, render = 0, local = 0, full = 0;
};
StageCosts stage_costs(const fs::path& file, const std::vector<std::string>& base, apnav::PluginRegistry& reg,
                       const apnav::RobotModel& robot, int physics_steps, int steps, bool training) {
  auto with = [&](std::vector<std::string> extra, int n) {
    std::vector<std::string> v = base;
    v.insert(v.end(), extra.begin(), extra.end());
    return env_step_ms(file, v, reg, robot, n, nullptr, training);
  };
  StageCosts c;
  c.physics = with({"sensors=~", "encoder=~", "mapping=~", "rewards.proximity=~", "rewards.info_gain=~", "observation.grid=false"},
                   physics_steps);
  c.render = with({"mapping=~", "rewards.proximity=~", "rewards.info_gain=~", "observation.grid=false"}, steps);
  c.local = with({"mapping.ground_truth=~", "rewards.info_gain=~"}, steps);
  c.full = with({}, steps);
  return c;
}

struct EndToEnd {
  double steps_per_s = 0, collect_s = 0, learn_s = 0;
};

/// Mean over iterations 2 .. iterations-1 (the first includes start-up, the last collects nothing).
EndToEnd train_rate(const fs::path& file, const std::vector<std::string>& sets, apnav::PluginRegistry& reg,
                    const apnav::RobotModel& robot, apnav::learning::TrainSettings s, const fs::path& out,
                    int iterations = 4) {
  auto sc = apnav::Scenario::load(file, sets, reg);
  fs::remove_all(out);
  apnav::learning::TrainRequest req;
  req.scenario = &sc;
  req.robot = &robot;
  req.registry = &reg;
  req.settings = s;
  req.out = out;
  req.max_iterations = iterations;
  req.progress = false;
  EndToEnd e;
  int n = 0;
  req.on_iteration = [&](const apnav::learning::IterationMetrics& m) {
    if (m.iteration == 1 || m.iteration == iterations) return;
    e.steps_per_s += m.env_steps_per_s;
    e.collect_s += m.collect_s;
    e.learn_s += m.learn_s;
    ++n;
  };
  apnav::learning::train_policy(req);
  // Stage times per 2,048 env steps, whatever the iteration's size.
  const double per_2048 = 2048.0 / (static_cast<double>(s.num_envs) * s.rollout);
  e.steps_per_s /= n;
  e.collect_s *= per_2048 / n;
  e.learn_s *= per_2048 / n;
  return e;
}

/// The `apnav` beside this binary (a copied build measures its own), else the one it was built with.
std::string apnav_cli() {
  std::error_code ec;
  const fs::path beside = fs::read_symlink("/proc/self/exe", ec).parent_path() / "apnav";
  return !ec && fs::is_regular_file(beside, ec) ? beside.string() : std::string(APNAV_CLI);
}

/// `mpirun -np RANKS apnav train` of the fast recipe with large batches (128 envs in all, split over
/// the ranks: the same global batch), 10 iterations; mean over iterations 2-9 from metrics.csv.
/// `train` replaces the recipe (its -t settings on the built-in defaults) and `envs` the global batch.
EndToEnd mpi_rate(int ranks, const fs::path& scenario, const std::vector<std::string>& sets, const fs::path& out,
                  const std::vector<std::string>& train = {}, int envs = 128) {
  fs::remove_all(out);
  std::string cmd = "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader "
                    "OMPI_MCA_btl_vader_single_copy_mechanism=none mpirun --bind-to none -np " +
                    std::to_string(ranks) + " " + apnav_cli() + " train " + scenario.string() + " --set 'policy=~'";
  for (const auto& x : sets) cmd += " --set '" + x + "'";
  if (train.empty()) cmd += " --config " + std::string(APNAV_SOURCE_DIR) + "/configs/train/active_grid_nt_fast_large_batch.yaml";
  for (const auto& t : train) cmd += " -t '" + t + "'";
  cmd += " -t num_envs=" + std::to_string(envs / ranks) + " -t warm_start.iterations=0 -t checkpoint_every=1000 --iterations 10 -q --out " +
         out.string() + " > " + (out.string() + ".log") + " 2>&1";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("mpirun failed: " + cmd + " (see " + out.string() + ".log)");
  std::ifstream in(out / "metrics.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) header.push_back(c);
  }
  auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  EndToEnd e;
  int n = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    const int it = std::stoi(f[0]);
    if (it == 1 || it == 10) continue;
    e.steps_per_s += std::stod(f[column("env_steps_per_s")]);
    e.collect_s += std::stod(f[column("collect_s")]);
    e.learn_s += std::stod(f[column("learn_s")]);
    ++n;
  }
  if (n == 0) throw std::runtime_error(out.string() + "/metrics.csv: no iterations to measure");
  const double per_2048 = 2048.0 / (static_cast<double>(envs) / ranks * 32);  // rank 0's stage times, per 2,048 of its steps
  e.steps_per_s /= n;
  e.collect_s *= per_2048 / n;
  e.learn_s *= per_2048 / n;
  return e;
}

}  // namespace

int run(int argc, char** argv);

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a bad scenario, a missing plugin: one message, not an abort
    std::fprintf(stderr, "bench_train: error: %s\n", e.what());
    return 1;
  }
}

int run(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  const fs::path src = APNAV_SOURCE_DIR;
  fs::path file = src / "configs/variants/active_grid_nt.yaml";
  bool fast_only = false, mpi_only = false, rates_only = false, paper_only = false, steps_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf("usage: bench_train [SCENARIO] [--fast-only] [--mpi-only]\n"
                  "  SCENARIO     scenario to measure (default configs/variants/active_grid_nt.yaml)\n"
                  "  --fast-only  the fast setup's lines alone (about two minutes instead of seven)\n"
                  "  --mpi-only   the fast recipe under mpirun with 1 and 2 ranks alone\n"
                  "  --rates-only the networks' arithmetic rates against the GEMM rate alone\n"
                  "  --paper-only the paper architecture end to end alone, with all rays, one per endpoint voxel, and that with the DCE in bfloat16\n"
                  "              and in int8 (and int8 with free space by projection)\n"
                  "  --steps-only the fast setup's env step costs alone (seconds: for comparing two builds in alternation)\n");
      return 0;
    }
    if (arg == "--fast-only") fast_only = true;
    else if (arg == "--mpi-only") mpi_only = true;
    else if (arg == "--rates-only") rates_only = true;
    else if (arg == "--paper-only") paper_only = true;
    else if (arg == "--steps-only") steps_only = true;
    else if (!arg.empty() && arg[0] == '-') throw std::runtime_error("unknown option '" + arg + "' (see --help)");
    else file = arg;
  }
  apnav::PluginRegistry reg(apnav::PluginRegistry::default_search_path());
  auto base = apnav::Scenario::load(file, {}, reg);
  const auto robot = apnav::RobotModel::load(base.spec().robot);
  const fs::path tmp = fs::temp_directory_path() / "apnav_bench_train";
  fs::create_directories(tmp);

  // The fast training setup (configs/shipped/active_grid_nt_fast.yaml): half-resolution camera.
  const std::vector<std::string> fast_sets = {"sensors.depth.width=120", "sensors.depth.height=68",
                                              "mapping.local_map.pixel_stride=1", "mapping.ground_truth.pixel_stride=2",
                                              "mapping.reference_map.pixel_stride=2"};
  // Free space along one ray per endpoint voxel in both maps (configs/train/active_grid_nt_fast_one_ray_per_voxel.yaml).
  const std::vector<std::string> one_ray = {"mapping.local_map.one_ray_per_endpoint_voxel=true",
                                            "mapping.ground_truth.one_ray_per_endpoint_voxel=true"};
  std::vector<std::string> subset_sets = fast_sets;
  subset_sets.insert(subset_sets.end(), one_ray.begin(), one_ray.end());
  // Free space by projection in both maps (configs/train/active_grid_nt_fast_projected.yaml).
  std::vector<std::string> projected_sets = fast_sets;
  for (const char* m : {"local_map", "ground_truth"}) projected_sets.push_back(std::string("mapping.") + m + ".free_space=projection");
  auto mpi_lines = [&] {
    if (std::system("command -v mpirun > /dev/null") != 0) {
      std::printf("data-parallel (mpirun): not measured, mpirun not found (openmpi-bin)\n");
      return;
    }
    for (int ranks : {1, 2}) {
      const auto e = mpi_rate(ranks, file, fast_sets, tmp / ("run_mpi" + std::to_string(ranks)));
      std::printf("data-parallel, mpirun --bind-to none -np %d (fast setup, large batch: 128 envs in all, %d per rank, %d thread%s each): "
                  "%.0f env steps/s (rank 0: collect %.2f s, learn %.2f s per 2048 of its steps)\n",
                  ranks, 128 / ranks, std::max(1, apnav::ThreadPool::hardware_threads() / ranks),
                  apnav::ThreadPool::hardware_threads() / ranks > 1 ? "s" : "", e.steps_per_s, e.collect_s, e.learn_s);
    }
    const auto o = mpi_rate(2, file, subset_sets, tmp / "run_mpi2_subset");
    std::printf("data-parallel, -np 2, the same with one_ray_per_endpoint_voxel in both maps: %.0f env steps/s (rank 0: collect "
                "%.2f s, learn %.2f s per 2048 of its steps)\n", o.steps_per_s, o.collect_s, o.learn_s);
    const auto pr = mpi_rate(2, file, projected_sets, tmp / "run_mpi2_projected");
    std::printf("data-parallel, -np 2, the same with free_space: projection in both maps: %.0f env steps/s (rank 0: collect "
                "%.2f s, learn %.2f s per 2048 of its steps)\n", pr.steps_per_s, pr.collect_s, pr.learn_s);
  };
  auto rate_lines = [] {
    const int threads = apnav::ThreadPool::hardware_threads();
    const auto r = apnav::learning::measure_network_rates(threads);
    auto line = [&](const char* what, const apnav::learning::ArithmeticRate& a) {
      std::printf("  %-66s %7.2f GFLOP in %8.2f ms: %6.1f GFLOP/s = %3.0f %% of the GEMM rate\n", what, a.gflop,
                  1e3 * a.seconds, a.gflops_per_s(), 100 * a.gflops_per_s() / r.sgemm_gflops_per_s);
    };
    std::printf("arithmetic rates, %d threads (exact FLOPs of the convolutions and linear layers; a multiply-add is 2):\n",
                threads);
    std::printf("  sgemm ceiling (LibTorch fp32 mm, 1024^3)                           %6.1f GFLOP/s\n", r.sgemm_gflops_per_s);
    std::printf("  paper DCE encoder: %.3f GFLOP per 270x480 image; 3-D grid encoder + MLP: %.4f GFLOP per sample (forward)\n",
                r.dce_paper_gflop_per_image, r.grid3d_gflop_per_sample);
    line("paper DCE encoder, inference, 32 images", r.dce_paper);
    line("paper DCE encoder in bfloat16, inference, 32 images", r.dce_paper_bf16);
    std::printf("    its latent means against fp32: largest difference %.4f (largest |mean| %.3f)\n", r.dce_paper_bf16_max_error,
                r.dce_paper_latent_scale);
    line("CPU DCE encoder, inference, 32 images (135x240)", r.dce_cpu);
    line("paper 3-D grid encoder + MLP, forward + backward, 512 samples", r.grid3d_train);
    std::printf("  its first max-pooling (3, stride 2, padding 1) of 512 x 8 x 21^3 with indices: LibTorch %.1f ms, apnav's three passes %.1f ms\n",
                1e3 * r.max_pool_torch_s, 1e3 * r.max_pool_apnav_s);
  };
  if (rates_only) {
    rate_lines();
    return 0;
  }
  if (mpi_only) {
    mpi_lines();
    fs::remove_all(tmp);
    return 0;
  }
  apnav::learning::TrainSettings s;
  s.num_envs = 64;
  s.rollout = 32;
  s.checkpoint_every = 1000;
  auto fast_end_to_end = [&] {
    auto f = s;
    f.mode = "ppo";
    f.ppo.epochs = 2;
    // 10 iterations: this VM's speed drifts by 15-20 % over minutes; 8 measured iterations average it.
    const auto e = train_rate(file, fast_sets, reg, robot, f, tmp / "run_fast", 10);
    std::printf("end to end, fast setup (ppo, 64 envs x 32, 4 minibatches, 2 epochs, camera 120x68, pooled depth code, "
                "resnet2d grid, maps at stride 1 / 2): %.0f env steps/s (collect %.2f s, learn %.2f s per 2048 steps)\n",
                e.steps_per_s, e.collect_s, e.learn_s);
    // configs/train/active_grid_nt_fast_large_batch.yaml: the reference's minibatch of 2,048 samples
    // and the reference's grid channels.
    f.num_envs = 128;
    f.ppo.minibatches = 2;
    f.network.grid_channels = {8, 16, 16};
    const auto l = train_rate(file, fast_sets, reg, robot, f, tmp / "run_fast_lb", 10);
    std::printf("end to end, fast setup, large batch (ppo, 128 envs x 32, 2 minibatches of 2048, 2 epochs, grid channels 8/16/16): "
                "%.0f env steps/s "
                "(collect %.2f s, learn %.2f s per 2048 steps)\n",
                l.steps_per_s, l.collect_s, l.learn_s);
    const auto o = train_rate(file, subset_sets, reg, robot, f, tmp / "run_fast_lb_subset", 10);
    std::printf("end to end, the same with one_ray_per_endpoint_voxel in both maps: %.0f env steps/s "
                "(collect %.2f s, learn %.2f s per 2048 steps)\n",
                o.steps_per_s, o.collect_s, o.learn_s);
    const auto pr = train_rate(file, projected_sets, reg, robot, f, tmp / "run_fast_lb_projected", 10);
    std::printf("end to end, the same with free_space: projection in both maps: %.0f env steps/s "
                "(collect %.2f s, learn %.2f s per 2048 steps)\n",
                pr.steps_per_s, pr.collect_s, pr.learn_s);
  };
  // Policy inference alone, one thread, batch 32, and its heap allocations of 64 KiB or more.
  auto inference = [&](const fs::path& policy, const std::vector<std::string>& sets, const char* what, double large_env) {
    OneCoreEnv fixture(file, sets, reg, robot);
    apnav::VecEnv& env = fixture.env;
    apnav::learning::ActorCriticModel model(policy, 1);
    model.configure(kEnvs);
    std::vector<float> a(static_cast<std::size_t>(kEnvs) * 6);
    const auto obs = env.observations();
    model.act(obs, a, true);
    const long before = g_large.load();
    g_counting = true;
    const auto t0 = Clock::now();
    for (int i = 0; i < 50; ++i) model.act(obs, a, true);
    const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - t0).count() / (50 * kEnvs);
    g_counting = false;
    std::printf("  policy inference (%s)      %.3f\n", what, ms);
    std::printf("heap allocations >= 64 KiB per vectorised step of 32 envs in steady state: env %.1f, policy inference %.1f\n",
                large_env, static_cast<double>(g_large.load() - before) / 50);
  };
  double large_env = 0;
  auto step_lines = [&](int steps) {
    std::printf("fast setup: camera 120x68, maps stride 1 / 2: env step %.3f ms of one core; as training runs it "
                "(the authors' map, read by nothing it learns from, left out) %.3f ms\n",
                env_step_ms(file, fast_sets, reg, robot, steps, &large_env),
                env_step_ms(file, fast_sets, reg, robot, steps, nullptr, true));
    std::printf("  as training runs it with one_ray_per_endpoint_voxel in both maps %.3f ms\n",
                env_step_ms(file, subset_sets, reg, robot, steps, nullptr, true));
    std::printf("  as training runs it with free_space: projection in both maps %.3f ms\n",
                env_step_ms(file, projected_sets, reg, robot, steps, nullptr, true));
  };
  if (steps_only) {
    step_lines(160);  // 5,120 env steps a line: the VM's drift within a line averages out
    // The same setup stage by stage, as training runs it.
    const auto c = stage_costs(file, subset_sets, reg, robot, 160, 160, true);
    std::printf("  by stage, one ray per endpoint voxel, as training runs it: physics + control + rewards %.3f, + depth render "
                "and pooled code %.3f (%.3f), + local map and grid %.3f (%.3f), + ground truth and n_t %.3f (%.3f) ms\n",
                c.physics, c.render, c.render - c.physics, c.local, c.local - c.render, c.full, c.full - c.local);
    const auto pc = stage_costs(file, projected_sets, reg, robot, 160, 160, true);
    std::printf("  by stage, free space by projection, as training runs it: physics + control + rewards %.3f, + depth render "
                "and pooled code %.3f (%.3f), + local map and grid %.3f (%.3f), + ground truth and n_t %.3f (%.3f) ms\n",
                pc.physics, pc.render, pc.render - pc.physics, pc.local, pc.local - pc.render, pc.full, pc.full - pc.local);
    fs::remove_all(tmp);
    return 0;
  }
  if (fast_only) {
    step_lines(40);
    fast_end_to_end();
    mpi_lines();
    inference(tmp / "run_fast_lb/policy.pt", fast_sets, "the shipped recipe's network, grid 8/16/16, batch 32", large_env);
    std::printf("threads: %d (envs and LibTorch together never exceed the cores)\n", apnav::ThreadPool::hardware_threads());
    fs::remove_all(tmp);
    return 0;
  }

  // DCE weights of both architectures (untrained: the cost does not depend on the values).
  {
    apnav::DceDatasetOptions d;
    d.camera = "sensors.depth";
    d.images = 8;
    d.images_per_world = 8;
    d.voxel = 0.2;
    d.out = tmp / "dce_data";
    fs::remove_all(d.out);
    apnav::write_dce_dataset(base, robot, reg, d);
    for (const char* arch : {"cpu", "paper"}) {
      apnav::learning::DceTrainOptions t;
      t.data = d.out;
      t.out = tmp / (std::string("dce_") + arch);
      fs::remove_all(t.out);
      t.epochs = 0;
      t.architecture = arch;
      t.held_out = 0.25;
      apnav::learning::train_dce(t);
    }
  }
  const std::string dce_cpu = "encoder={plugin: apnav.encoder.dce, weights: " + (tmp / "dce_cpu/dce_vae.pt").string() + "}";
  const std::string dce_paper = "encoder={plugin: apnav.encoder.dce, weights: " + (tmp / "dce_paper/dce_vae.pt").string() + "}";
  const std::vector<std::string> stride2 = {"mapping.local_map.pixel_stride=2", "mapping.ground_truth.pixel_stride=2"};
  // The paper's architecture: the 270 x 480 DCE, the 3-D ResNet grid encoder with max-pool, PPO.
  auto paper_line = [&](const std::vector<std::string>& sets, const char* maps, const char* run) {
    auto p = s;
    p.mode = "ppo";
    p.network.grid_encoder = "resnet3d";
    p.network.grid_channels = {8, 16, 16};
    p.network.grid_downsample = "maxpool";
    std::vector<std::string> with_encoder{dce_paper};  // first: `sets` may set the encoder's keys
    with_encoder.insert(with_encoder.end(), sets.begin(), sets.end());
    const auto e = train_rate(file, with_encoder, reg, robot, p, tmp / run);
    std::printf("end to end, paper architecture (ppo, DCE 270x480, 3-D ResNet with max-pool, %s): %.0f env steps/s "
                "(collect %.2f s, learn %.2f s per 2048 steps)\n",
                maps, e.steps_per_s, e.collect_s, e.learn_s);
  };
  if (paper_only) {
    paper_line({}, "pixel stride 1", "run_paper");
    paper_line(one_ray, "pixel stride 1, one ray per endpoint voxel", "run_paper_subset");
    if (apnav::learning::cpu_has_bfloat16()) {
      auto bf16 = one_ray;
      bf16.push_back("encoder.precision=bfloat16");
      paper_line(bf16, "pixel stride 1, one ray per endpoint voxel, the DCE in bfloat16", "run_paper_bf16");
    }
    if (apnav::learning::int8_inference_available()) {
      auto int8 = one_ray;
      int8.push_back("encoder.precision=int8");
      paper_line(int8, "pixel stride 1, one ray per endpoint voxel, the DCE in int8", "run_paper_int8");
      std::vector<std::string> projected{"encoder.precision=int8"};
      for (const char* m : {"local_map", "ground_truth"}) projected.push_back(std::string("mapping.") + m + ".free_space=projection");
      paper_line(projected, "pixel stride 1, free space by projection, the DCE in int8", "run_paper_int8_projected");
      // The same as two data-parallel ranks of 32 envs (the same global batch): each rank on one
      // thread, which suits the thin 3-D convolutions better than one process's two.
      if (std::system("command -v mpirun > /dev/null") == 0) {
        projected.insert(projected.begin(), dce_paper);
        const std::vector<std::string> paper{"mode=ppo", "network.grid_encoder=resnet3d", "network.grid_channels=[8, 16, 16]",
                                             "network.grid_downsample=maxpool", "rollout=32"};
        const auto e = mpi_rate(2, file, projected, tmp / "run_paper_int8_projected_mpi2", paper, 64);
        std::printf("end to end, paper architecture as above (free space by projection, the DCE in int8), mpirun -np 2 "
                    "(32 envs each): %.0f env steps/s (rank 0: collect %.2f s, learn %.2f s per 2048 of its steps)\n",
                    e.steps_per_s, e.collect_s, e.learn_s);
      }
    }
    fs::remove_all(tmp);
    return 0;
  }

  // Stage costs by difference, one core, 32 envs.
  const auto [physics, render, local, full] = stage_costs(file, {}, reg, robot, 200, 40, false);
  large_env = 0;
  const double full_s2 = env_step_ms(file, stride2, reg, robot, 40, &large_env);
  std::vector<std::string> dce_sets = stride2;
  dce_sets.push_back(dce_cpu);
  const double with_dce = env_step_ms(file, dce_sets, reg, robot);
  const double with_dce_paper = env_step_ms(file, {dce_paper}, reg, robot, 20);
  std::printf("env step cost, ms of one core per env step (32 envs, 1 thread, pooled placeholder encoder unless said):\n");
  std::printf("  physics + control + rewards (no sensors)        %.3f\n", physics);
  std::printf("  + depth render                                  %.3f  (render %.3f)\n", render, render - physics);
  std::printf("  + local map + grid                              %.3f  (map %.3f)\n", local, local - render);
  std::printf("  + ground truth (the whole variant)              %.3f  (ground truth %.3f)\n", full, full - local);
  std::printf("  the same with pixel_stride 2 in both maps       %.3f  (the shipped policy's setup)\n", full_s2);
  std::printf("  + DCE CPU default (stride 2: training setup)    %.3f  (encoder %.3f)\n", with_dce, with_dce - full_s2);
  std::printf("  paper DCE 270x480, stride 1                     %.3f  (encoder %.3f)\n", with_dce_paper, with_dce_paper - full);
  const double fast = env_step_ms(file, fast_sets, reg, robot, 40);
  std::printf("  fast setup: camera 120x68, maps stride 1 / 2   %.3f\n", fast);
  std::printf("  the same as training runs it (unread maps out)  %.3f\n", env_step_ms(file, fast_sets, reg, robot, 40, nullptr, true));

  // End to end: collect + learn, every core.
  const std::vector<std::string> cpu_sets = stride2;  // the shipped policy's setup: pooled encoder
  for (const char* mode : {"appo", "ppo"}) {
    s.mode = mode;
    const auto e = train_rate(file, cpu_sets, reg, robot, s, tmp / "run_cpu");
    std::printf("end to end, shipped setup (%s, 64 envs x 32 steps, pooled depth code, resnet2d grid, pixel stride 2): "
                "%.0f env steps/s (collect %.2f s, learn %.2f s per 2048 steps)\n",
                mode, e.steps_per_s, e.collect_s, e.learn_s);
  }
  fast_end_to_end();
  mpi_lines();
  {
    s.mode = "ppo";
    const auto e = train_rate(file, dce_sets, reg, robot, s, tmp / "run_dce");
    std::printf("end to end, CPU default with the DCE (ppo, DCE cpu, resnet2d grid, pixel stride 2): %.0f env steps/s "
                "(collect %.2f s, learn %.2f s per 2048 steps)\n",
                e.steps_per_s, e.collect_s, e.learn_s);
  }
  inference(tmp / "run_cpu/policy.pt", cpu_sets, "resnet2d grid 16/32/32, batch 32", large_env);
  rate_lines();
  paper_line({}, "pixel stride 1", "run_paper");
  std::printf("threads: %d (envs and LibTorch together never exceed the cores)\n", apnav::ThreadPool::hardware_threads());
  fs::remove_all(tmp);
  return 0;
}
