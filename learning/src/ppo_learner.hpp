// The learning half of apnav train (private to apnav_learning): one iteration of PPO/APPO epochs on
// a rollout (DAgger's imitation epochs in the warm start), with the rollouts of every rank of a
// data-parallel job: normaliser statistics merged, advantages normalised over all of them, and
// gradients averaged every minibatch (DD-PPO), so that all ranks keep the same weights.
#pragma once

#include <torch/torch.h>

#include <deque>
#include <optional>

#include "ppo_loss.hpp"
#include "actor_critic_net.hpp"
#include "apnav/communicator.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/learning/train.hpp"

namespace apnav::learning {

/// The exploration floor of ppo.min_action_std (0: the network's log-std as it is).
inline torch::Tensor floored_log_std(const torch::Tensor& log_std, double min_std) {
  return min_std > 0.0 ? torch::clamp_min(log_std, std::log(min_std)) : log_std;
}

/// One rollout: T steps of N envs.
struct Rollout {
  torch::Tensor state, grid, actions, expert, log_prob, mu, log_std, values, rewards, dones, h0;
  torch::Tensor privileged;  ///< T+1 x N x critic inputs (ground truth for an asymmetric critic), or undefined
  bool imitation = false;
  int behaviour_iteration = 0;  ///< learner iterations the behaviour policy had seen
  void allocate(int T, int N, int D, int cells, int gru, int critic_inputs);
  /// Envs [first, first + count) of this rollout, copied (a rank's share of a larger one, in tests).
  [[nodiscard]] Rollout envs(int first, int count) const;
  [[nodiscard]] Rollout clone() const;
};

/// What one iteration's learning measured (means over its minibatches and over the ranks).
struct LearnStats {
  double policy_loss = 0, value_loss = 0, kl = 0, entropy = 0, imitation_loss = 0, policy_lag = 0;
};

/// Merges `x` (N x shape...) into the running statistics as if every rank's rows were one batch.
void update_normalizer(RunningNormImpl& norm, const torch::Tensor& x, Communicator& comm);

class PpoLearner {
 public:
  struct Dims {
    int state_dim = 0, grid_side = 0, grid_cells = 0, critic_inputs = 0;
  };
  PpoLearner(ActorCriticNet net, const TrainSettings& s, Dims dims, Communicator& comm, std::uint64_t minibatch_seed);

  /// The learning rate of the coming iteration: the warm start's or the RL's (KL-adapted).
  void begin_iteration(bool imitation);
  /// Learns `iteration` on `ro` (every rank calls it with its own rollout). `only_critic`: the value
  /// head alone (the actor and its input statistics stay). Imitation also learns on the last rollouts.
  LearnStats learn(Rollout& ro, int iteration, bool only_critic);

  ActorCriticNet& net() { return net_; }
  torch::optim::Adam& optimizer() { return opt_; }
  torch::Generator& minibatch_generator() { return gen_; }
  [[nodiscard]] double rl_learning_rate() const { return lr_; }
  void set_rl_learning_rate(double lr) { lr_ = lr; }
  /// Action components the warm start imitates: all, or the motion (vx, vy, vz, yaw rate).
  [[nodiscard]] int imitated_dims() const { return s_.warm_start.imitate == "motion" ? 4 : kActionDim; }

 private:
  struct Targets {
    torch::Tensor adv, ret_n, old_v;  // normalised advantages; returns and behaviour values in value-head units
  };
  Targets targets(const Rollout& ro);
  /// The input, critic-input and return normalisers from this rollout (merged over the ranks).
  void update_statistics(Rollout& ro, bool only_critic);
  /// The losses of one minibatch (envs `idx` of rollout `r`, its GRU unrolled over the rollout).
  LossTerms minibatch_loss(Rollout& r, const Targets& t, const torch::Tensor& idx, bool only_critic);
  /// Backward, the ranks' gradients averaged, clipped, one Adam step.
  void sgd_step(const LossTerms& terms);
  void set_learning_rate(double lr);
  /// Gradients summed over the ranks and divided by their number (no-op for one process).
  void average_gradients();

  ActorCriticNet net_;
  const TrainSettings& s_;
  Dims d_;
  Communicator& comm_;
  torch::optim::Adam opt_;
  torch::Generator gen_;        // minibatch order
  double lr_ = 0.0;             // the RL learning rate (KL-adaptive)
  std::deque<Rollout> replay_;  // the last imitation rollouts (DAgger's aggregated data, bounded)
  std::vector<float> grad_buffer_;
};

}  // namespace apnav::learning
