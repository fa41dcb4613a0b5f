// Simulation throughput: control steps per second on one core (10 physics substeps each, Lee
// controller, quadrotor dynamics), against the same step with collision tests off (the baseline in
// the same run). Run: build/bin/bench_sim   (see docs/PERFORMANCE.md)
#include <benchmark/benchmark.h>

#include "apnav/config/yaml.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/rng.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/vec_env.hpp"

namespace {

apnav::PluginRegistry& registry() {
  static apnav::PluginRegistry r(apnav::PluginRegistry::default_search_path());
  return r;
}

const apnav::RobotModel& robot() {
  static apnav::RobotModel r = apnav::RobotModel::load(APNAV_SOURCE_DIR "/robots/apnav_quadrotor.urdf");
  return r;
}

apnav::Scenario scenario(int obstacles) {
  const std::string yaml = "name: bench\nseed: 1\nrobot: " APNAV_SOURCE_DIR "/robots/apnav_quadrotor.urdf\n"
                           "env: {num_envs: 64, threads: 1, episode_timeout_s: 10}\n"
                           "world: {plugin: apnav.world.corridor, num_obstacles: " + std::to_string(obstacles) + "}\n"
                           "dynamics: {plugin: apnav.dynamics.quadrotor}\n"
                           "controller: {plugin: apnav.controller.lee_velocity}\n"
                           "action_filters: {scale: {plugin: apnav.action_filter.scale}}\n";
  return apnav::Scenario::from_tree(apnav::config::parse_yaml(yaml, "bench.yaml"), registry());
}

// Gentle random actions (held for 10 steps) so episodes last and reset costs stay realistic.
void run(benchmark::State& state, int obstacles, bool collisions) {
  auto s = scenario(obstacles);
  apnav::VecEnv::Options o;
  o.check_collisions = collisions;
  o.threads = 1;
  apnav::VecEnv env(s, robot(), o);
  std::vector<float> a(static_cast<std::size_t>(env.num_envs()) * 6);
  apnav::Rng rng(7);
  std::int64_t steps = 0, crashes = 0;
  for (auto _ : state) {
    if (steps % 10 == 0)
      for (auto& x : a) x = static_cast<float>(rng.uniform(-0.5, 0.5));
    env.step(a);
    for (const auto& r : env.finished()) crashes += r.outcome == apnav::Outcome::kCrash;
    ++steps;
  }
  state.SetItemsProcessed(steps * env.num_envs());
  state.counters["control_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps * env.num_envs()), benchmark::Counter::kIsRate);
  state.counters["crashes"] = static_cast<double>(crashes);
}

void BM_ControlStep_Corridor30_Collisions(benchmark::State& s) { run(s, 30, true); }
void BM_ControlStep_Corridor30_NoCollisions(benchmark::State& s) { run(s, 30, false); }
void BM_ControlStep_Corridor0_Collisions(benchmark::State& s) { run(s, 0, true); }

}  // namespace

BENCHMARK(BM_ControlStep_Corridor30_NoCollisions)->MinTime(2.0);
BENCHMARK(BM_ControlStep_Corridor30_Collisions)->MinTime(2.0);
BENCHMARK(BM_ControlStep_Corridor0_Collisions)->MinTime(2.0);
BENCHMARK_MAIN();
