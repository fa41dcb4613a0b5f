// Run by test_mpi_train under `mpirun -np 2`: one PPO update on two ranks, each with half of a
// rollout, against one process given the whole rollout. Prints what it measured; exit 0 when the
// ranks agree with each other bit for bit and with the one process within float rounding, and when
// the control (one process given rank 0's half only) differs, so that the check can fail.
#include <fmt/format.h>
#include <torch/torch.h>

#include <cstdio>
#include <cstring>

#include "../learning/src/ppo_learner.hpp"
#include "apnav/communicator.hpp"

namespace L = apnav::learning;
using torch::Tensor;

namespace {

constexpr int kT = 8, kEnvsPerRank = 4, kStateDim = 6, kGridSide = 5, kCritic = 3;

L::ActorCriticShape shape() {
  L::ActorCriticShape s;
  s.state_dim = kStateDim;
  s.grid_side = kGridSide;
  s.grid_channels = {4};
  s.blocks = 1;
  s.mlp = {16};
  s.gru = 8;
  s.critic_inputs = kCritic;
  return s;
}

L::TrainSettings settings() {
  L::TrainSettings s;
  s.ppo.minibatches = 1;  // one minibatch: every rank's share of it is its whole rollout
  s.ppo.epochs = 1;
  s.ppo.learning_rate = 1e-3;
  return s;
}

/// A rollout of `envs` envs with every field set (seeded: the same on every rank).
L::Rollout rollout(int envs) {
  torch::manual_seed(11);
  L::Rollout r;
  r.allocate(kT, envs, kStateDim, kGridSide * kGridSide * kGridSide, 8, kCritic);
  r.state.copy_(torch::randn({kT, envs, kStateDim}) * 2 + 1);
  r.grid.copy_(torch::randint(0, 3, {kT, envs, kGridSide * kGridSide * kGridSide}).to(torch::kUInt8));
  r.mu.copy_(torch::randn({kT, envs, apnav::kActionDim}) * 0.2);
  r.log_std.fill_(-0.5);
  r.actions.copy_(r.mu + torch::randn({kT, envs, apnav::kActionDim}) * std::exp(-0.5));
  r.log_prob.copy_(L::gaussian_log_prob(r.actions, r.mu, r.log_std));
  r.values.copy_(torch::randn({kT + 1, envs}));
  r.rewards.copy_(torch::randn({kT, envs}) * 3);
  r.dones.copy_((torch::rand({kT, envs}) < 0.15).to(torch::kUInt8));
  r.h0.copy_(torch::randn({envs, 8}) * 0.1);
  r.privileged.copy_(torch::randn({kT + 1, envs, kCritic}));
  return r;
}

/// The network's parameters, then its buffers (normaliser statistics), after one update on `ro`,
/// flattened; `weights` receives how many of the values are parameters.
std::vector<double> update(const L::Rollout& ro, apnav::Communicator& comm, double* lr_after, std::size_t* weights) {
  torch::manual_seed(5);  // the same initial network everywhere
  L::ActorCriticNet net(shape());
  const auto s = settings();
  L::PpoLearner learner(net, s, {kStateDim, kGridSide, kGridSide * kGridSide * kGridSide, kCritic}, comm, 9);
  learner.begin_iteration(false);
  L::Rollout r = ro.clone();
  learner.learn(r, 1, false);
  *lr_after = learner.rl_learning_rate();
  std::vector<double> flat;
  for (const auto& p : net->parameters()) {
    auto d = p.detach().to(torch::kDouble).contiguous();
    flat.insert(flat.end(), d.data_ptr<double>(), d.data_ptr<double>() + d.numel());
  }
  *weights = flat.size();
  for (const auto& b : net->buffers()) {
    auto d = b.to(torch::kDouble).contiguous();
    flat.insert(flat.end(), d.data_ptr<double>(), d.data_ptr<double>() + d.numel());
  }
  return flat;
}

/// The largest difference of a and b over values [first, last).
double max_difference(const std::vector<double>& a, const std::vector<double>& b, std::size_t first = 0,
                      std::size_t last = SIZE_MAX) {
  if (a.size() != b.size()) return 1e300;
  double d = 0;
  for (std::size_t i = first; i < std::min(last, a.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

}  // namespace

int main() {
  torch::set_num_threads(1);
  auto world = apnav::mpi_world();
  const int ranks = world->size(), rank = world->rank();
  const L::Rollout all = rollout(kEnvsPerRank * ranks);
  double lr_ranks = 0;
  std::size_t weights = 0;
  const auto mine = update(all.envs(rank * kEnvsPerRank, kEnvsPerRank), *world, &lr_ranks, &weights);
  const auto bytes = world->gather_all(std::string(reinterpret_cast<const char*>(mine.data()), mine.size() * sizeof(double)));
  if (rank != 0) return 0;
  double between_ranks = 0;
  for (const auto& b : bytes) {
    std::vector<double> other(b.size() / sizeof(double));
    std::memcpy(other.data(), b.data(), other.size() * sizeof(double));
    between_ranks = std::max(between_ranks, max_difference(mine, other));
  }
  apnav::SingleProcess one;
  double lr_one = 0, lr_half = 0;
  const auto whole = update(all, one, &lr_one, &weights);
  const auto half = update(all.envs(0, kEnvsPerRank), one, &lr_half, &weights);
  const double to_one = max_difference(mine, whole, 0, weights), stats_to_one = max_difference(mine, whole, weights);
  const double control = max_difference(half, whole, 0, weights);
  std::printf("ranks %d, weights %zu, statistics %zu\nbetween ranks %.3g\nranks against one process: weights %.3g, "
              "statistics %.3g\ncontrol (rank 0's half alone) against one process: weights %.3g\n"
              "learning rate %.6g / %.6g\n",
              ranks, weights, mine.size() - weights, between_ranks, to_one, stats_to_one, control, lr_ranks, lr_one);
  // Adam's first step moves a weight by about the learning rate (1e-3) whatever the gradient's size.
  const bool ok = between_ranks == 0.0 && to_one <= 1e-6 && stats_to_one <= 1e-9 && control > 1e-5 &&
                  std::abs(lr_ranks - lr_one) <= 1e-12;
  std::printf("%s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
