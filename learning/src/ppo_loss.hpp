// The loss terms of one PPO/APPO minibatch (private to apnav_learning; tested on fixed batches).
#pragma once

#include <torch/torch.h>

#include "actor_critic_net.hpp"

namespace apnav::learning {

struct LossInputs {
  torch::Tensor mu, log_std, value;          ///< the learner's outputs (value normalised)
  torch::Tensor actions, old_log_prob;       ///< behaviour samples and their log-density
  torch::Tensor old_mu, old_log_std;         ///< the behaviour distribution (for the KL)
  torch::Tensor advantages;                  ///< normalised
  torch::Tensor old_value, returns;          ///< normalised
  torch::Tensor expert_actions;              ///< defined in imitation minibatches
  /// Imitate the first this many action components only (0: all; 4: the motion, leaving the
  /// camera head out of the imitation loss).
  int imitated_dims = 0;
};

struct LossTerms {
  torch::Tensor policy, value, kl, entropy, imitation, total;
};

struct LossCoefficients {
  double clip_ratio = 0.2, value_clip = 1.0, value_coeff = 2.0, kl_coeff = 0.1, entropy_coeff = 0.0;
};

/// Clipped surrogate with Sample Factory's ratio interval [1/(1+c), 1+c]; clipped value loss
/// max((v - R)^2, (v_old + clip(v - v_old) - R)^2) x coeff; KL(new || behaviour) x coeff; entropy
/// bonus. With expert actions the surrogate is replaced by their negative log-likelihood (DAgger).
inline LossTerms ppo_loss_terms(const LossInputs& in, const LossCoefficients& c) {
  LossTerms t;
  const auto log_prob = gaussian_log_prob(in.actions, in.mu, in.log_std);
  const auto ratio = torch::exp(log_prob - in.old_log_prob);
  const auto clipped = torch::clamp(ratio, 1.0 / (1.0 + c.clip_ratio), 1.0 + c.clip_ratio);
  t.policy = -torch::min(ratio * in.advantages, clipped * in.advantages).mean();
  const auto v_clipped = in.old_value + torch::clamp(in.value - in.old_value, -c.value_clip, c.value_clip);
  t.value = torch::max((in.value - in.returns).pow(2), (v_clipped - in.returns).pow(2)).mean() * c.value_coeff;
  t.kl = gaussian_kl(in.mu, in.log_std, in.old_mu, in.old_log_std).mean();
  t.entropy = gaussian_entropy(in.log_std).mean();
  if (in.expert_actions.defined()) {
    const std::int64_t k = in.imitated_dims > 0 ? in.imitated_dims : in.mu.size(-1);
    t.imitation = -gaussian_log_prob(torch::clamp(in.expert_actions.narrow(-1, 0, k), -1.0, 1.0), in.mu.narrow(-1, 0, k),
                                     in.log_std.narrow(-1, 0, k))
                       .mean();
    t.total = t.imitation + t.value;
  } else {
    t.imitation = torch::zeros({});
    t.total = t.policy + t.value + c.kl_coeff * t.kl - c.entropy_coeff * t.entropy;
  }
  return t;
}

}  // namespace apnav::learning
