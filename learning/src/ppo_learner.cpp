#include "ppo_learner.hpp"

#include <algorithm>
#include <cmath>

#include "ppo_loss.hpp"

namespace apnav::learning {
using torch::Tensor;

void Rollout::allocate(int T, int N, int D, int cells, int gru, int critic_inputs) {
  state = torch::zeros({T, N, D});
  if (critic_inputs > 0) privileged = torch::zeros({T + 1, N, critic_inputs});
  if (cells > 0) grid = torch::zeros({T, N, cells}, torch::kUInt8);
  actions = torch::zeros({T, N, kActionDim});
  expert = torch::zeros({T, N, kActionDim});
  log_prob = torch::zeros({T, N});
  mu = torch::zeros({T, N, kActionDim});
  log_std = torch::zeros({T, N, kActionDim});
  values = torch::zeros({T + 1, N});
  rewards = torch::zeros({T, N});
  dones = torch::zeros({T, N}, torch::kUInt8);
  h0 = torch::zeros({N, gru});
}

namespace {
template <typename F>
Rollout map_tensors(const Rollout& r, F f) {
  Rollout o = r;
  for (Tensor* x : {&o.state, &o.grid, &o.actions, &o.expert, &o.log_prob, &o.mu, &o.log_std, &o.values, &o.rewards,
                    &o.dones, &o.privileged})
    if (x->defined()) *x = f(*x, 1);
  o.h0 = f(o.h0, 0);  // N x gru: envs are its first dimension
  return o;
}
}  // namespace

Rollout Rollout::envs(int first, int count) const {
  return map_tensors(*this, [&](const Tensor& x, int dim) { return x.narrow(dim, first, count).clone(); });
}

Rollout Rollout::clone() const {
  return map_tensors(*this, [](const Tensor& x, int) { return x.clone(); });
}

namespace {
// The statistics of a byte matrix (the occupancy grids: rows x 9,261 voxels), exactly and in one
// pass: per column the count, sum and sum of squares (integers, exact in doubles up to 2^53, summed
// over the ranks as they are), then the mean and the biased variance rounded once each from the exact
// values. The general path converts the whole rollout to doubles first (4,096 x 9,261 cells: 300 MB)
// and reduces it along its rows: a third of the shipped recipe's learner time before
// (docs/PERFORMANCE.md).
void update_byte_normalizer(RunningNormImpl& norm, const Tensor& x, Communicator& comm) {
  const auto bytes = x.reshape({x.size(0), -1}).contiguous();
  const std::int64_t rows = bytes.size(0), cols = bytes.size(1);
  const std::uint8_t* data = bytes.data_ptr<std::uint8_t>();
  // [rows, sum per column, sum of squares per column]; 32-bit partial sums over blocks of rows that
  // cannot overflow (65,025 rows of 255^2), vectorised across the columns.
  std::vector<double> buf(static_cast<std::size_t>(1 + 2 * cols), 0.0);
  buf[0] = static_cast<double>(rows);
  std::vector<std::uint32_t> sum(static_cast<std::size_t>(cols)), sq(static_cast<std::size_t>(cols));
  for (std::int64_t r0 = 0; r0 < rows; r0 += 65025) {
    std::fill(sum.begin(), sum.end(), 0u);
    std::fill(sq.begin(), sq.end(), 0u);
    for (std::int64_t r = r0; r < std::min(rows, r0 + 65025); ++r) {
      const std::uint8_t* row = data + r * cols;
      for (std::int64_t c = 0; c < cols; ++c) {
        const std::uint32_t v = row[c];
        sum[static_cast<std::size_t>(c)] += v;
        sq[static_cast<std::size_t>(c)] += v * v;
      }
    }
    for (std::int64_t c = 0; c < cols; ++c) {
      buf[static_cast<std::size_t>(1 + c)] += sum[static_cast<std::size_t>(c)];
      buf[static_cast<std::size_t>(1 + cols + c)] += sq[static_cast<std::size_t>(c)];
    }
  }
  if (comm.size() > 1) comm.sum(buf.data(), buf.size());
  const double n = buf[0];
  auto mean = torch::empty({cols}, torch::kDouble), var = torch::empty({cols}, torch::kDouble);
  double* m = mean.data_ptr<double>();
  double* v = var.data_ptr<double>();
  const auto ni = static_cast<__int128>(n);
  for (std::int64_t c = 0; c < cols; ++c) {
    const auto s1 = static_cast<__int128>(buf[static_cast<std::size_t>(1 + c)]);
    const auto s2 = static_cast<__int128>(buf[static_cast<std::size_t>(1 + cols + c)]);
    m[c] = static_cast<double>(s1) / n;
    v[c] = static_cast<double>(ni * s2 - s1 * s1) / (n * n);  // (n S2 - S1^2) / n^2, its numerator exact
  }
  norm.merge(n, mean, var);
}
}  // namespace

void update_normalizer(RunningNormImpl& norm, const Tensor& x, Communicator& comm) {
  if (x.scalar_type() == torch::kUInt8) {
    update_byte_normalizer(norm, x, comm);
    return;
  }
  if (comm.size() == 1) {
    norm.update(x);
    return;
  }
  // Chan et al.'s merge of (count, mean, M2) over the ranks: the statistics of all rows together.
  torch::NoGradGuard ng;
  auto xd = x.to(torch::kDouble).reshape({x.size(0), -1});
  const auto n_local = static_cast<double>(x.size(0));
  const std::int64_t k = xd.size(1);
  std::vector<double> buf(static_cast<std::size_t>(1 + k));
  buf[0] = n_local;
  auto local_mean = xd.mean(0).contiguous();
  std::copy_n(local_mean.data_ptr<double>(), k, buf.begin() + 1);
  for (std::int64_t i = 0; i < k; ++i) buf[static_cast<std::size_t>(1 + i)] *= n_local;
  comm.sum(buf.data(), buf.size());
  const double n = buf[0];
  auto mean = torch::from_blob(buf.data() + 1, {k}, torch::kDouble).clone() / n;
  // Each rank's M2 about the global mean: sum (x - mean)^2 over its rows.
  auto m2_local = (xd - mean).pow(2).sum(0).contiguous();
  std::vector<double> m2(m2_local.data_ptr<double>(), m2_local.data_ptr<double>() + k);
  comm.sum(m2.data(), m2.size());
  norm.merge(n, mean, torch::from_blob(m2.data(), {k}, torch::kDouble) / n);
}

PpoLearner::PpoLearner(ActorCriticNet net, const TrainSettings& s, Dims dims, Communicator& comm, std::uint64_t minibatch_seed)
    : net_(std::move(net)),
      s_(s),
      d_(dims),
      comm_(comm),
      opt_(net_->parameters(), torch::optim::AdamOptions(s.ppo.learning_rate).betas({0.9, 0.999}).eps(s.ppo.adam_eps)),
      gen_(at::detail::createCPUGenerator(minibatch_seed)),
      lr_(s.ppo.learning_rate) {}

void PpoLearner::set_learning_rate(double lr) {
  for (auto& g : opt_.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

void PpoLearner::begin_iteration(bool imitation) { set_learning_rate(imitation ? s_.warm_start.learning_rate : lr_); }

void PpoLearner::average_gradients() {
  const int ranks = comm_.size();
  if (ranks == 1) return;
  std::size_t total = 0;
  for (const auto& p : net_->parameters())
    if (p.grad().defined()) total += static_cast<std::size_t>(p.numel());
  grad_buffer_.resize(total);  // the same size every minibatch: no allocation after the first
  std::size_t at = 0;
  for (const auto& p : net_->parameters()) {
    const auto& g = p.grad();
    if (!g.defined()) continue;
    auto c = g.contiguous();
    std::copy_n(c.data_ptr<float>(), c.numel(), grad_buffer_.begin() + static_cast<std::ptrdiff_t>(at));
    at += static_cast<std::size_t>(c.numel());
  }
  comm_.sum(grad_buffer_.data(), grad_buffer_.size());
  const float inv = 1.0f / static_cast<float>(ranks);
  at = 0;
  for (const auto& p : net_->parameters()) {
    auto g = p.grad();
    if (!g.defined()) continue;
    g.copy_(torch::from_blob(grad_buffer_.data() + at, g.sizes(), torch::kFloat)).mul_(inv);
    at += static_cast<std::size_t>(g.numel());
  }
}

PpoLearner::Targets PpoLearner::targets(const Rollout& ro) {
  const auto T = ro.rewards.size(0), N = ro.rewards.size(1);
  const auto& p = s_.ppo;
  // Advantages and returns in reward units, from the behaviour's values.
  Targets t;
  t.adv = torch::zeros({T, N});
  t.ret_n = torch::zeros({T, N});
  compute_gae(static_cast<int>(T), static_cast<int>(N), ro.rewards.data_ptr<float>(), ro.values.data_ptr<float>(),
              ro.dones.data_ptr<std::uint8_t>(), p.gamma, p.gae_lambda, t.adv.data_ptr<float>(), t.ret_n.data_ptr<float>());
  t.old_v = ro.values.narrow(0, 0, T);
  if (p.normalize_returns) {
    const auto& rn = *net_->return_norm;
    const double mean = rn.mean.item<double>(), sd = std::sqrt(rn.var.item<double>() + rn.eps_);
    t.ret_n = (t.ret_n - mean) / sd;
    t.old_v = (t.old_v - mean) / sd;
  }
  if (comm_.size() == 1) {
    t.adv = (t.adv - t.adv.mean()) / (t.adv.std() + 1e-8);
  } else {  // over every rank's advantages (the unbiased std, as one process computes it)
    auto a = t.adv.to(torch::kDouble);
    double s[3] = {static_cast<double>(a.numel()), a.sum().item<double>(), a.pow(2).sum().item<double>()};
    comm_.sum(s, 3);
    const double mean = s[1] / s[0];
    const double var = std::max(0.0, (s[2] - s[0] * mean * mean) / std::max(1.0, s[0] - 1.0));
    t.adv = (t.adv - mean) / (std::sqrt(var) + 1e-8);
  }
  return t;
}

void PpoLearner::update_statistics(Rollout& ro, bool only_critic) {
  const int T = static_cast<int>(ro.rewards.size(0)), N = static_cast<int>(ro.rewards.size(1));
  const auto& p = s_.ppo;
  // Inputs and returns, from this rollout, before the epochs. Critic-only iterations leave the
  // actor's input statistics too, so the actor is exactly what it was.
  if (!only_critic) {
    update_normalizer(*net_->state_norm, ro.state.view({T * N, d_.state_dim}), comm_);
    if (d_.grid_cells > 0)
      update_normalizer(*net_->grid_norm, ro.grid.view({T * N, 1, d_.grid_side, d_.grid_side, d_.grid_side}), comm_);
  }
  if (d_.critic_inputs > 0)
    update_normalizer(*net_->critic_norm, ro.privileged.narrow(0, 0, T).reshape({T * N, d_.critic_inputs}), comm_);
  if (p.normalize_returns) {
    auto adv = torch::zeros({T, N}), ret = torch::zeros({T, N});
    compute_gae(T, N, ro.rewards.data_ptr<float>(), ro.values.data_ptr<float>(), ro.dones.data_ptr<std::uint8_t>(),
                p.gamma, p.gae_lambda, adv.data_ptr<float>(), ret.data_ptr<float>());
    update_normalizer(*net_->return_norm, ret.view({T * N, 1}), comm_);
  }
}

LossTerms PpoLearner::minibatch_loss(Rollout& r, const Targets& t, const Tensor& idx, bool only_critic) {
  const int T = static_cast<int>(r.rewards.size(0)), B = static_cast<int>(idx.size(0));
  const auto& p = s_.ppo;
  auto sel = [&](const Tensor& x) { return x.index_select(1, idx); };
  auto state = sel(r.state).reshape({T * B, d_.state_dim});
  Tensor grid;
  if (d_.grid_cells > 0) grid = sel(r.grid).reshape({T * B, d_.grid_cells});
  auto feat = net_->features(state, grid).view({T, B, -1});
  auto h = r.h0.index_select(0, idx);
  auto dones = sel(r.dones).to(torch::kFloat);
  std::vector<Tensor> hs;
  hs.reserve(static_cast<std::size_t>(T));
  for (int s = 0; s < T; ++s) {
    if (s > 0) h = h * (1.0 - dones[s - 1]).unsqueeze(1);  // episode boundary: fresh state
    h = net_->gru(feat[s], h);
    hs.push_back(h);
  }
  auto H = torch::stack(hs).view({T * B, -1});
  auto [mu, log_std] = net_->head(H);
  LossInputs in;
  in.mu = mu;
  in.log_std = floored_log_std(log_std, p.min_action_std);
  // Critic-only iterations: the value loss must not move the shared layers, so the actor stays.
  in.value = net_->value(only_critic ? H.detach() : H,
                         d_.critic_inputs > 0 ? sel(r.privileged.narrow(0, 0, T)).reshape({T * B, d_.critic_inputs}) : Tensor());
  in.actions = sel(r.actions).reshape({T * B, kActionDim});
  in.old_log_prob = sel(r.log_prob).reshape({T * B});
  in.old_mu = sel(r.mu).reshape({T * B, kActionDim});
  in.old_log_std = sel(r.log_std).reshape({T * B, kActionDim});
  in.advantages = t.adv.index_select(1, idx).reshape({T * B});
  in.old_value = t.old_v.index_select(1, idx).reshape({T * B});
  in.returns = t.ret_n.index_select(1, idx).reshape({T * B});
  if (r.imitation) in.expert_actions = sel(r.expert).reshape({T * B, kActionDim});
  in.imitated_dims = imitated_dims();
  const LossCoefficients coeff{p.clip_ratio, p.value_clip, p.value_loss_coeff, p.kl_loss_coeff, p.entropy_coeff};
  auto terms = ppo_loss_terms(in, coeff);
  if (only_critic) terms.total = terms.value;
  return terms;
}

void PpoLearner::sgd_step(const LossTerms& terms) {
  opt_.zero_grad();
  terms.total.backward();
  average_gradients();  // every rank then clips and steps the same gradient
  torch::nn::utils::clip_grad_norm_(net_->parameters(), s_.ppo.max_grad_norm);
  opt_.step();
}

LearnStats PpoLearner::learn(Rollout& ro, int iteration, bool only_critic) {
  const int N = static_cast<int>(ro.rewards.size(1));
  const auto& p = s_.ppo;
  update_statistics(ro, only_critic);
  // Imitation trains on this rollout and the last few (DAgger's aggregated data set, bounded).
  std::vector<Rollout*> set{&ro};
  if (ro.imitation)
    for (auto& r : replay_) set.push_back(&r);
  std::vector<Targets> tg;
  for (auto* r : set) tg.push_back(targets(*r));
  const int per_mb = N / p.minibatches;
  // Per minibatch of the first rollout: policy, value, kl, entropy, imitation losses, policy lag.
  double sums[6] = {0, 0, 0, 0, 0, 0};
  int n_mb = 0;
  const int epochs = ro.imitation ? s_.warm_start.epochs : p.epochs;
  const int sgd_per_iteration = epochs * p.minibatches;
  const int lag_iterations = (iteration - 1) - ro.behaviour_iteration;  // learner updates the behaviour missed
  const int ranks = comm_.size();
  for (int epoch = 0; epoch < epochs; ++epoch) {
    double epoch_kl[2] = {0, 0};  // sum of the minibatches' KL, minibatches
    for (std::size_t k = 0; k < set.size(); ++k) {
      auto perm = torch::randperm(N, gen_, torch::kLong);
      for (int b = 0; b < p.minibatches; ++b) {
        const LossTerms terms = minibatch_loss(*set[k], tg[k], perm.narrow(0, b * per_mb, per_mb), only_critic);
        sgd_step(terms);
        if (k != 0) continue;
        const double kl = terms.kl.item<double>();
        epoch_kl[0] += kl;
        epoch_kl[1] += 1;
        const double values[6] = {terms.policy.item<double>(), terms.value.item<double>(), kl, terms.entropy.item<double>(),
                                  terms.imitation.item<double>(),
                                  static_cast<double>(lag_iterations * sgd_per_iteration + (epoch * p.minibatches + b))};
        for (int v = 0; v < 6; ++v) sums[v] += values[v];
        ++n_mb;
      }
    }
    if (!ro.imitation && !only_critic) {
      if (ranks > 1) comm_.sum(epoch_kl, 2);  // every rank adapts the rate by the same mean
      lr_ = kl_adaptive_learning_rate(lr_, epoch_kl[0] / std::max(1.0, epoch_kl[1]), p);
      set_learning_rate(lr_);
    }
  }
  if (ro.imitation && s_.warm_start.replay > 0) {  // keep a copy for the next iterations
    replay_.push_front(ro.clone());
    while (static_cast<int>(replay_.size()) > s_.warm_start.replay) replay_.pop_back();
  }
  if (!ro.imitation) replay_.clear();
  if (ranks > 1) comm_.sum(sums, 6);
  const double n = static_cast<double>(n_mb) * ranks;
  LearnStats m;
  m.policy_loss = sums[0] / n;
  m.value_loss = sums[1] / n;
  m.kl = sums[2] / n;
  m.entropy = sums[3] / n;
  m.imitation_loss = ro.imitation ? sums[4] / n : 0.0;
  m.policy_lag = sums[5] / n;
  return m;
}

}  // namespace apnav::learning
