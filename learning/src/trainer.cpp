// apnav train: APPO / PPO over the vectorised environment (docs/LEARNING.md).
#include <fmt/format.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <cstring>
#include <iostream>
#include <numeric>
#include <sstream>
#include <thread>

#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/learning/train.hpp"
#include "apnav/pictures.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/critic_features.hpp"
#include "apnav/sim/vec_env.hpp"
#include "apnav/thread_pool.hpp"
#include "compute_threads.hpp"
#include "policy_file.hpp"
#include "ppo_learner.hpp"
#include "run_directory.hpp"

namespace apnav::learning {
namespace fs = std::filesystem;
using torch::Tensor;

void compute_gae(int steps, int envs, const float* rewards, const float* values, const std::uint8_t* dones, double gamma,
                 double lambda, float* advantages, float* returns) {
  std::vector<double> next_adv(static_cast<std::size_t>(envs), 0.0);
  for (int t = steps - 1; t >= 0; --t)
    for (int i = 0; i < envs; ++i) {
      const std::size_t k = static_cast<std::size_t>(t) * static_cast<std::size_t>(envs) + static_cast<std::size_t>(i);
      const double not_done = dones[k] ? 0.0 : 1.0;
      const double delta = rewards[k] + gamma * values[k + static_cast<std::size_t>(envs)] * not_done - values[k];
      const double adv = delta + gamma * lambda * not_done * next_adv[static_cast<std::size_t>(i)];
      next_adv[static_cast<std::size_t>(i)] = adv;
      advantages[k] = static_cast<float>(adv);
      returns[k] = static_cast<float>(adv + values[k]);
    }
}

double kl_adaptive_learning_rate(double lr, double kl, const PpoSettings& s) {
  if (s.lr_schedule != "kl_adaptive") return lr;
  if (kl > 2.0 * s.kl_target) return std::max(lr / 1.5, s.lr_min);
  if (kl < 0.5 * s.kl_target) return std::min(lr * 1.5, s.lr_max);
  return lr;
}

bool bootstraps_value(const PpoSettings& s, bool truncated, bool success) {
  if (!s.value_bootstrap) return false;
  if (s.bootstrap == "goal") return success;
  if (s.bootstrap == "time_limit_and_arrival") return truncated || success;
  return truncated;
}

namespace {

/// A saved run's budget (train.yaml's env_steps), or 0 where the file is missing or does not load
/// (the resume's own checks then say why).
std::int64_t saved_env_steps(const fs::path& train_yaml) {
  try {
    return config::parse<TrainSettings>(config::load_yaml_file(train_yaml), "").env_steps;
  } catch (const Error&) {
    return 0;
  }
}

struct EpisodeStats {
  Outcome outcome;
  double ret;
  std::vector<double> terms;
  bool own = false;  ///< no imitation step in it
};

/// Episodes as bytes for the ranks' exchange: outcome, return, own, terms... per episode.
std::string pack_episodes(const std::vector<EpisodeStats>& eps) {
  std::vector<double> v;
  for (const auto& e : eps) {
    v.insert(v.end(), {static_cast<double>(e.outcome), e.ret, e.own ? 1.0 : 0.0, static_cast<double>(e.terms.size())});
    v.insert(v.end(), e.terms.begin(), e.terms.end());
  }
  if (v.empty()) return {};
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double)};
}

std::vector<EpisodeStats> unpack_episodes(const std::string& bytes) {
  std::vector<double> v(bytes.size() / sizeof(double));
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * sizeof(double));  // no episodes: no copy (memcpy of null is UB)
  std::vector<EpisodeStats> eps;
  for (std::size_t i = 0; i + 4 <= v.size();) {
    // From a checkpoint file too: a record that does not fit is a corrupt file, not a read past the end.
    const double outcome = v[i], terms = v[i + 3];
    if (!(outcome >= 0 && outcome <= static_cast<double>(Outcome::kTimeout) && terms >= 0 && terms <= static_cast<double>(v.size() - i - 4)))
      throw std::runtime_error("episode record " + std::to_string(eps.size()) + " does not fit its bytes");
    EpisodeStats e{static_cast<Outcome>(static_cast<int>(outcome)), v[i + 1], {}, v[i + 2] != 0.0};
    const auto n = static_cast<std::size_t>(terms);
    e.terms.assign(v.begin() + static_cast<std::ptrdiff_t>(i + 4), v.begin() + static_cast<std::ptrdiff_t>(i + 4 + n));
    eps.push_back(std::move(e));
    i += 4 + n;
  }
  return eps;
}

/// Bytes as a uint8 tensor for an archive, and back.
Tensor bytes_tensor(const std::string& b) {
  if (b.empty()) return torch::empty({0}, torch::kUInt8);
  return torch::from_blob(const_cast<char*>(b.data()), {static_cast<std::int64_t>(b.size())}, torch::kUInt8).clone();
}

std::string tensor_bytes(const Tensor& t) {
  const auto c = t.to(torch::kUInt8).contiguous();
  return {reinterpret_cast<const char*>(c.data_ptr<std::uint8_t>()), static_cast<std::size_t>(c.numel())};
}

/// What a rank of a data-parallel run keeps of its own in a checkpoint: where its episode stream
/// is, and its generators' states.
struct RankState {
  std::uint64_t next_episode = 0;
  Tensor generator, learn_generator;
  [[nodiscard]] std::string pack() const {
    auto g = generator.contiguous(), l = learn_generator.contiguous();
    const std::uint64_t ng = static_cast<std::uint64_t>(g.numel());
    std::string b(reinterpret_cast<const char*>(&next_episode), sizeof next_episode);
    b.append(reinterpret_cast<const char*>(&ng), sizeof ng);
    b.append(reinterpret_cast<const char*>(g.data_ptr<std::uint8_t>()), static_cast<std::size_t>(g.numel()));
    b.append(reinterpret_cast<const char*>(l.data_ptr<std::uint8_t>()), static_cast<std::size_t>(l.numel()));
    return b;
  }
  static RankState unpack(const std::string& b) {
    RankState r;
    std::uint64_t ng = 0;
    if (b.size() < 16) throw std::runtime_error("rank state of " + std::to_string(b.size()) + " bytes");
    std::memcpy(&r.next_episode, b.data(), 8);
    std::memcpy(&ng, b.data() + 8, 8);
    if (ng > b.size() - 16) throw std::runtime_error("rank state: generator of " + std::to_string(ng) + " bytes");
    auto bytes = [&](std::size_t at, std::size_t n) {
      return torch::from_blob(const_cast<char*>(b.data() + at), {static_cast<std::int64_t>(n)}, torch::kUInt8).clone();
    };
    r.generator = bytes(16, ng);
    r.learn_generator = bytes(16 + ng, b.size() - 16 - ng);
    return r;
  }
};

double denormalize(const RunningNormImpl& n, double v) { return v * std::sqrt(n.var.item<double>() + n.eps_) + n.mean.item<double>(); }

/// Parameters and buffers of the value head (critic, critic_hidden, critic_norm).
bool is_critic_entry(const std::string& key) { return key.rfind("critic", 0) == 0; }

/// Copies parameters and buffers (normaliser statistics) of `src` into `dst`; with `actor_only`,
/// not the value head's (the shape record neither).
void copy_network(ActorCriticNet& dst, ActorCriticNet& src, bool actor_only = false) {
  torch::NoGradGuard ng;
  auto sp = src->named_parameters(), dp = dst->named_parameters();
  for (auto& p : dp)
    if (!actor_only || !is_critic_entry(p.key())) p.value().copy_(sp[p.key()]);
  auto sb = src->named_buffers(), db = dst->named_buffers();
  for (auto& b : db)
    if (!actor_only || (!is_critic_entry(b.key()) && b.key().rfind("shape_", 0) != 0)) b.value().copy_(sb[b.key()]);
}

ActorCriticShape shape_for(const NetworkSettings& n, int state_dim, int grid_side) {
  ActorCriticShape s;
  s.state_dim = state_dim;
  s.grid_side = grid_side;
  s.grid_channels = n.grid_channels;
  s.blocks = n.grid_blocks;
  s.strided = n.grid_downsample == "strided";
  s.planar = n.grid_encoder == "resnet2d";
  s.mlp = n.mlp;
  s.gru = n.gru;
  s.critic_inputs = n.critic == "privileged" ? kCriticFeatureDim : 0;
  return s;
}

/// The same actor (everything but the value head's inputs).
bool same_actor(const ActorCriticShape& a, const ActorCriticShape& b) {
  return a.state_dim == b.state_dim && a.grid_side == b.grid_side && a.grid_channels == b.grid_channels &&
         a.blocks == b.blocks && a.strided == b.strided && a.planar == b.planar && a.mlp == b.mlp && a.gru == b.gru;
}
bool same_shape(const ActorCriticShape& a, const ActorCriticShape& b) {
  return same_actor(a, b) && a.critic_inputs == b.critic_inputs;
}

std::string describe_shape(const ActorCriticShape& s) {
  auto list = [](const std::vector<int>& v) {
    std::string out;
    for (int x : v) out += (out.empty() ? "" : ",") + std::to_string(x);
    return "[" + out + "]";
  };
  return fmt::format("state {}, grid {}^3, {} {} x{} blocks, mlp {}, gru {}, {} critic", s.state_dim, s.grid_side,
                     s.planar ? "resnet2d" : (s.strided ? "resnet3d strided" : "resnet3d maxpool"), list(s.grid_channels),
                     s.blocks, list(s.mlp), s.gru, s.critic_inputs > 0 ? "privileged" : "shared");
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const auto t = static_cast<long>(s);
  return fmt::format("{}:{:02d}:{:02d}", t / 3600, (t / 60) % 60, t % 60);
}

class Trainer {
 public:
  explicit Trainer(const TrainRequest& r) : req_(r), s_(r.settings), comm_(r.comm != nullptr ? *r.comm : single_) {}
  TrainResult run();

 private:
  /// Threads of this rank: APPO gives the learner half and the collector (envs + inference) the rest,
  /// running at the same time; PPO runs both stages on every thread in turn.
  struct Schedule {
    int threads = 1, learner_threads = 1;
    bool appo = false;
    [[nodiscard]] int collector_threads() const { return appo ? threads - learner_threads : threads; }
  };
  [[nodiscard]] Schedule plan_threads() const;
  void seed_rank();
  /// This rank's seed for a stream: rank 0 draws what one process does, rank r its own.
  [[nodiscard]] std::uint64_t rank_seed(std::uint64_t s) const {
    const int rank = comm_.rank();
    return rank == 0 ? s : derive_seed(s, 1000 + static_cast<std::uint64_t>(rank));
  }
  /// A one-env probe: the observation sizes and reward terms the network and metrics are built for.
  void probe_sizes();
  void build_networks();
  /// A resumed run's checkpoint and metrics, or a new run's --init and header; then every rank
  /// holds rank 0's network.
  void restore_or_start(const RunDirectory& dir);
  void start_expert();  ///< the warm start's expert, while its iterations last
  void make_env();
  TrainResult loop(const RunDirectory& dir);
  /// One iteration's learning on `buf[cur]` and, when `more`, the next rollout's collection: at the
  /// same time (APPO, the buffers then swap) or in turn (PPO).
  void learn_and_collect(Rollout (&buf)[2], int& cur, double& collect_s, bool more, IterationMetrics& m);
  /// After an iteration: its metrics, the best checkpoint, snapshots, the periodic checkpoint, progress.
  void finish_iteration(IterationMetrics& m, const RunDirectory& dir, bool more);
  [[nodiscard]] double now_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
  }

  /// Collects the rollout learned in `iteration` with `net`, which has seen `version` updates.
  void collect(Rollout& ro, ActorCriticNet& net, int iteration, int version);
  /// Step t's actions from `net` with exploration noise, recorded in the rollout and clipped into `actions`.
  void act(Rollout& ro, ActorCriticNet& net, int t, const ObservationBatch& obs, std::vector<float>& actions);
  /// The warm start: each env executes the expert's (imitated part of the) action with probability beta.
  void mix_expert(Rollout& ro, int t, const ObservationBatch& obs, double beta, std::vector<float>& actions);
  /// Step t's rewards and episode ends into the rollout; finished episodes to the window.
  void record_outcomes(Rollout& ro, int t);
  /// The asymmetric critic's ground truth at step t, recorded in the rollout (undefined without one).
  Tensor record_privileged(Rollout& ro, int t, const ObservationBatch& obs) const;
  /// The value head's output in return units (the normalised head denormalised).
  Tensor value_in_return_units(ActorCriticNet& net, const Tensor& h, const Tensor& priv) const;
  void learn(Rollout& ro, IterationMetrics& m);
  void save_checkpoint(const fs::path& file, double wall_total);
  void save_policy(const fs::path& file);
  void save_snapshot(const fs::path& out);  ///< out/snapshots/policy_<iteration>.pt
  void load_checkpoint(const fs::path& file);
  void init_network(const fs::path& file);  ///< --init: weights and normalisers from a policy or checkpoint
  /// The archive's network into the learner (weights and normalisers); a shape mismatch names both.
  /// With `actor_may_differ_in_critic`, a file whose critic takes other inputs gives its actor only
  /// (returns false then: the critic stays fresh).
  bool load_into_learner(torch::serialize::InputArchive& ar, const fs::path& file, const char* what, const char* hint,
                         bool actor_may_differ_in_critic = false);
  [[nodiscard]] bool critic_only(const Rollout& ro) const {
    return !ro.imitation && iteration_ <= s_.warm_start.iterations + s_.warm_start.critic_iterations;
  }
  /// Every rank's episodes finished since the last call into the window, in rank order (the same
  /// window on every rank, so that every rank takes the same checkpoint decisions).
  void merge_finished();
  /// Parameters and buffers of rank 0's learner on every rank.
  void broadcast_network();
  void write_metrics_header();
  void append_metrics(const IterationMetrics& m);
  void write_curves();
  void window_stats(IterationMetrics& m) const;
  [[nodiscard]] double beta(int iteration) const;
  /// Action components the warm start imitates and executes from the expert: all, or the motion
  /// (vx, vy, vz, yaw rate).
  [[nodiscard]] int imitated_dims() const { return ppo_->imitated_dims(); }

  const TrainRequest& req_;
  TrainSettings s_;
  SingleProcess single_;
  Communicator& comm_;  ///< the job's ranks (one process: single_)
  std::vector<EpisodeStats> finished_;  ///< this rank's episodes since the last merge
  std::unique_ptr<VecEnv> env_;
  PluginPtr<Policy> expert_;
  ActorCriticNet learner_{nullptr}, behaviour_{nullptr};
  std::unique_ptr<PpoLearner> ppo_;  // learner_'s optimiser, minibatch order and learning rate
  torch::Generator gen_;        // action noise (collector thread)
  Tensor hidden_;            // behaviour's recurrent state, N x gru
  std::vector<float> expert_actions_;
  Rng mix_rng_{0};
  std::deque<EpisodeStats> window_;
  int episodes_this_iteration_ = 0;
  int own_episodes_ = 0;          ///< finished episodes with no imitation step in them
  std::vector<char> imitated_;    ///< per env: its current episode had an imitation step
  int iteration_ = 0;
  std::int64_t env_steps_ = 0;
  std::uint64_t first_episode_ = 0;
  double best_success_ = -1.0, best_return_ = -1e300;
  double wall_before_ = 0.0;  // wall time of earlier sessions of a resumed run
  int state_dim_ = 0, grid_side_ = 0, grid_cells_ = 0, critic_inputs_ = 0;
  std::vector<IterationMetrics> history_;
  std::vector<std::string> term_names_;
  Schedule schedule_;
  std::chrono::steady_clock::time_point t_start_;
  std::int64_t steps_at_start_ = 0;
};

double Trainer::beta(int iteration) const {
  const auto& w = s_.warm_start;
  if (iteration > w.iterations) return 0.0;
  if (w.iterations <= 1) return w.beta_start;
  return w.beta_start + (w.beta_end - w.beta_start) * (iteration - 1) / (w.iterations - 1);
}

Tensor Trainer::record_privileged(Rollout& ro, int t, const ObservationBatch& obs) const {
  if (critic_inputs_ == 0) return Tensor();
  Tensor priv = ro.privileged[t];
  float* p = priv.data_ptr<float>();
  for (int i = 0; i < s_.num_envs; ++i) critic_features(obs.privileged[i], p + static_cast<std::ptrdiff_t>(i) * critic_inputs_);
  return priv;
}

Tensor Trainer::value_in_return_units(ActorCriticNet& net, const Tensor& h, const Tensor& priv) const {
  auto v = net->value(h, priv);
  if (!s_.ppo.normalize_returns) return v;
  const auto& rn = *net->return_norm;
  return v * std::sqrt(rn.var.item<double>() + rn.eps_) + rn.mean.item<double>();
}

void Trainer::act(Rollout& ro, ActorCriticNet& net, int t, const ObservationBatch& obs, std::vector<float>& actions) {
  const int N = s_.num_envs;
  auto st = torch::from_blob(const_cast<float*>(obs.state), {N, state_dim_});
  ro.state[t].copy_(st);
  if (grid_cells_ > 0) ro.grid[t].copy_(torch::from_blob(const_cast<std::uint8_t*>(obs.grid), {N, grid_cells_}, torch::kUInt8));
  auto [mu, raw_log_std, h] = net->step(net->features(ro.state[t], grid_cells_ > 0 ? ro.grid[t] : Tensor()), hidden_);
  const Tensor log_std = floored_log_std(raw_log_std, s_.ppo.min_action_std);
  hidden_ = h;
  auto a = mu + log_std.exp() * torch::randn(mu.sizes(), gen_);
  ro.actions[t].copy_(a);
  ro.mu[t].copy_(mu);
  ro.log_std[t].copy_(log_std);
  ro.log_prob[t].copy_(gaussian_log_prob(a, mu, log_std));
  ro.values[t].copy_(value_in_return_units(net, h, record_privileged(ro, t, obs)));
  auto clipped = torch::clamp(a, -1.0, 1.0).contiguous();
  std::copy_n(clipped.data_ptr<float>(), actions.size(), actions.begin());
}

void Trainer::mix_expert(Rollout& ro, int t, const ObservationBatch& obs, double beta, std::vector<float>& actions) {
  expert_->act(obs, expert_actions_);
  ro.expert[t].copy_(torch::from_blob(expert_actions_.data(), {s_.num_envs, kActionDim}));
  const int taken = imitated_dims();  // the camera stays the student's with imitate: motion
  for (int i = 0; i < s_.num_envs; ++i)
    if (mix_rng_.bernoulli(beta)) std::copy_n(expert_actions_.begin() + i * kActionDim, taken, actions.begin() + i * kActionDim);
}

void Trainer::record_outcomes(Rollout& ro, int t) {
  const int N = s_.num_envs;
  const auto& rw = env_->rewards();
  auto* rp = ro.rewards[t].data_ptr<float>();
  for (int i = 0; i < N; ++i)
    rp[i] = static_cast<float>(std::clamp(rw[static_cast<std::size_t>(i)] * s_.ppo.reward_scale, -s_.ppo.reward_clip, s_.ppo.reward_clip));
  auto* dp = ro.dones[t].data_ptr<std::uint8_t>();
  std::fill(dp, dp + N, std::uint8_t{0});
  const float* vp = ro.values[t].data_ptr<float>();
  for (const EpisodeResult& e : env_->finished()) {
    dp[e.env] = 1;
    // Every episode the time limit cut, a success under the at_timeout rule too (the reference
    // bootstraps on truncation): the robot hovering at the goal would go on collecting reward.
    // ppo.bootstrap may add arrivals under the reach rule, or bootstrap the successes alone.
    if (bootstraps_value(s_.ppo, e.truncated, e.outcome == Outcome::kSuccess))
      rp[e.env] += static_cast<float>(s_.ppo.gamma) * vp[e.env];
    hidden_[e.env].zero_();
    if (expert_) expert_->reset(e.env, env_->policy_seed(e.env));
    finished_.push_back({e.outcome, e.episode_return, e.term_sums, !imitated_[static_cast<std::size_t>(e.env)]});
    imitated_[static_cast<std::size_t>(e.env)] = ro.imitation;  // the next episode's first step
  }
}

void Trainer::collect(Rollout& ro, ActorCriticNet& net, int iteration, int version) {
  torch::NoGradGuard ng;
  const int T = s_.rollout, N = s_.num_envs;
  ro.imitation = iteration <= s_.warm_start.iterations;
  ro.behaviour_iteration = version;
  const double b = ro.imitation ? beta(iteration) : 0.0;
  ro.h0.copy_(hidden_);
  imitated_.resize(static_cast<std::size_t>(N), 0);
  if (ro.imitation) std::fill(imitated_.begin(), imitated_.end(), 1);
  std::vector<float> actions(static_cast<std::size_t>(N) * kActionDim);
  for (int t = 0; t < T; ++t) {
    const ObservationBatch obs = env_->observations();
    act(ro, net, t, obs, actions);
    if (ro.imitation) mix_expert(ro, t, obs, b, actions);
    env_->step(actions);
    record_outcomes(ro, t);
  }
  // Bootstrap values of the states after the rollout.
  const ObservationBatch obs = env_->observations();
  auto st = torch::from_blob(const_cast<float*>(obs.state), {N, state_dim_}).clone();
  Tensor grid;
  if (grid_cells_ > 0) grid = torch::from_blob(const_cast<std::uint8_t*>(obs.grid), {N, grid_cells_}, torch::kUInt8).clone();
  auto [mu, log_std, h] = net->step(net->features(st, grid), hidden_);
  ro.values[T].copy_(value_in_return_units(net, h, record_privileged(ro, T, obs)));
}

void Trainer::learn(Rollout& ro, IterationMetrics& m) {
  std::unique_ptr<torch::autograd::profiler::RecordProfile> profile;  // writes its file when it ends
  if (iteration_ == req_.profile_learn_iteration && comm_.is_root())
    profile = std::make_unique<torch::autograd::profiler::RecordProfile>(
        (req_.out / fmt::format("learner_profile_{:06d}.json", iteration_)).string());
  const LearnStats l = ppo_->learn(ro, iteration_, critic_only(ro));
  profile.reset();
  m.policy_loss = l.policy_loss;
  m.value_loss = l.value_loss;
  m.kl = l.kl;
  m.entropy = l.entropy;
  m.imitation_loss = l.imitation_loss;
  m.policy_lag = l.policy_lag;
}

void Trainer::save_policy(const fs::path& file) {
  torch::serialize::OutputArchive pol;
  write_format(pol, false);
  write_network(pol, learner_);
  save_atomically(pol, file);
}

void Trainer::save_snapshot(const fs::path& out) {
  make_directories(out / "snapshots");
  save_policy(out / "snapshots" / fmt::format("policy_{:06d}.pt", iteration_));
}

void Trainer::save_checkpoint(const fs::path& file, double wall_total) {
  // Collective: every rank's episode stream and generators go into rank 0's file.
  const RankState mine{env_->next_episode(), gen_.get_state(), ppo_->minibatch_generator().get_state()};
  const auto ranks = comm_.size() > 1 ? comm_.gather_all(mine.pack()) : std::vector<std::string>{};
  if (!comm_.is_root()) return;
  torch::serialize::OutputArchive ar;
  write_format(ar, true);
  write_network(ar, learner_);
  torch::serialize::OutputArchive opt_ar;
  ppo_->optimizer().save(opt_ar);
  ar.write("optimizer", opt_ar);
  ar.write("trainer", torch::tensor({static_cast<double>(iteration_), static_cast<double>(env_steps_),
                                     static_cast<double>(mine.next_episode), ppo_->rl_learning_rate(), best_success_,
                                     best_return_, wall_total},
                                    torch::kDouble),
           true);
  ar.write("generator", mine.generator, true);
  ar.write("learn_generator", mine.learn_generator, true);
  // The statistics window (the same on every rank), so that a resumed run's first rows, its best
  // checkpoint and its manifest figures average the same episodes as an uninterrupted run's.
  ar.write("window", bytes_tensor(pack_episodes({window_.begin(), window_.end()})), true);
  ar.write("own_episodes", torch::tensor({static_cast<std::int64_t>(own_episodes_)}, torch::kLong), true);
  if (comm_.size() > 1) {  // a one-process checkpoint has none of these: it reads as before
    ar.write("ranks", torch::tensor({static_cast<std::int64_t>(comm_.size())}, torch::kLong), true);
    for (int r = 1; r < comm_.size(); ++r) {
      const auto& b = ranks[static_cast<std::size_t>(r)];
      ar.write(fmt::format("rank{}_state", r), bytes_tensor(b), true);
    }
  }
  save_atomically(ar, file);
}

bool Trainer::load_into_learner(torch::serialize::InputArchive& ar, const fs::path& file, const char* what,
                                const char* hint, bool actor_may_differ_in_critic) {
  auto net = load_network(ar, file);
  const bool whole = same_shape(net->shape, learner_->shape);
  if (!whole && !(actor_may_differ_in_critic && same_actor(net->shape, learner_->shape)))
    throw Error(fmt::format("{}: {} ({}) does not match the run's ({}); {}", file.string(), what,
                            describe_shape(net->shape), describe_shape(learner_->shape), hint));
  copy_network(learner_, net, !whole);
  return whole;
}

void Trainer::init_network(const fs::path& file) {
  bool is_checkpoint = false;
  auto ar = open_policy_archive(file, &is_checkpoint);
  const bool with_critic = load_into_learner(
      ar, file, "--init: the file's network",
      "give the run the file's network settings (--config / -t network.KEY=VALUE) and the observation it was trained on",
      /*actor_may_differ_in_critic=*/true);
  // The file may change later (a checkpoint of a run that goes on): record what it held.
  std::string origin = "a policy file";
  Tensor st;
  if (is_checkpoint && ar.try_read("trainer", st, true) && st.numel() >= 2)
    origin = fmt::format("a checkpoint at iteration {}, {} env steps", static_cast<long long>(st[0].item<double>()),
                         static_cast<long long>(st[1].item<double>()));
  if (!with_critic) {
    origin += "; its actor only (its critic takes other inputs: the run's starts fresh)";
    if (s_.warm_start.critic_iterations == 0 && comm_.is_root())
      std::cerr << "apnav train: --init " << file.string()
                << ": the file's critic takes other inputs, the run's starts fresh; consider -t warm_start.critic_iterations=N\n";
  }
  if (comm_.is_root()) write_file_atomically(req_.out / "init.txt", fmt::format("{}\n{}\n", fs::absolute(file).string(), origin));
}

void Trainer::load_checkpoint(const fs::path& file) {
  bool is_checkpoint = false;
  auto ar = open_policy_archive(file, &is_checkpoint);
  if (!is_checkpoint) throw Error(file.string() + ": a policy file, not a training checkpoint");
  load_into_learner(ar, file, "the checkpoint's network", "the run's settings differ: train.yaml network / scenario observation");
  try {
    torch::serialize::InputArchive opt_ar;
    ar.read("optimizer", opt_ar);
    ppo_->optimizer().load(opt_ar);
    Tensor st, g, lg, ranks;
    ar.read("trainer", st, true);
    ar.read("generator", g, true);
    ar.read("learn_generator", lg, true);
    if (st.numel() != 7) throw std::runtime_error("trainer record has " + std::to_string(st.numel()) + " values, expected 7");
    const std::int64_t written_by = ar.try_read("ranks", ranks, true) && ranks.numel() == 1 ? ranks.item<std::int64_t>() : 1;
    if (written_by != comm_.size())
      throw Error(fmt::format("{}: written by a run of {} rank{}, resumed with {}: resume with the same number of ranks "
                              "(mpirun -np {}), or start a new --out (--init {} keeps the network)",
                              file.string(), written_by, written_by == 1 ? "" : "s", comm_.size(), written_by,
                              file.string()));
    auto a = st.accessor<double, 1>();
    iteration_ = static_cast<int>(a[0]);
    env_steps_ = static_cast<std::int64_t>(a[1]);
    first_episode_ = static_cast<std::uint64_t>(a[2]);
    ppo_->set_rl_learning_rate(a[3]);
    best_success_ = a[4];
    best_return_ = a[5];
    wall_before_ = a[6];
    if (comm_.rank() > 0) {
      Tensor mine;
      ar.read(fmt::format("rank{}_state", comm_.rank()), mine, true);
      const auto r = RankState::unpack(tensor_bytes(mine));
      first_episode_ = r.next_episode;
      g = r.generator;
      lg = r.learn_generator;
    }
    gen_.set_state(g);
    ppo_->minibatch_generator().set_state(lg);
    // Checkpoints written before the window was kept have none: the window starts empty, as it did.
    Tensor window, own;
    if (ar.try_read("window", window, true)) {
      const auto episodes = unpack_episodes(tensor_bytes(window));
      window_.assign(episodes.begin(), episodes.end());
      while (static_cast<int>(window_.size()) > s_.stats_window) window_.pop_front();
    }
    if (ar.try_read("own_episodes", own, true) && own.numel() == 1) own_episodes_ = static_cast<int>(own.item<std::int64_t>());
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": corrupt checkpoint (" + std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  } catch (const std::runtime_error& e) {
    throw Error(file.string() + ": corrupt checkpoint (" + e.what() + ")");
  }
}

void Trainer::merge_finished() {
  const auto all = comm_.gather_all(pack_episodes(finished_));
  finished_.clear();
  for (const auto& bytes : all)
    for (auto& e : unpack_episodes(bytes)) {
      own_episodes_ += e.own;
      window_.push_back(std::move(e));
      if (static_cast<int>(window_.size()) > s_.stats_window) window_.pop_front();
      ++episodes_this_iteration_;
    }
}

void Trainer::broadcast_network() {
  if (comm_.size() == 1) return;
  torch::NoGradGuard ng;
  auto send = [&](Tensor t) {
    auto c = t.contiguous();
    std::string b(reinterpret_cast<const char*>(c.data_ptr()), static_cast<std::size_t>(c.nbytes()));
    comm_.broadcast(b, 0);
    if (b.size() != static_cast<std::size_t>(c.nbytes())) throw Error("train: the ranks' networks differ in size");
    std::memcpy(c.data_ptr(), b.data(), b.size());
    if (!c.is_same(t)) t.copy_(c);
  };
  for (auto& p : learner_->parameters()) send(p);
  for (auto& b : learner_->buffers()) send(b);
}

std::vector<std::string> metric_columns(const std::vector<std::string>& terms) {
  std::vector<std::string> c{"iteration", "env_steps", "wall_s", "env_steps_per_s", "phase", "episodes",
                             "success_rate", "crash_rate", "timeout_rate", "return"};
  for (const auto& t : terms) c.push_back("return_" + t);
  for (const char* k : {"policy_loss", "value_loss", "kl", "entropy", "imitation_loss", "learning_rate", "policy_lag",
                        "collect_s", "learn_s"})
    c.emplace_back(k);
  return c;
}

void Trainer::write_metrics_header() {
  std::ofstream out(req_.out / "metrics.csv");
  const auto cols = metric_columns(term_names_);
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << "\n" << std::flush;
  if (!out) throw Error((req_.out / "metrics.csv").string() + ": cannot write (disk full?)");
}

void Trainer::append_metrics(const IterationMetrics& m) {
  std::ofstream out(req_.out / "metrics.csv", std::ios::app);
  out << fmt::format("{},{},{:.1f},{:.1f},{},{},{:.4f},{:.4f},{:.4f},{:.4f}", m.iteration, m.env_steps, m.wall_s,
                     m.env_steps_per_s, m.phase, m.episodes, m.success_rate, m.crash_rate, m.timeout_rate, m.episode_return);
  for (double v : m.term_returns) out << fmt::format(",{:.4f}", v);
  out << fmt::format(",{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.2f},{:.3f},{:.3f}\n", m.policy_loss, m.value_loss,
                     m.kl, m.entropy, m.imitation_loss, m.learning_rate, m.policy_lag, m.collect_s, m.learn_s);
  out << std::flush;
  if (!out) throw Error((req_.out / "metrics.csv").string() + ": cannot write (disk full?); --resume continues from the last checkpoint");
}

/// Reads metrics.csv back (for curves of a resumed run), keeping rows up to `last_iteration`, and
/// rewrites it without the rows of iterations the checkpoint does not hold.
std::vector<IterationMetrics> reload_metrics(const fs::path& file, int last_iteration, const std::vector<std::string>& terms) {
  const auto columns = metric_columns(terms);
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  std::vector<IterationMetrics> rows;
  std::ifstream in(file);
  std::string header, line, kept;
  if (!std::getline(in, header)) return rows;
  kept = header + "\n";
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != columns.size()) continue;  // a line cut by the kill
    IterationMetrics m;
    try {
      m.iteration = std::stoi(f[col("iteration")]);
      if (m.iteration > last_iteration) continue;
      m.env_steps = std::stoll(f[col("env_steps")]);
      m.wall_s = std::stod(f[col("wall_s")]);
      m.env_steps_per_s = std::stod(f[col("env_steps_per_s")]);
      m.phase = f[col("phase")];
      m.success_rate = std::stod(f[col("success_rate")]);
      m.crash_rate = std::stod(f[col("crash_rate")]);
      m.timeout_rate = std::stod(f[col("timeout_rate")]);
      m.episode_return = std::stod(f[col("return")]);
      m.kl = std::stod(f[col("kl")]);
      m.learning_rate = std::stod(f[col("learning_rate")]);
      for (const auto& t : terms) m.term_returns.push_back(std::stod(f[col("return_" + t)]));  // for curves.png
    } catch (const std::exception&) {
      continue;
    }
    rows.push_back(m);
    kept += line + "\n";
  }
  in.close();
  write_file_atomically(file, kept);
  return rows;
}

void Trainer::write_curves() {
  CurveSeries success{"success", {}, {}, {44, 160, 44}}, crash{"crash", {}, {}, {214, 39, 40}},
      timeout{"timeout", {}, {}, {127, 127, 127}}, ret{"return", {}, {}, {31, 119, 180}},
      sps{"env steps/s", {}, {}, {148, 103, 189}}, lr{"log10 lr", {}, {}, {255, 127, 14}}, kl{"KL", {}, {}, {23, 190, 207}};
  for (const auto& m : history_) {
    const double e = static_cast<double>(m.env_steps);
    for (auto* s : {&success, &crash, &timeout, &ret, &sps, &lr, &kl}) s->x.push_back(e);
    success.y.push_back(m.success_rate);
    crash.y.push_back(m.crash_rate);
    timeout.y.push_back(m.timeout_rate);
    ret.y.push_back(m.episode_return);
    sps.y.push_back(m.env_steps_per_s);
    lr.y.push_back(std::log10(std::max(m.learning_rate, 1e-12)));
    kl.y.push_back(m.kl);
  }
  // Each reward term's mean sum per episode: how much of the return each pays (n_t against progress).
  static constexpr std::array<std::array<unsigned char, 3>, 6> kTermColours{
      {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189}, {140, 86, 75}}};
  std::vector<CurveSeries> terms;
  for (std::size_t k = 0; k < term_names_.size(); ++k) {
    CurveSeries t{term_names_[k], {}, {}, kTermColours[k % kTermColours.size()]};
    for (const auto& m : history_)
      if (k < m.term_returns.size()) {
        t.x.push_back(static_cast<double>(m.env_steps));
        t.y.push_back(m.term_returns[k]);
      }
    terms.push_back(std::move(t));
  }
  std::vector<CurvePanel> panels{{"episode outcomes (last " + std::to_string(s_.stats_window) + " episodes)", {success, crash, timeout}, true},
                                 {"mean episode return", {ret}, false},
                                 {"reward terms: mean sum per episode", terms, false},
                                 {"KL(new || behaviour)", {kl}, false},
                                 {"learning rate", {lr}, false},
                                 {"throughput", {sps}, false}};
  write_curves_png(panels, "env steps", req_.out / "curves.png");
}

void Trainer::window_stats(IterationMetrics& m) const {
  m.term_returns.assign(term_names_.size(), 0.0);
  if (window_.empty()) return;
  double n = static_cast<double>(window_.size());
  for (const auto& e : window_) {
    m.success_rate += e.outcome == Outcome::kSuccess;
    m.crash_rate += e.outcome == Outcome::kCrash;
    m.timeout_rate += e.outcome == Outcome::kTimeout;
    m.episode_return += e.ret;
    for (std::size_t k = 0; k < e.terms.size() && k < m.term_returns.size(); ++k) m.term_returns[k] += e.terms[k];
  }
  m.success_rate /= n;
  m.crash_rate /= n;
  m.timeout_rate /= n;
  m.episode_return /= n;
  for (double& v : m.term_returns) v /= n;
}

Trainer::Schedule Trainer::plan_threads() const {
  // The ranks on one machine share its cores; a rank a launcher bound to cores has those.
  const int allowed = ThreadPool::hardware_threads(), machine = ThreadPool::machine_threads();
  const int cores = allowed < machine ? allowed : std::max(1, allowed / comm_.local_size());
  if (comm_.is_root() && allowed < machine && allowed * comm_.local_size() < machine)
    std::cerr << fmt::format("apnav train: this process may run on {} of the machine's {} cores (bound by taskset or the "
                             "MPI launcher); under mpirun with fewer ranks than cores, add --bind-to none\n",
                             allowed, machine);
  Schedule sc;
  sc.threads = std::clamp(s_.threads > 0 ? s_.threads : cores, 1, cores);
  sc.appo = s_.mode == "appo" && sc.threads >= 2;
  sc.learner_threads = std::max(1, sc.threads / 2);  // never more compute threads than cores
  return sc;
}

void Trainer::seed_rank() {
  // Every rank starts from the same network (rank 0's, broadcast later) and draws its own noise,
  // minibatches and episodes (rank r of K: episodes r, r + K, ...). Rank 0 draws what one process does.
  torch::manual_seed(s_.seed);
  gen_ = at::detail::createCPUGenerator(rank_seed(s_.seed));
  mix_rng_.seed(rank_seed(derive_seed(s_.seed, 77)));
  first_episode_ = static_cast<std::uint64_t>(comm_.rank());
}

void Trainer::probe_sizes() {
  VecEnv::Options probe;
  probe.num_envs = 1;
  probe.threads = 1;
  VecEnv e(*req_.scenario, *req_.robot, probe);
  e.reset();
  const auto obs = e.observations();
  state_dim_ = obs.state_dim;
  grid_cells_ = obs.grid ? obs.grid_cells : 0;
  grid_side_ = static_cast<int>(std::lround(std::cbrt(static_cast<double>(grid_cells_))));
  if (s_.network.critic == "privileged" && obs.privileged == nullptr)
    throw ConfigError("train.network.critic: privileged needs the simulator's ground truth, which this env does not give");
  term_names_ = e.reward_terms();
}

void Trainer::build_networks() {
  learner_ = ActorCriticNet(shape_for(s_.network, state_dim_, grid_side_));
  critic_inputs_ = learner_->shape.critic_inputs;
  behaviour_ = schedule_.appo ? ActorCriticNet(learner_->shape) : learner_;
  ppo_ = std::make_unique<PpoLearner>(learner_, s_, PpoLearner::Dims{state_dim_, grid_side_, grid_cells_, critic_inputs_},
                                      comm_, rank_seed(derive_seed(s_.seed, 78)));
}

void Trainer::restore_or_start(const RunDirectory& dir) {
  const bool root = comm_.is_root();
  if (req_.resume) {
    load_checkpoint(dir.latest_checkpoint());
    if (root) history_ = reload_metrics(dir.metrics(), iteration_, term_names_);
  } else {
    if (!req_.init.empty()) init_network(req_.init);
    if (root) write_metrics_header();
  }
  broadcast_network();
  if (!req_.resume && req_.snapshot_every > 0 && root) save_snapshot(dir.root());  // iteration 0: the network the run starts from
  if (schedule_.appo) copy_network(behaviour_, learner_);
}

void Trainer::start_expert() {
  if (s_.warm_start.iterations <= iteration_) return;
  config::Node cfg = config::Node::map({"train settings: warm_start"});
  if (!s_.warm_start.expert_camera.empty()) cfg.set("camera", config::Node::scalar(s_.warm_start.expert_camera));
  select_policy(*req_.scenario, *req_.registry, s_.warm_start.expert, expert_, cfg);
  expert_->configure(s_.num_envs);
  expert_actions_.assign(static_cast<std::size_t>(s_.num_envs) * kActionDim, 0.0f);
}

void Trainer::make_env() {
  VecEnv::Options vo;
  vo.num_envs = s_.num_envs;
  vo.threads = schedule_.collector_threads();
  vo.first_episode = first_episode_;
  vo.episode_stride = static_cast<std::uint64_t>(comm_.size());
  // Maps whose products neither the rewards, the observation nor the expert read (the measures an
  // evaluation reports) would cost time and change nothing the run learns from.
  vo.skip_unread_mappers = true;
  vo.extra_reads = expert_ ? expert_->reads() : perception_product::kNone;
  env_ = std::make_unique<VecEnv>(*req_.scenario, *req_.robot, vo);
  if (comm_.is_root() && req_.progress && !env_->skipped_mappers().empty()) {
    std::string names;
    for (const auto& m : env_->skipped_mappers()) names += (names.empty() ? "" : ", ") + m;
    std::cerr << "apnav train: not run while training (nothing the run learns from reads them): " << names << "\n";
  }
  env_->reset();
  for (int i = 0; i < s_.num_envs; ++i)
    if (expert_) expert_->reset(i, env_->policy_seed(i));
  hidden_ = torch::zeros({s_.num_envs, s_.network.gru});
}

TrainResult Trainer::run() {
  if (!req_.scenario || !req_.robot || !req_.registry) throw Error("train_policy: scenario, robot and registry are required");
  if (auto err = s_.validate(); !err.empty()) throw ConfigError("train: " + err);
  if (auto err = s_.network.validate(); !err.empty()) throw ConfigError("train.network: " + err);
  schedule_ = plan_threads();
  set_compute_threads(schedule_.collector_threads());
  RunDirectory dir(req_.out, comm_);
  // Both texts are parsed as from no file ("(as saved)" names none), so their relative paths resolve
  // alike, against the working directory, and compare equal when they name the same file.
  const auto reresolve = [this](const std::string& name, const std::string& saved) {
    const config::Node tree = config::parse_yaml(saved, (req_.out / name).string() + " (as saved)");
    if (name == "scenario.yaml") return config::to_yaml(Scenario::from_tree(tree, *req_.registry).resolved());
    return config::to_yaml(config::Writer::write(config::parse<TrainSettings>(tree, "")));
  };
  // The budget says where a run stops, not what it learns: a resume may move it (train on past the
  // first budget, or stop sooner). The rest is compared at the saved budget, and the record then
  // takes the new one.
  TrainSettings as_compared = s_;
  const std::int64_t saved_budget = req_.resume && comm_.is_root() ? saved_env_steps(req_.out / "train.yaml") : 0;
  if (saved_budget > 0) as_compared.env_steps = saved_budget;
  dir.open(req_.resume, config::to_yaml(req_.scenario->resolved()), config::to_yaml(config::Writer::write(as_compared)),
           reresolve);
  if (saved_budget > 0 && saved_budget != s_.env_steps) {
    // A raised budget is the run's from now on; a lowered one stops this session sooner.
    const bool raised = s_.env_steps > saved_budget;
    if (raised) write_file_atomically(req_.out / "train.yaml", config::to_yaml(config::Writer::write(s_)));
    std::cerr << fmt::format("apnav train: {}: env_steps {} -> {} ({}; nothing else changed)\n",
                             (req_.out / "train.yaml").string(), saved_budget, s_.env_steps,
                             raised ? "the run's budget from now on" : "this session stops there; the record keeps its budget");
  }
  seed_rank();
  probe_sizes();
  build_networks();
  restore_or_start(dir);
  start_expert();
  make_env();
  return loop(dir);
}

TrainResult Trainer::loop(const RunDirectory& dir) {
  const std::int64_t per_iteration = static_cast<std::int64_t>(s_.rollout) * s_.num_envs * comm_.size();  // all ranks'
  Rollout buf[2];
  for (auto& b : buf) b.allocate(s_.rollout, s_.num_envs, state_dim_, grid_cells_, s_.network.gru, critic_inputs_);
  t_start_ = std::chrono::steady_clock::now();
  steps_at_start_ = env_steps_;
  int cur = 0;
  double collect_s = 0;
  {
    const double t0 = now_s();
    collect(buf[cur], behaviour_, iteration_ + 1, iteration_);
    collect_s = now_s() - t0;
  }
  int done_here = 0;
  while (env_steps_ < s_.env_steps && (req_.max_iterations < 0 || done_here < req_.max_iterations)) {
    ++iteration_;
    ++done_here;
    IterationMetrics m;
    m.iteration = iteration_;
    m.phase = buf[cur].imitation ? "dagger" : (critic_only(buf[cur]) ? "critic" : "rl");
    ppo_->begin_iteration(buf[cur].imitation);
    episodes_this_iteration_ = 0;
    const double t_iter = now_s();
    const bool more = env_steps_ + per_iteration < s_.env_steps &&
                      (req_.max_iterations < 0 || done_here < req_.max_iterations);
    learn_and_collect(buf, cur, collect_s, more, m);
    if (expert_ && iteration_ >= s_.warm_start.iterations) expert_.reset();  // imitation over
    env_steps_ += per_iteration;
    m.env_steps = env_steps_;
    m.wall_s = wall_before_ + now_s();
    // Steady state: one iteration's wall time covers learning one rollout and collecting the next.
    // The last iteration collects nothing, so its rollout's collection time is added back.
    double iteration_wall = now_s() - t_iter;
    if (!more) iteration_wall = schedule_.appo ? std::max(iteration_wall, m.collect_s) : iteration_wall + m.collect_s;
    m.env_steps_per_s = static_cast<double>(per_iteration) / std::max(1e-9, iteration_wall);
    m.learning_rate = m.phase == "dagger" ? s_.warm_start.learning_rate : ppo_->rl_learning_rate();
    finish_iteration(m, dir, more);
  }
  TrainResult result;
  result.iterations = iteration_;
  result.env_steps = env_steps_;
  result.best_success = best_success_;
  result.policy = dir.policy();
  return result;
}

void Trainer::learn_and_collect(Rollout (&buf)[2], int& cur, double& collect_s, bool more, IterationMetrics& m) {
  if (!schedule_.appo) {
    const double t0 = now_s();
    learn(buf[cur], m);
    m.learn_s = now_s() - t0;
    m.collect_s = collect_s;
    if (more) {
      const double t1 = now_s();
      collect(buf[cur], behaviour_, iteration_ + 1, iteration_);
      collect_s = now_s() - t1;
    }
    return;
  }
  // Learn on this rollout while the next is collected with the current behaviour policy.
  std::exception_ptr learn_error;
  double learn_s = 0;
  std::thread learner([&] {
    try {
      set_compute_threads(schedule_.learner_threads);  // this thread's LibTorch team
      const double t0 = now_s();
      learn(buf[cur], m);
      learn_s = now_s() - t0;
    } catch (...) {
      learn_error = std::current_exception();
    }
  });
  double c_s = 0;
  std::exception_ptr collect_error;
  if (more) {
    try {
      const double t0 = now_s();
      collect(buf[1 - cur], behaviour_, iteration_ + 1, iteration_ - 1);
      c_s = now_s() - t0;
    } catch (...) {
      collect_error = std::current_exception();
    }
  }
  learner.join();
  if (learn_error) std::rethrow_exception(learn_error);
  if (collect_error) std::rethrow_exception(collect_error);
  copy_network(behaviour_, learner_);
  m.collect_s = collect_s;
  m.learn_s = learn_s;
  collect_s = c_s;
  cur = 1 - cur;
}

void Trainer::finish_iteration(IterationMetrics& m, const RunDirectory& dir, bool more) {
  const bool root = comm_.is_root();
  merge_finished();
  m.episodes = episodes_this_iteration_;
  window_stats(m);
  if (root) {
    history_.push_back(m);
    append_metrics(m);
  }
  // Best: the highest success rate over a full window (ties: the higher return), counted only
  // once the window holds no episode that the expert took part in.
  const bool full = static_cast<int>(window_.size()) >= s_.stats_window && own_episodes_ >= s_.stats_window;
  if (full && (m.success_rate > best_success_ || (m.success_rate == best_success_ && m.episode_return > best_return_))) {
    best_success_ = m.success_rate;
    best_return_ = m.episode_return;
    save_checkpoint(dir.best_checkpoint(), wall_before_ + now_s());
    if (root) save_policy(dir.best_policy());
  }
  if (root && req_.snapshot_every > 0 && iteration_ % req_.snapshot_every == 0) save_snapshot(dir.root());
  if (iteration_ % s_.checkpoint_every == 0 || !more) {
    save_checkpoint(dir.latest_checkpoint(), wall_before_ + now_s());
    if (root) {
      save_policy(dir.policy());
      write_curves();
    }
  }
  if (req_.on_iteration) req_.on_iteration(m);
  if (req_.progress && root) {
    const double rate = static_cast<double>(env_steps_ - steps_at_start_) / std::max(1e-9, now_s());
    const double eta = static_cast<double>(s_.env_steps - env_steps_) / std::max(1e-9, rate);
    std::cerr << fmt::format("iter {} [{}] {}/{} env steps ({:.1f} %)  {:.0f} steps/s  success {:.1f} % crash {:.1f} % "
                             "return {:.2f}  kl {:.4f} lr {:.1e}  ETA {}\n",
                             iteration_, m.phase, env_steps_, s_.env_steps, 100.0 * env_steps_ / s_.env_steps, rate,
                             100 * m.success_rate, 100 * m.crash_rate, m.episode_return, m.kl, m.learning_rate,
                             format_duration(eta));
  }
}

}  // namespace

TrainResult train_policy(const TrainRequest& request) {
  Trainer t(request);
  return t.run();
}

}  // namespace apnav::learning
