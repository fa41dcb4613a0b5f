// Training the actor-critic: APPO (collection and learning overlapped, policy lag bounded to one
// update) or synchronous PPO, optionally warm-started by DAgger from the privileged expert.
// Settings are a typed config (configs/train/*.yaml, `--set train.KEY=VALUE`); their defaults are
// the reference's hyperparameters (reference doc section 7.1) where the reference has one.
// LibTorch stays behind this header.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "apnav/communicator.hpp"
#include "apnav/config/archive.hpp"

namespace apnav {
class Scenario;
class RobotModel;
class PluginRegistry;
}  // namespace apnav

namespace apnav::learning {

struct NetworkSettings {
  std::string grid_encoder = "resnet2d";
  std::vector<int> grid_channels{16, 32, 32};
  int grid_blocks = 2;
  std::string grid_downsample = "strided";
  std::vector<int> mlp{256, 128, 64};
  int gru = 64;
  std::string critic = "shared";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("grid_encoder", grid_encoder,
      "resnet2d: IMPALA ResNet over the grid's x-y plane with its 21 z-slices as channels (CPU default: "
      "the learner is ~10x faster than with 3-D convolutions, bench_train); resnet3d: the reference's 3-D IMPALA ResNet",
      one_of({"resnet2d", "resnet3d"}));
    a("grid_channels", grid_channels, "channels of the grid encoder's stages (the reference, 3-D: 8, 16, 16)");
    a("grid_blocks", grid_blocks, "residual blocks per stage (the reference: 2)", between(0, 16));
    a("grid_downsample", grid_downsample,
      "resnet3d only. strided: one stride-2 convolution per stage (same sizes, no full-resolution convolution); maxpool: convolution "
      "+ max-pool 3 s2 (the reference)",
      one_of({"strided", "maxpool"}));
    a("mlp", mlp, "widths of the ELU layers before the GRU (the reference: 256, 128, 64)");
    a("gru", gru, "GRU hidden size (the reference: 64)", between(1, 4096));
    a("critic", critic,
      "shared: the value head reads the GRU's output only (the reference); privileged: it also reads ground truth "
      "(clearance along 33 rays and the speed, sim/critic_features.hpp) through one ELU layer, an asymmetric "
      "actor-critic: the actor, and so a deployed policy, never sees it",
      one_of({"shared", "privileged"}));
  }
  [[nodiscard]] std::string validate() const {
    if (mlp.empty()) return "mlp: needs at least one layer";
    for (int w : mlp)
      if (w < 1) return "mlp: widths must be >= 1";
    for (int c : grid_channels)
      if (c < 1) return "grid_channels: channels must be >= 1";
    if (grid_channels.empty()) return "grid_channels: needs at least one stage";
    return {};
  }
};

struct PpoSettings {
  double gamma = 0.98;
  double gae_lambda = 0.95;
  double clip_ratio = 0.2;          ///< ratio clipped to [1/(1+c), 1+c] (Sample Factory's unbiased clip)
  double value_clip = 1.0;
  double value_loss_coeff = 2.0;
  double kl_loss_coeff = 0.1;
  double entropy_coeff = 0.0;
  double min_action_std = 0.0;      ///< 0: none (the reference)
  double max_grad_norm = 1.0;
  double learning_rate = 1e-4;
  double lr_min = 1e-6;
  double lr_max = 1e-2;
  double kl_target = 0.016;         ///< KL-adaptive rule: > 2x -> lr / 1.5, < 0.5x -> lr x 1.5
  std::string lr_schedule = "kl_adaptive";
  double adam_eps = 1e-6;
  int epochs = 4;
  int minibatches = 4;              ///< per epoch, each a set of whole env sequences
  double reward_scale = 0.1;
  double reward_clip = 1000.0;
  bool normalize_returns = true;
  bool value_bootstrap = true;      ///< the ends `bootstrap` names add gamma * V(s) to the last reward
  /// Which episode ends add gamma * V(s) (with value_bootstrap): "time_limit", "time_limit_and_arrival", "goal"
  std::string bootstrap = "time_limit";
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("gamma", gamma, "discount", between(0.0, 1.0));
    a("gae_lambda", gae_lambda, "GAE lambda", between(0.0, 1.0));
    a("clip_ratio", clip_ratio, "PPO ratio clip c: [1/(1+c), 1+c]", greater_than(0.0));
    a("value_clip", value_clip, "value clipping around the behaviour value (normalised units)", greater_than(0.0));
    a("value_loss_coeff", value_loss_coeff, "weight of the value loss", at_least(0.0));
    a("kl_loss_coeff", kl_loss_coeff, "weight of the KL(behaviour || new) penalty", at_least(0.0));
    a("entropy_coeff", entropy_coeff, "weight of the entropy bonus", at_least(0.0));
    a("min_action_std", min_action_std,
      "floor of the action std in collection and loss, for exploration (0: none); not applied at deployment",
      between(0.0, 10.0));
    a("max_grad_norm", max_grad_norm, "gradient clipping (global L2 norm)", greater_than(0.0));
    a("learning_rate", learning_rate, "Adam learning rate (initial)", greater_than(0.0));
    a("lr_min", lr_min, "floor of the KL-adaptive learning rate", greater_than(0.0));
    a("lr_max", lr_max, "cap of the KL-adaptive learning rate", greater_than(0.0));
    a("kl_target", kl_target, "target KL of the adaptive rule", greater_than(0.0));
    a("lr_schedule", lr_schedule, "kl_adaptive (after each epoch) or constant", one_of({"kl_adaptive", "constant"}));
    a("adam_eps", adam_eps, "Adam epsilon", greater_than(0.0));
    a("epochs", epochs, "passes over each rollout", between(1, 1000));
    a("minibatches", minibatches, "minibatches per epoch (whole env sequences each)", between(1, 65536));
    a("reward_scale", reward_scale, "rewards are multiplied by this before learning", greater_than(0.0));
    a("reward_clip", reward_clip, "scaled rewards are clipped to +-this", greater_than(0.0));
    a("normalize_returns", normalize_returns, "value head predicts returns normalised by running statistics");
    a("value_bootstrap", value_bootstrap, "bootstrap the value at the episode ends ppo.bootstrap names (false: at none)");
    a("bootstrap", bootstrap,
      "the episode ends whose last state is bootstrapped: time_limit (every episode the time limit cut: time-outs, and "
      "successes under env.success_rule: at_timeout; the reference), time_limit_and_arrival (those and arrivals under "
      "the reach rule, as if the robot went on collecting the goal reward there: without it arriving forgoes that "
      "future and hovering outside the goal pays more), goal (successes only, arrivals and those at the time limit: a "
      "time-out is the task's failure, the paper's 10 s limit, and ends the return)",
      one_of({"time_limit", "time_limit_and_arrival", "goal"}));
  }
};

struct WarmStartSettings {
  int iterations = 0;               ///< DAgger iterations before RL (0: none)
  double beta_start = 1.0;          ///< share of steps that execute the expert's action, first iteration
  double beta_end = 0.0;            ///< ... last warm-start iteration (linear in between)
  std::string expert = "apnav.policy.expert";
  double learning_rate = 1e-3;      ///< Adam learning rate while imitating (constant)
  int epochs = 2;                   ///< passes over the imitation data per iteration
  int replay = 6;                   ///< earlier imitation rollouts trained on again (DAgger's aggregate)
  int critic_iterations = 0;        ///< RL iterations after the imitation in which only the critic learns
  std::string imitate = "all";      ///< all outputs, or the motion only (the camera stays the student's)
  std::string expert_camera;        ///< the expert's `camera` setting (empty: the plugin's default)
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("imitate", imitate,
      "all: every output imitates the expert; motion: only velocity and yaw rate are imitated and taken from the "
      "expert when it acts; the camera is always the student's own and its head has no imitation loss (a warm start "
      "that does not teach where to look)",
      one_of({"all", "motion"}));
    a("expert_camera", expert_camera,
      "the expert's `camera` setting: path (look along the path) or explore (look at what is not yet observed "
      "beside it); empty: the expert plugin's default",
      one_of({"", "path", "explore"}));
    a("learning_rate", learning_rate, "Adam learning rate of the imitation iterations", greater_than(0.0));
    a("epochs", epochs, "passes over the imitation data per iteration", between(1, 1000));
    a("replay", replay, "earlier imitation rollouts kept and trained on again (DAgger's aggregated data set)",
      between(0, 1000));
    a("iterations", iterations, "imitation (DAgger) iterations before RL; 0: start with RL", between(0, 1000000));
    a("beta_start", beta_start, "share of steps that execute the expert's action in the first iteration", between(0.0, 1.0));
    a("beta_end", beta_end, "the same in the last warm-start iteration", between(0.0, 1.0));
    a("expert", expert, "policy plugin that labels the states (needs the simulator's privileged view)");
    a("critic_iterations", critic_iterations,
      "RL iterations after the imitation ones in which only the value head learns, on the GRU's output detached "
      "(the actor does not change): a critic that is new to the network (--init from a file with another critic) "
      "fits the returns before its advantages move the actor",
      between(0, 1000000));
  }
};

struct TrainSettings {
  std::string mode = "appo";
  std::int64_t env_steps = 2'000'000;
  int num_envs = 64;
  int rollout = 32;                 ///< steps per env per iteration (= BPTT length, the reference's recurrence)
  int threads = 0;                  ///< 0: one per core
  std::uint64_t seed = 0;
  int checkpoint_every = 5;         ///< iterations between "latest" checkpoints
  int stats_window = 100;           ///< episodes in the success / return averages
  NetworkSettings network;
  PpoSettings ppo;
  WarmStartSettings warm_start;
  /// Scenario values set while training only (applied by `apnav train` before its --set values;
  /// a TrainRequest's scenario must already hold them): e.g. lighter maps for the collection.
  std::vector<std::string> scenario_overrides;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("mode", mode, "appo: collection overlaps learning (policy lag <= 1 update); ppo: synchronous",
      one_of({"appo", "ppo"}));
    a("env_steps", env_steps, "stop after this many env steps", at_least(1));
    a("num_envs", num_envs, "environments collected together", between(1, 65536));
    a("rollout", rollout, "steps per env per iteration (BPTT length)", between(1, 4096));
    a("threads", threads, "threads in all (envs + LibTorch); 0: one per core, never more", between(0, 1024));
    a("seed", seed, "seed of the network initialisation and of the action noise");
    a("checkpoint_every", checkpoint_every, "iterations between checkpoints", between(1, 1000000));
    a("stats_window", stats_window, "episodes averaged in the success / return statistics", between(1, 1000000));
    a("network", network, "actor-critic shape");
    a("ppo", ppo, "loss and optimiser settings");
    a("warm_start", warm_start, "imitation of the expert before RL");
    a("scenario_overrides", scenario_overrides,
      "scenario values set while training, each KEY.PATH=VALUE as apnav train --set (whose values come after "
      "them); evaluations read the scenario as it is");
  }
  [[nodiscard]] std::string validate() const {
    if (num_envs % ppo.minibatches != 0)
      return "ppo.minibatches (" + std::to_string(ppo.minibatches) + ") must divide num_envs (" + std::to_string(num_envs) + ")";
    if (ppo.bootstrap != "time_limit" && !ppo.value_bootstrap)
      return "ppo.bootstrap: " + ppo.bootstrap + " needs ppo.value_bootstrap: true (false bootstraps no episode end)";
    return {};
  }
};

/// One row of metrics.csv (one per iteration).
struct IterationMetrics {
  int iteration = 0;
  std::int64_t env_steps = 0;
  double wall_s = 0.0;
  double env_steps_per_s = 0.0;
  std::string phase;              ///< "dagger", "critic" (warm_start.critic_iterations) or "rl"
  int episodes = 0;               ///< finished in this iteration
  double success_rate = 0.0, crash_rate = 0.0, timeout_rate = 0.0;  ///< over the last stats_window episodes
  double episode_return = 0.0;    ///< mean over the last stats_window episodes
  std::vector<double> term_returns;  ///< per reward term, same window
  double policy_loss = 0.0, value_loss = 0.0, kl = 0.0, entropy = 0.0, imitation_loss = 0.0;
  double learning_rate = 0.0;
  double policy_lag = 0.0;        ///< updates between the behaviour and the learner policy (mean)
  double collect_s = 0.0, learn_s = 0.0;
};

struct TrainRequest {
  const Scenario* scenario = nullptr;
  const RobotModel* robot = nullptr;
  const PluginRegistry* registry = nullptr;
  std::filesystem::path scenario_file;  ///< for messages
  TrainSettings settings;
  std::filesystem::path out;
  bool resume = false;
  /// A policy or checkpoint whose network (weights and normaliser statistics) starts a new run
  /// (fine-tuning); the optimiser and counters start fresh. Ignored on resume (the checkpoint holds
  /// the network). Recorded in the run directory as init.txt.
  std::filesystem::path init;
  int max_iterations = -1;              ///< stop after this many (in this call) even if env_steps are not reached
  bool progress = true;                 ///< print a progress line per iteration
  /// Every this many iterations, also keep the policy as snapshots/policy_<iteration>.pt (0: none;
  /// a new run keeps its starting network as policy_000000.pt),
  /// so that a learning curve can be measured afterwards on fixed evaluation episodes
  /// (scripts/snapshot_curve.sh). An output option, not a learning setting: a run resumes with any.
  int snapshot_every = 0;
  /// Record LibTorch's operators during this iteration's learning into
  /// RUN/learner_profile_<iteration>.json (Chrome's trace format; rank 0; 0: never), for finding
  /// where the learner's time goes (scripts/learner_profile.py sums it per operator). An output option.
  int profile_learn_iteration = 0;
  std::function<void(const IterationMetrics&)> on_iteration;
  /// The ranks of a data-parallel run (`mpirun -np K apnav train`; null: this process alone). Every
  /// rank collects with its own envs, episodes and noise; gradients are averaged every minibatch, so
  /// all ranks hold the same weights; rank 0 alone writes the run directory. env_steps and
  /// metrics count all ranks' steps and episodes.
  Communicator* comm = nullptr;
};

struct TrainResult {
  int iterations = 0;                   ///< in the whole run
  std::int64_t env_steps = 0;
  double best_success = 0.0;
  std::filesystem::path policy;         ///< the run's policy.pt
};

/// Trains into `out`: scenario.yaml and train.yaml (resolved), metrics.csv, curves.png,
/// checkpoint_latest.pt and checkpoint_best.pt (atomic), policy.pt / policy_best.pt (network only),
/// snapshots/policy_NNNNNN.pt with `snapshot_every`.
/// With `resume`, continues the run in `out` from checkpoint_latest.pt (the scenario and settings
/// must equal the run's). Throws apnav::Error / ConfigError.
TrainResult train_policy(const TrainRequest& request);

/// Generalised advantage estimation over a T x N rollout (row t = step t of every env).
/// `values` holds T + 1 rows (the last: bootstrap values after the rollout); dones[t][i] = 1 when
/// env i's episode ended with step t. Writes advantages and returns (advantage + value), T x N.
void compute_gae(int steps, int envs, const float* rewards, const float* values, const std::uint8_t* dones, double gamma,
                 double lambda, float* advantages, float* returns);

/// The KL-adaptive learning-rate rule applied after an epoch with mean KL `kl`.
double kl_adaptive_learning_rate(double lr, double kl, const PpoSettings& s);

/// Whether an episode's last reward gets gamma * V(s) added (PpoSettings::bootstrap): `truncated`,
/// the time limit cut it (a time-out, or a success under the at_timeout rule); `success`, it ended
/// at the goal (an arrival, or a success at the time limit).
bool bootstraps_value(const PpoSettings& s, bool truncated, bool success);

}  // namespace apnav::learning
