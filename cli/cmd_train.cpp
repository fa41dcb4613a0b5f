// apnav train: learn a policy for a scenario (APPO / PPO, optional DAgger warm start). The run
// directory holds everything needed to follow, resume and reuse the run (docs/LEARNING.md).
#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "apnav/config/compose.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "cli.hpp"
#ifdef APNAV_WITH_TORCH
#include "apnav/learning/train.hpp"
#endif

namespace apnav::cli {

void add_train_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("train", "train a policy for a scenario (APPO or PPO, optional DAgger warm start)");
#ifdef APNAV_WITH_TORCH
  struct Opts {
    std::string scenario, config, out, init;
    std::vector<std::string> sets, train_sets;
    bool resume = false;
    int iterations = -1;
    int snapshots = 0;
    int profile_learn = 0;
    bool quiet = false;
    bool print_settings = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("scenario", o->scenario, "scenario YAML file")->required();
  cmd->add_option("--out", o->out, "run directory (metrics, curves, checkpoints, policy.pt); required unless --print-settings");
  cmd->add_option("--config", o->config, "training settings YAML (configs/train/*.yaml; default: built-in defaults)");
  cmd->add_option("--set", o->sets, "override a scenario value: KEY.PATH=VALUE (repeatable)");
  cmd->add_option("-t,--train-set", o->train_sets, "override a training setting: KEY.PATH=VALUE (repeatable)");
  cmd->add_flag("--resume", o->resume, "continue the run in --out from its latest checkpoint");
  cmd->add_option("--init", o->init,
                  "start a new run from this policy's or checkpoint's network (fine-tuning; the optimiser starts fresh)");
  cmd->add_option("--iterations", o->iterations, "stop after this many iterations in this call (the run can be resumed)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_option("--snapshots", o->snapshots,
                  "every N iterations keep the policy as RUN/snapshots/policy_<iteration>.pt (for scripts/snapshot_curve.sh)")
      ->check(CLI::Range(0, 100000000));
  cmd->add_option("--profile-learn", o->profile_learn,
                  "record LibTorch's operators while iteration N learns into RUN/learner_profile_N.json (Chrome's trace "
                  "format; scripts/learner_profile.py sums it per operator)")
      ->check(CLI::Range(1, 100000000));
  cmd->add_flag("-q,--quiet", o->quiet, "no progress line");
  cmd->add_flag("--print-settings", o->print_settings,
                "print the resolved training settings (defaults, --config and -t applied) as YAML and exit");
  cmd->callback([o, &g] {
    learning::TrainRequest req;
    config::Node tree = o->config.empty() ? config::Node::map() : config::load_composed(o->config);
    for (const auto& s : o->train_sets) config::apply_override(tree, s, "-t");
    config::Reader::parse(tree, req.settings, "train");
    if (o->print_settings) {
      std::cout << config::to_yaml(config::Writer::write(req.settings));
      return;
    }
    if (o->out.empty()) throw ConfigError("train: --out is required (the run directory)");
    auto comm = job_communicator();  // under mpirun: data-parallel over the ranks
    req.comm = comm.get();
    auto registry = make_registry(g);
    // The training config's scenario overrides, then the command line's (which win).
    std::vector<std::string> files;
    config::Node scenario_tree = config::load_scenario_tree(o->scenario, {}, &files);
    const std::string from_config = (o->config.empty() ? std::string("train") : o->config) + ": scenario_overrides:";
    for (const auto& s : req.settings.scenario_overrides) config::apply_override(scenario_tree, s, from_config);
    for (const auto& s : o->sets) config::apply_override(scenario_tree, s);
    Scenario scenario = Scenario::from_tree(scenario_tree, *registry, std::move(files));
    if (scenario.spec().robot.empty()) throw ConfigError(o->scenario + ": robot: no robot URDF given");
    RobotModel robot = RobotModel::load(scenario.spec().robot);
    req.scenario = &scenario;
    req.robot = &robot;
    req.registry = registry.get();
    req.scenario_file = o->scenario;
    req.out = o->out;
    req.resume = o->resume;
    req.init = o->init;
    if (o->resume && !o->init.empty())
      std::cerr << "apnav train: --init " << o->init << " is not used: --resume continues from the run's checkpoint\n";
    req.max_iterations = o->iterations;
    req.progress = !o->quiet;
    req.snapshot_every = o->snapshots;
    req.profile_learn_iteration = o->profile_learn;
    const auto t0 = std::chrono::steady_clock::now();
    learning::TrainResult r;
    run_on_ranks(*comm, [&] { r = learning::train_policy(req); });
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!comm->is_root()) return;
    std::cout << fmt::format("{} iterations, {} env steps ({:.1f} s in this call); best success over a window {:.1f} %\n"
                             "policy: {}\n",
                             r.iterations, r.env_steps, sec, 100.0 * std::max(0.0, r.best_success), r.policy.string());
  });
#else
  (void)g;
  cmd->allow_extras();
  cmd->callback([] { throw Error("this apnav was built without LibTorch (install libtorch-dev and rebuild)"); });
#endif
}

}  // namespace apnav::cli
