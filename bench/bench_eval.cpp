// Evaluation throughput: episodes per second of the privileged expert in the 30-obstacle corridor
// (the base scenario, full perception pipeline), on 2 threads against 1 thread measured in the same
// run. Prints "<name>: <ours> vs <baseline> = <ratio>x". Run: build/bin/bench_eval [episodes]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "apnav/eval/evaluation.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/thread_pool.hpp"

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 32;
  apnav::PluginRegistry reg(apnav::PluginRegistry::default_search_path());
  auto rate = [&](int threads) {
    apnav::eval::Options o;
    apnav::eval::Grid grid;
    grid.scenarios = {APNAV_SOURCE_DIR "/configs/base.yaml"};
    grid.policies = {"expert"};
    grid.sweep = {"world.num_obstacles", {"30"}, "obstacles"};
    o.cells = apnav::eval::make_cells(grid, reg);
    o.episodes = episodes;
    o.seed = 1;
    o.threads = threads;
    o.envs = 16;
    o.pictures = 0;
    o.out = std::filesystem::temp_directory_path() / ("apnav_bench_eval_" + std::to_string(threads) + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(o.out);
    const auto t0 = std::chrono::steady_clock::now();
    const auto n = apnav::eval::run(o, reg);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::filesystem::remove_all(o.out);
    return static_cast<double>(n) / s;
  };
  const int cores = apnav::ThreadPool::hardware_threads();
  const double one = rate(1);
  const double all = rate(cores);
  std::printf("expert_episodes_per_s_30_obstacles_%d_threads: %.2f episodes/s vs %.2f episodes/s on 1 thread = %.2fx\n",
              cores, all, one, all / one);
  return 0;
}
