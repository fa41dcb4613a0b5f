// The learner: GAE, the PPO loss terms, the KL-adaptive rule, normaliser statistics, the GRU state
// at episode boundaries, checkpoint round trips, resume after a kill, bad files, and a small seeded
// learning run that must improve its success rate.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include <c10/core/CPUAllocator.h>

#include "../fuzz/policy_input.hpp"
#include "../learning/src/caching_cpu_allocator.hpp"
#include "../learning/src/flop_count.hpp"
#include "../learning/src/conv3d_same.hpp"
#include "../learning/src/max_pool3d.hpp"
#include "../learning/src/policy_file.hpp"
#include "../learning/src/ppo_learner.hpp"
#include "../learning/src/ppo_loss.hpp"
#include "apnav/error.hpp"
#include "apnav/learning/actor_critic.hpp"
#include "apnav/learning/train.hpp"
#include "apnav/sim/critic_features.hpp"
#include "apnav/sim/vec_env.hpp"
#include "sim_support.hpp"

using ::testing::AllOf;
using ::testing::HasSubstr;
namespace L = apnav::learning;
namespace fs = std::filesystem;

namespace {

// A small, cheap task: an empty 5-6 m corridor, no maps (so no proximity and exploration terms),
// the pooled depth encoder.
std::string small_task_yaml() {
  return "extends: " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml\n"
         "name: small_task\n"
         "env: {episode_timeout_s: 8}\n"
         "world: {plugin: apnav.world.corridor, num_obstacles: 0, lower_min: [0, 0, 0], lower_max: [0, 0, 0],\n"
         "        upper_min: [5, 3, 2.5], upper_max: [6, 3.5, 3], ceiling: true}\n"
         "mapping: ~\n"
         "rewards: {info_gain: ~, proximity: ~}\n";
}

fs::path write_small_task(const apnav::test::TempDir& d) { return d.write("small_task.yaml", small_task_yaml()); }

L::TrainSettings small_settings() {
  L::TrainSettings s;
  s.mode = "ppo";
  s.num_envs = 8;
  s.rollout = 16;
  s.ppo.minibatches = 2;
  s.ppo.epochs = 2;
  s.env_steps = 1'000'000;
  s.checkpoint_every = 1;
  s.stats_window = 8;
  s.network.mlp = {64, 64};
  s.network.gru = 32;
  return s;
}

L::ActorCriticShape tiny_shape(int grid_side = 0) {
  L::ActorCriticShape s;
  s.state_dim = 5;
  s.grid_side = grid_side;
  s.grid_channels = {4};
  s.blocks = 1;
  s.mlp = {16};
  s.gru = 8;
  return s;
}

fs::path save_policy(L::ActorCriticNet& net, const fs::path& file) {
  torch::serialize::OutputArchive ar;
  L::write_format(ar, false);
  L::write_network(ar, net);
  L::save_atomically(ar, file);
  return file;
}

/// The network a policy or checkpoint file holds.
L::ActorCriticNet net_of(const fs::path& f) {
  auto ar = L::open_policy_archive(f);
  return L::load_network(ar, f);
}

/// The largest absolute difference between two files' weights (same shape).
double max_weight_difference(const fs::path& a, const fs::path& b) {
  const auto pb = net_of(b)->named_parameters();
  double d = 0;
  for (const auto& p : net_of(a)->named_parameters())
    d = std::max(d, (p.value() - pb[p.key()]).abs().max().item<double>());
  return d;
}

/// The small task loaded, and a training request for it (small settings, no progress line).
struct SmallTaskRun {
  apnav::test::TempDir dir;
  fs::path scenario_file = write_small_task(dir);
  apnav::PluginRegistry& registry = apnav::test::builtin_registry();
  apnav::Scenario scenario = apnav::Scenario::load(scenario_file, {}, registry);
  apnav::RobotModel robot = apnav::RobotModel::load(scenario.spec().robot);
  L::TrainRequest request() {
    L::TrainRequest r;
    r.scenario = &scenario;
    r.robot = &robot;
    r.registry = &registry;
    r.settings = small_settings();
    r.out = dir.path() / "run";
    r.progress = false;
    return r;
  }
};

std::vector<std::string> lines_of(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST(Gae, MatchesHandComputation) {
  // 3 steps, 2 envs; env 1's episode ends at step 1.
  const float rewards[] = {1, 2, 0.5f, -1, 1, 3};
  const float values[] = {0.5f, 1, 1, 2, 2, 0.5f, 4, 5};  // 4 rows: the last bootstraps
  const std::uint8_t dones[] = {0, 0, 0, 1, 0, 0};
  float adv[6], ret[6];
  const double g = 0.9, l = 0.8;
  L::compute_gae(3, 2, rewards, values, dones, g, l, adv, ret);
  // env 0: deltas d2 = 1 + .9*4 - 2 = 2.6, d1 = .5 + .9*2 - 1 = 1.3, d0 = 1 + .9*1 - .5 = 1.4
  const double a02 = 2.6, a01 = 1.3 + g * l * a02, a00 = 1.4 + g * l * a01;
  EXPECT_NEAR(adv[4], a02, 1e-5);
  EXPECT_NEAR(adv[2], a01, 1e-5);
  EXPECT_NEAR(adv[0], a00, 1e-5);
  // env 1: d2 = 3 + .9*5 - .5 = 7; step 1 ends the episode: d1 = -1 - 2 = -3 (no bootstrap, no carry);
  // d0 = 2 + .9*2 - 1 = 2.8, a0 = 2.8 + .72 * -3
  EXPECT_NEAR(adv[5], 7.0, 1e-5);
  EXPECT_NEAR(adv[3], -3.0, 1e-5);
  EXPECT_NEAR(adv[1], 2.8 + g * l * -3.0, 1e-5);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(ret[k], adv[k] + values[k], 1e-5);
}

TEST(ValueBootstrap, EachRuleBootstrapsItsEpisodeEndsAndNoneWhenOff) {
  L::PpoSettings s;  // the default, time_limit: what the time limit cut, nothing that ended by itself
  struct End {
    const char* what;
    bool truncated, success;
  };
  const End timeout{"a time-out", true, false}, at_limit{"a success at the time limit", true, true},
      arrival{"an arrival", false, true}, crash{"a crash", false, false};
  auto check = [&](const End& e, bool expected) {
    EXPECT_EQ(L::bootstraps_value(s, e.truncated, e.success), expected) << s.bootstrap << ": " << e.what;
  };
  for (const End& e : {timeout, at_limit}) check(e, true);
  for (const End& e : {arrival, crash}) check(e, false);
  s.bootstrap = "time_limit_and_arrival";
  for (const End& e : {timeout, at_limit, arrival}) check(e, true);
  check(crash, false);
  s.bootstrap = "goal";  // a time-out ends the return as a crash does
  for (const End& e : {at_limit, arrival}) check(e, true);
  for (const End& e : {timeout, crash}) check(e, false);
  s.value_bootstrap = false;
  for (const End& e : {timeout, at_limit, arrival, crash}) check(e, false);
  L::TrainSettings t;
  t.ppo = s;
  EXPECT_NE(t.validate().find("ppo.bootstrap: goal needs ppo.value_bootstrap: true"), std::string::npos) << t.validate();
  t.ppo.value_bootstrap = true;
  EXPECT_EQ(t.validate(), "");
}

TEST(KlAdaptive, LowersRaisesAndClampsTheLearningRate) {
  L::PpoSettings s;
  s.kl_target = 0.016;
  s.lr_min = 1e-6;
  s.lr_max = 1e-2;
  EXPECT_DOUBLE_EQ(L::kl_adaptive_learning_rate(1e-4, 0.05, s), 1e-4 / 1.5);   // > 2 x target
  EXPECT_DOUBLE_EQ(L::kl_adaptive_learning_rate(1e-4, 0.001, s), 1e-4 * 1.5);  // < 0.5 x target
  EXPECT_DOUBLE_EQ(L::kl_adaptive_learning_rate(1e-4, 0.016, s), 1e-4);        // in the band
  EXPECT_DOUBLE_EQ(L::kl_adaptive_learning_rate(1.2e-6, 1.0, s), 1e-6);        // floor
  EXPECT_DOUBLE_EQ(L::kl_adaptive_learning_rate(9e-3, 0.0, s), 1e-2);          // cap
  s.lr_schedule = "constant";
  EXPECT_DOUBLE_EQ(L::kl_adaptive_learning_rate(1e-4, 1.0, s), 1e-4);
}

TEST(RunningNorm, StatisticsEqualThoseOfAllBatchesTogether) {
  torch::manual_seed(3);
  L::RunningNorm n(std::vector<std::int64_t>{3});
  auto a = torch::randn({50, 3}) * 2 + 1, b = torch::randn({30, 3}) * 0.5 - 4;
  n->update(a);
  n->update(b);
  auto all = torch::cat({a, b}).to(torch::kDouble);
  // The prior count (1e-4) barely moves the result.
  EXPECT_TRUE(torch::allclose(n->mean, all.mean(0), 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(n->var, all.var(0, false), 1e-3, 1e-3));
  auto z = n->forward(torch::tensor({{1000.f, 0.f, -1000.f}}));
  EXPECT_FLOAT_EQ(z[0][0].item<float>(), 5.0f);  // clipped to +-5
  EXPECT_FLOAT_EQ(z[0][2].item<float>(), -5.0f);
}

TEST(RunningNorm, ByteGridsGetTheStatisticsAndValuesOfTheirFloatCopies) {
  // Occupancy grids (bytes) take a one-pass path: exact sums per cell, no double copy of the rollout.
  torch::manual_seed(5);
  auto grid = torch::randint(0, 3, {300, 1, 3, 3, 3}, torch::kUInt8);
  grid.select(2, 0).fill_(255);  // a third of the cells at the largest byte, the same in every row
  grid.narrow(0, 0, 7).select(2, 1).fill_(1);
  apnav::SingleProcess one;
  L::RunningNorm bytes(std::vector<std::int64_t>{1, 3, 3, 3}), floats(std::vector<std::int64_t>{1, 3, 3, 3});
  for (int batch = 0; batch < 2; ++batch) {
    const auto x = grid.narrow(0, 150 * batch, 150);
    L::update_normalizer(*bytes, x, one);
    L::update_normalizer(*floats, x.to(torch::kFloat), one);
  }
  EXPECT_TRUE(torch::allclose(bytes->mean, floats->mean, 1e-13, 0));
  EXPECT_TRUE(torch::allclose(bytes->var, floats->var, 1e-12, 1e-15));
  // Normalised, the byte path's values are exactly those of the float copy through forward().
  const auto rows = grid.reshape({300, 27});
  EXPECT_TRUE(torch::equal(bytes->forward_grid(rows, 3), bytes->forward(grid.to(torch::kFloat))));
}

TEST(MaxPool3d, ValuesIndicesAndGradientsAreLibTorchs) {
  // The three-pass pooling of the paper's 3-D encoder against torch::max_pool3d: ties (small
  // integers), NaNs, windows of -inf only, odd and even sizes, three kernel settings.
  torch::manual_seed(11);
  for (const auto& [k, s, p] : {std::tuple{3, 2, 1}, std::tuple{2, 2, 0}, std::tuple{3, 1, 1}}) {
    for (const std::vector<std::int64_t>& shape : {std::vector<std::int64_t>{3, 4, 21, 21, 21}, {2, 3, 6, 7, 5}, {1, 2, 2, 3, 4}}) {
      for (int kind = 0; kind < 3; ++kind) {
        auto x = kind == 0 ? torch::randn(shape) : torch::randint(0, 3, shape).to(torch::kFloat);
        if (kind == 2) {  // NaNs here and there, and a corner of -inf
          auto flat = x.view(-1);
          flat.index_put_({torch::randint(0, flat.numel(), {flat.numel() / 20})}, NAN);
          x.narrow(2, 0, 2).narrow(3, 0, 2).narrow(4, 0, 2).fill_(-INFINITY);
        }
        SCOPED_TRACE(::testing::Message() << "kernel " << k << " stride " << s << " padding " << p << " shape "
                                          << x.sizes() << " kind " << kind);
        const auto [ref, ref_index] = torch::max_pool3d_with_indices(x, k, s, p);
        const auto [out, index] = L::max_pool3d_with_indices(x, k, s, p);
        ASSERT_EQ(out.sizes(), ref.sizes());
        EXPECT_TRUE(torch::equal(torch::isnan(out), torch::isnan(ref)));
        EXPECT_TRUE(torch::equal(torch::nan_to_num(out, 7.0), torch::nan_to_num(ref, 7.0)));
        EXPECT_TRUE(torch::equal(index, ref_index));
        if (kind == 2) continue;
        const auto a = x.clone().requires_grad_(), b = x.clone().requires_grad_();
        const auto weights = torch::randn(ref.sizes());
        (L::max_pool3d(a, k, s, p) * weights).sum().backward();
        (torch::max_pool3d(b, k, s, p) * weights).sum().backward();
        EXPECT_TRUE(torch::equal(a.grad(), b.grad()));
      }
    }
  }
  EXPECT_THROW(L::max_pool3d(torch::zeros({1, 1, 4, 4, 4}), 3, 2, 2), c10::Error);  // padding above kernel / 2
}

TEST(Conv3dSame, GradientsAreLibTorchsWithinRounding) {
  // The 3-D encoder's stride-1 convolutions with apnav's weight gradient for thin inputs: the same
  // outputs and input gradients as torch::conv3d, the weight and bias gradients within float
  // rounding; odd sizes, an output count that is not a multiple of the kernel's block of 4, no bias.
  torch::manual_seed(13);
  struct Case {
    std::vector<std::int64_t> x;
    std::int64_t out;
    bool bias;
  };
  for (const auto& t : {Case{{3, 8, 11, 11, 11}, 8, true}, Case{{2, 3, 4, 6, 7}, 5, true}, Case{{2, 8, 6, 6, 6}, 16, false},
                        Case{{2, 1, 5, 5, 5}, 8, true}}) {
    SCOPED_TRACE(::testing::Message() << "x " << torch::IntArrayRef(t.x) << " out " << t.out << " bias " << t.bias);
    const auto x = torch::randn(t.x);
    const auto w = torch::randn({t.out, t.x[1], 3, 3, 3}) * 0.2, b = t.bias ? torch::randn({t.out}) : torch::Tensor();
    auto leaves = [&] {
      return std::tuple{x.clone().requires_grad_(), w.clone().requires_grad_(), t.bias ? b.clone().requires_grad_() : torch::Tensor()};
    };
    auto [x1, w1, b1] = leaves();
    auto [x2, w2, b2] = leaves();
    const auto y1 = L::conv3d_same(x1, w1, b1), y2 = torch::conv3d(x2, w2, b2, 1, 1);
    EXPECT_TRUE(torch::equal(y1, y2));
    const auto weights = torch::randn(y2.sizes());
    (y1 * weights).sum().backward();
    (y2 * weights).sum().backward();
    EXPECT_TRUE(torch::equal(x1.grad(), x2.grad()));
    const double scale = w2.grad().abs().max().item<double>();
    EXPECT_LT((w1.grad() - w2.grad()).abs().max().item<double>(), 1e-5 * scale);
    if (t.bias) EXPECT_TRUE(torch::allclose(b1.grad(), b2.grad(), 1e-5, 1e-4));
  }
  // The samples are added in order: the same gradient on one thread and on two.
  const auto x = torch::randn({6, 8, 5, 5, 5}), g = torch::randn({6, 8, 5, 5, 5});
  const int threads = torch::get_num_threads();
  torch::set_num_threads(1);
  const auto one = L::conv3d_same_weight_grad(x, g);
  torch::set_num_threads(2);
  const auto two = L::conv3d_same_weight_grad(x, g);
  torch::set_num_threads(threads);
  EXPECT_TRUE(torch::equal(one, two));
}

TEST(PpoLoss, TermsOnAFixedBatch) {
  // Two samples, one action dimension, the new policy N(0, 1).
  L::LossInputs in;
  in.mu = torch::zeros({2, 1});
  in.log_std = torch::zeros({2, 1});
  in.actions = torch::tensor({{1.0f}, {0.0f}});
  const double lp1 = -0.5 - 0.9189385332046727, lp0 = -0.9189385332046727;
  // Ratios e^0.5 (clipped to 1.2) and e^-0.5 (clipped to 1/1.2).
  in.old_log_prob = torch::tensor({static_cast<float>(lp1 - 0.5), static_cast<float>(lp0 + 0.5)});
  in.advantages = torch::tensor({1.0f, 1.0f});
  in.old_mu = torch::tensor({{1.0f}, {0.0f}});
  in.old_log_std = torch::zeros({2, 1});
  in.value = torch::tensor({2.0f, 0.0f});
  in.old_value = torch::tensor({0.0f, 0.0f});
  in.returns = torch::tensor({1.0f, 0.5f});
  L::LossCoefficients c;  // clip 0.2, value clip 1, value x2, KL x0.1
  auto t = L::ppo_loss_terms(in, c);
  // Surrogate: min(e^.5, 1.2) = 1.2; min(e^-.5, 1/1.2) = e^-.5 = 0.6065.
  EXPECT_NEAR(t.policy.item<double>(), -(1.2 + std::exp(-0.5)) / 2, 1e-5);
  // Value: sample 0 max((2-1)^2, (0+1-1)^2) = 1; sample 1 (0-.5)^2 = .25; mean .625 x 2.
  EXPECT_NEAR(t.value.item<double>(), 1.25, 1e-5);
  // KL(N(0,1) || N(1,1)) = 0.5 for sample 0, 0 for sample 1.
  EXPECT_NEAR(t.kl.item<double>(), 0.25, 1e-5);
  EXPECT_NEAR(t.entropy.item<double>(), 1.4189385332046727, 1e-5);
  EXPECT_NEAR(t.total.item<double>(), t.policy.item<double>() + 1.25 + 0.1 * 0.25, 1e-5);
  // Imitation: the negative log-likelihood of the expert's actions replaces the surrogate.
  in.expert_actions = torch::tensor({{0.0f}, {3.0f}});  // 3 is clipped to 1
  auto im = L::ppo_loss_terms(in, c);
  EXPECT_NEAR(im.imitation.item<double>(), -(lp0 + lp1) / 2, 1e-5);
  EXPECT_NEAR(im.total.item<double>(), im.imitation.item<double>() + 1.25, 1e-5);
}

TEST(PpoLoss, ImitatingTheMotionOnlyLeavesTheCameraHeadOutOfTheLoss) {
  // Six outputs, N(0, 1); the expert's camera components are far off. With imitated_dims 4 the
  // loss is the motion components' negative log-likelihood alone and the camera outputs get no
  // gradient from it.
  L::LossInputs in;
  in.mu = torch::zeros({1, 6}, torch::requires_grad());
  in.log_std = torch::zeros({1, 6}, torch::requires_grad());
  in.actions = torch::zeros({1, 6});
  in.old_log_prob = torch::zeros({1});
  in.advantages = torch::zeros({1});
  in.old_mu = torch::zeros({1, 6});
  in.old_log_std = torch::zeros({1, 6});
  in.value = torch::zeros({1});
  in.old_value = torch::zeros({1});
  in.returns = torch::zeros({1});
  in.expert_actions = torch::tensor({{0.5f, 0.0f, 0.0f, 0.0f, 1.0f, -1.0f}});
  const double half_log_2pi = 0.9189385332046727;
  in.imitated_dims = 4;
  auto motion = L::ppo_loss_terms(in, {});
  EXPECT_NEAR(motion.imitation.item<double>(), 0.5 * 0.25 + 4 * half_log_2pi, 1e-5);
  motion.imitation.backward();
  const auto g_mu = in.mu.grad();
  EXPECT_NEAR(g_mu[0][0].item<double>(), -0.5, 1e-5);
  EXPECT_EQ(g_mu[0][4].item<double>(), 0.0);
  EXPECT_EQ(g_mu[0][5].item<double>(), 0.0);
  EXPECT_EQ(in.log_std.grad()[0][5].item<double>(), 0.0);
  in.imitated_dims = 6;  // all: the camera's errors (1 and -1) count too
  auto all = L::ppo_loss_terms(in, {});
  EXPECT_NEAR(all.imitation.item<double>(), 0.5 * (0.25 + 1 + 1) + 6 * half_log_2pi, 1e-5);
}

TEST(ActorCritic, GruStateIsResetAtEpisodeStarts) {
  apnav::test::TempDir d;
  torch::manual_seed(0);
  L::ActorCriticNet net(tiny_shape());
  const auto file = save_policy(net, d.path() / "policy.pt");
  L::ActorCriticModel m(file, 1);
  m.configure(2);
  m.reset(0, 1);
  m.reset(1, 1);
  const float state[] = {0.3f, -1.f, 2.f, 0.5f, 0.1f, 0.3f, -1.f, 2.f, 0.5f, 0.1f};
  apnav::ObservationBatch obs;
  obs.num_envs = 2;
  obs.state_dim = 5;
  obs.state = state;
  std::vector<float> first(12), a(12);
  m.act(obs, first, false);
  for (int k = 0; k < 5; ++k) m.act(obs, a, false);
  EXPECT_NE(std::vector<float>(a.begin(), a.begin() + 6), std::vector<float>(first.begin(), first.begin() + 6))
      << "the recurrent state must carry over between steps";
  m.reset(0, 2);  // env 0 starts a new episode, env 1 goes on
  m.act(obs, a, false);
  for (int k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(a[static_cast<std::size_t>(k)], first[static_cast<std::size_t>(k)]);
  EXPECT_NE(a[6], first[6]);
}

TEST(ActorCritic, MismatchedObservationsAndBadFilesGetClearErrors) {
  apnav::test::TempDir d;
  L::ActorCriticNet net(tiny_shape(21));
  const auto file = save_policy(net, d.path() / "policy.pt");
  L::ActorCriticModel m(file, 1);
  EXPECT_EQ(m.grid_cells(), 9261);
  m.configure(1);
  const float state[6] = {};
  apnav::ObservationBatch obs;
  obs.num_envs = 1;
  obs.state_dim = 6;
  obs.state = state;
  std::vector<float> a(6);
  try {
    m.act(obs, a, false);
    FAIL() << "expected an error";
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("5-value state vector, the scenario gives 6"));
  }
  obs.state_dim = 5;
  try {
    m.act(obs, a, false);
    FAIL() << "expected an error";
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("observes no grid"));
  }
  const auto text = d.write("text.pt", "not a model\n");
  EXPECT_THAT([&] { L::ActorCriticModel x(text, 1); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("text.pt: not a policy")));
  EXPECT_THAT([&] { L::ActorCriticModel x(d.path() / "missing.pt", 1); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("not found")));
  // A torch archive that is not ours (the VAE's weights format).
  {
    torch::serialize::OutputArchive ar;
    ar.write("weights", torch::zeros({3}));
    ar.save_to((d.path() / "other.pt").string());
  }
  EXPECT_THAT([&] { L::ActorCriticModel x(d.path() / "other.pt", 1); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("no apnav format record")));
  // A truncated file.
  {
    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(d.path() / "cut.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_THROW(L::ActorCriticModel x(d.path() / "cut.pt", 1), apnav::Error);
}

TEST(ActorCritic, AGridTheNetworkWouldIgnoreIsRefused) {
  apnav::test::TempDir d;
  L::ActorCriticNet net(tiny_shape());  // trained without the grid
  L::ActorCriticModel m(save_policy(net, d.path() / "nogrid.pt"), 1);
  m.configure(1);
  const float state[5] = {};
  std::vector<std::uint8_t> grid(9261, 1);
  apnav::ObservationBatch obs;
  obs.num_envs = 1;
  obs.state_dim = 5;
  obs.state = state;
  obs.grid = grid.data();
  obs.grid_cells = 9261;
  std::vector<float> a(6);
  EXPECT_THAT([&] { m.act(obs, a, false); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("nogrid.pt: the network takes no local grid"),
                                                           HasSubstr("observes the 9261-cell grid"))));
  obs.grid = nullptr;
  obs.grid_cells = 0;
  m.act(obs, a, false);  // the scenario it was trained for
}

TEST(ActorCritic, APolicyFileChangedOnDiskIsRefusedNotFlown) {
  apnav::test::TempDir d;
  L::ActorCriticNet net(tiny_shape(21));
  const auto file = save_policy(net, d.path() / "policy.pt");
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Find the largest weight tensor's first 64 bytes in the file and flip them: a change inside a
  // tensor that LibTorch alone would load.
  torch::Tensor largest;
  for (const auto& p : net->parameters())
    if (!largest.defined() || p.numel() > largest.numel()) largest = p;
  const auto w = largest.contiguous();
  const std::string pattern(reinterpret_cast<const char*>(w.data_ptr<float>()), 64);
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  for (std::size_t i = 0; i < 64; ++i) bytes[at + i] = static_cast<char>(bytes[at + i] ^ 0x5a);
  const auto flipped = d.path() / "flipped.pt";
  std::ofstream(flipped, std::ios::binary) << bytes;
  EXPECT_THAT([&] { L::ActorCriticModel x(flipped, 1); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("flipped.pt: policy or checkpoint file is damaged: entry '"),
                                                           HasSubstr("fails its CRC-32 check"))));
  L::ActorCriticModel intact(file, 1);  // the original still loads
  EXPECT_EQ(intact.grid_cells(), 9261);
}

TEST(ActorCritic, AFileThatAbortsLibTorchsReaderIsRefusedAndTheProcessGoesOn) {
  // Found by fuzzing (tests/data/fuzz/README.md): its CRCs hold, its TorchScript type names do not.
  // In the fuzz build LibTorch aborted on it; here its reader throws, in the child process either way.
  const auto file = fs::path(APNAV_TEST_DATA) / "fuzz/policy/unpickler_abort.pt";
  EXPECT_THAT([&] { L::ActorCriticModel x(file, 1); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("unpickler_abort.pt: not a policy or checkpoint written by apnav train"),
                                                           HasSubstr("Unknown type name"))));
  for (const auto& e : fs::directory_iterator(fs::path(APNAV_TEST_DATA) / "fuzz/policy")) {
    std::ifstream in(e.path(), std::ios::binary);
    apnav::fuzz::policy_input(std::string(std::istreambuf_iterator<char>(in), {}));
  }
  apnav::test::TempDir d;
  L::ActorCriticNet net(tiny_shape());
  L::ActorCriticModel good(save_policy(net, d.path() / "good.pt"), 1);  // and a good one loads after it
  EXPECT_EQ(good.state_dim(), 5);
}

TEST(ActorCritic, AveragedPolicyHoldsTheMeansOfTheFiles) {
  apnav::test::TempDir d;
  torch::manual_seed(1);
  L::ActorCriticNet a(tiny_shape(5));
  torch::manual_seed(2);
  L::ActorCriticNet b(tiny_shape(5));
  {
    torch::NoGradGuard g;
    b->state_norm->mean.fill_(3.0);
  }
  save_policy(a, d.path() / "a.pt");
  save_policy(b, d.path() / "b.pt");
  L::average_policies({d.path() / "a.pt", d.path() / "b.pt"}, d.path() / "avg" / "m.pt");
  auto ar = L::open_policy_archive(d.path() / "avg" / "m.pt");
  auto m = L::load_network(ar, d.path() / "avg" / "m.pt");
  auto pa = a->named_parameters(), pb = b->named_parameters();
  ASSERT_EQ(m->named_parameters().size(), pa.size());
  for (const auto& p : m->named_parameters())
    EXPECT_TRUE(torch::allclose(p.value(), (pa[p.key()] + pb[p.key()]) / 2, 1e-6, 1e-7)) << p.key();
  EXPECT_TRUE(torch::allclose(m->state_norm->mean, torch::full_like(m->state_norm->mean, 1.5)));
  EXPECT_EQ(m->shape.grid_side, 5);  // the shape record is kept, not averaged
  // Another shape and a file that is not a policy are refused, naming the file; nothing is written.
  L::ActorCriticShape other = tiny_shape(5);
  other.mlp = {12};
  L::ActorCriticNet c(other);
  save_policy(c, d.path() / "c.pt");
  std::ofstream(d.path() / "junk.pt") << "junk";
  EXPECT_THAT([&] { L::average_policies({d.path() / "a.pt", d.path() / "c.pt"}, d.path() / "x.pt"); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("c.pt: another network shape than"), HasSubstr("a.pt"))));
  EXPECT_THAT([&] { L::average_policies({d.path() / "a.pt", d.path() / "junk.pt"}, d.path() / "x.pt"); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("junk.pt: not a policy or checkpoint")));
  EXPECT_FALSE(fs::exists(d.path() / "x.pt"));
}

TEST(Train, CheckpointRoundTripIsBitIdentical) {
  SmallTaskRun t;
  auto& d = t.dir;
  L::TrainRequest req = t.request();
  req.max_iterations = 1;
  L::train_policy(req);
  const fs::path ckpt = req.out / "checkpoint_latest.pt";
  ASSERT_TRUE(fs::exists(ckpt));
  auto ar = L::open_policy_archive(ckpt);
  auto a = L::load_network(ar, ckpt);
  save_policy(a, d.path() / "again.pt");
  auto ar2 = L::open_policy_archive(d.path() / "again.pt");
  auto b = L::load_network(ar2, d.path() / "again.pt");
  auto pa = a->named_parameters(), pb = b->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  auto ba = a->named_buffers(), bb = b->named_buffers();
  for (const auto& p : ba) EXPECT_TRUE(torch::equal(p.value(), bb[p.key()])) << p.key();
  // policy.pt holds the same network as the checkpoint.
  auto ar3 = L::open_policy_archive(req.out / "policy.pt");
  auto c = L::load_network(ar3, req.out / "policy.pt");
  for (const auto& p : c->named_parameters()) EXPECT_TRUE(torch::equal(p.value(), pa[p.key()])) << p.key();
  // The policy file is not a checkpoint: resuming from it is refused.
  fs::copy_file(req.out / "policy.pt", req.out / "checkpoint_latest.pt", fs::copy_options::overwrite_existing);
  req.resume = true;
  EXPECT_THAT([&] { L::train_policy(req); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("not a training checkpoint")));
}

namespace {

// The episodes of a checkpoint's statistics window: (count, successes).
std::pair<int, int> checkpoint_window(const fs::path& ckpt) {
  auto ar = L::open_policy_archive(ckpt);
  torch::Tensor bytes;
  ar.read("window", bytes, true);
  const auto c = bytes.contiguous();
  std::vector<double> v(static_cast<std::size_t>(c.numel()) / sizeof(double));
  std::memcpy(v.data(), c.data_ptr<std::uint8_t>(), v.size() * sizeof(double));
  int n = 0, successes = 0;
  for (std::size_t i = 0; i + 4 <= v.size(); i += 4 + static_cast<std::size_t>(v[i + 3]), ++n)
    successes += static_cast<int>(v[i]) == static_cast<int>(apnav::Outcome::kSuccess);
  return {n, successes};
}

double metrics_column(const std::string& row, int column) {
  std::stringstream in(row);
  std::string cell;
  for (int k = 0; k <= column; ++k) std::getline(in, cell, ',');
  return std::stod(cell);
}

}  // namespace

TEST(Train, AResumedRunKeepsItsStatisticsWindow) {
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.settings.stats_window = 100000;  // never full here: the window holds every episode
  req.max_iterations = 2;
  L::train_policy(req);
  const auto before = checkpoint_window(req.out / "checkpoint_latest.pt");
  auto rows = lines_of(req.out / "metrics.csv");
  ASSERT_EQ(rows.size(), 3u);
  ASSERT_GT(before.first, 0) << "no episode finished in two iterations: the test would show nothing";
  EXPECT_EQ(before.first, metrics_column(rows[1], 5) + metrics_column(rows[2], 5));  // column 5: episodes
  req.resume = true;
  req.max_iterations = 1;
  L::train_policy(req);
  rows = lines_of(req.out / "metrics.csv");
  ASSERT_EQ(rows.size(), 4u);
  // The resumed iteration's window is the earlier episodes and its own, and its success rate
  // (column 6) averages all of them.
  const auto after = checkpoint_window(req.out / "checkpoint_latest.pt");
  EXPECT_EQ(after.first, before.first + metrics_column(rows[3], 5));
  EXPECT_NEAR(metrics_column(rows[3], 6), static_cast<double>(after.second) / after.first, 1e-4);
}

/// `file` without its first line equal to `line`, which must be there.
void drop_line(const fs::path& file, const std::string& line) {
  auto lines = lines_of(file);
  const auto at = std::find(lines.begin(), lines.end(), line);
  ASSERT_NE(at, lines.end()) << file << " has no line '" << line << "'";
  lines.erase(at);
  std::ofstream out(file);
  for (const auto& l : lines) out << l << "\n";
}

TEST(Train, AResumeTakesSettingsThatLackOnlyKeysAddedSinceAtTheirDefaults) {
  // A run started before apnav had a key (here: written without it) ran as the key's default does;
  // resuming it with the default is the same run. Another value is still another run.
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.max_iterations = 1;
  L::train_policy(req);
  const auto scenario_saved = lines_of(req.out / "scenario.yaml");
  drop_line(req.out / "scenario.yaml", "  physics_substeps: 10");
  drop_line(req.out / "train.yaml", "threads: 0");
  req.resume = true;
  L::train_policy(req);
  EXPECT_EQ(lines_of(req.out / "metrics.csv").size(), 3u);
  EXPECT_EQ(lines_of(req.out / "scenario.yaml").size() + 1, scenario_saved.size()) << "the saved record was rewritten";
  L::TrainRequest other = req;
  other.settings.stats_window = 9;
  EXPECT_THAT([&] { L::train_policy(other); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("train.yaml: the run was started with other settings"),
                                                           HasSubstr("stats_window: 8"))));
  std::ofstream(req.out / "scenario.yaml", std::ios::app) << "not_a_scenario_key: 1\n";
  EXPECT_THAT([&] { L::train_policy(req); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("scenario.yaml: the run was started with other settings"),
                                                           HasSubstr("does not load"), HasSubstr("not_a_scenario_key"))));
}

TEST(Train, AResumeMayMoveTheBudgetAndNothingElse) {
  // env_steps is where a run stops: a finished run trains on when resumed with a larger one, and the
  // record takes the new budget. Any other setting is still another run.
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.settings.env_steps = 128;  // one iteration of 8 envs x 16 steps
  L::train_policy(req);
  ASSERT_EQ(lines_of(req.out / "metrics.csv").size(), 2u);
  req.resume = true;
  req.settings.env_steps = 384;
  L::train_policy(req);
  EXPECT_EQ(lines_of(req.out / "metrics.csv").size(), 4u) << "two more iterations to the new budget";
  const auto train_yaml = lines_of(req.out / "train.yaml");
  EXPECT_NE(std::find(train_yaml.begin(), train_yaml.end(), "env_steps: 384"), train_yaml.end());
  req.settings.env_steps = 256;  // below what is done: nothing more to do, and the record keeps 384
  L::train_policy(req);
  EXPECT_EQ(lines_of(req.out / "metrics.csv").size(), 4u);
  EXPECT_EQ(lines_of(req.out / "train.yaml"), train_yaml);
  req.settings.env_steps = 1024;
  req.settings.stats_window = 9;
  EXPECT_THAT([&] { L::train_policy(req); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("train.yaml: the run was started with other settings"),
                                                           HasSubstr("stats_window: 8"))));
  EXPECT_EQ(lines_of(req.out / "metrics.csv").size(), 4u);
}

TEST(Train, InitStartsANewRunFromAPolicysNetwork) {
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.max_iterations = 1;
  req.settings.ppo.learning_rate = 1e-2;  // moves the weights well away from their initialisation
  L::train_policy(req);
  const fs::path trained = req.out / "policy.pt";
  // A new run at a vanishing learning rate: with --init its network is the file's, without it the
  // seed's fresh initialisation.
  auto still = [&](const char* name, const fs::path& init) {
    L::TrainRequest r = t.request();
    r.out = t.dir.path() / name;
    r.init = init;
    r.max_iterations = 1;
    r.settings.ppo.learning_rate = 1e-12;
    r.settings.ppo.lr_schedule = "constant";
    L::train_policy(r);
    return max_weight_difference(r.out / "policy.pt", trained);
  };
  EXPECT_LT(still("tuned", trained), 1e-6);
  EXPECT_GT(still("fresh", {}), 1e-3);
  const auto init_txt = lines_of(t.dir.path() / "tuned" / "init.txt");
  ASSERT_EQ(init_txt.size(), 2u);
  EXPECT_EQ(init_txt[0], fs::absolute(trained).string());
  EXPECT_EQ(init_txt[1], "a policy file");
  // A checkpoint works too (the same network as policy.pt); init.txt says which iteration it held.
  EXPECT_LT(still("from_checkpoint", req.out / "checkpoint_latest.pt"), 1e-6);
  EXPECT_EQ(lines_of(t.dir.path() / "from_checkpoint" / "init.txt").at(1), "a checkpoint at iteration 1, 128 env steps");
  EXPECT_FALSE(fs::exists(t.dir.path() / "fresh" / "init.txt"));
  // Another network shape is refused with both shapes named; a missing file is named.
  L::TrainRequest other = t.request();
  other.out = t.dir.path() / "other";
  other.init = trained;
  other.settings.network.mlp = {32};
  EXPECT_THAT([&] { L::train_policy(other); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("--init"), HasSubstr("mlp [64,64]"), HasSubstr("mlp [32]"))));
  other.out = t.dir.path() / "missing";
  other.init = t.dir.path() / "nope.pt";
  EXPECT_THAT([&] { L::train_policy(other); }, ::testing::ThrowsMessage<apnav::Error>(HasSubstr("nope.pt: policy file not found")));
}

namespace {
// In a child: train under a file-size limit that the text files fit and the checkpoint does not,
// as a disk that fills while the checkpoint is written. Its exit code tells what happened: 0 = a
// clear error naming the file and no temporary file left; 2 = another message; 3 = no error; 4 = a
// temporary file left behind.
[[noreturn]] void train_until_the_disk_fills(SmallTaskRun& t, std::uint64_t limit) {
  ::signal(SIGXFSZ, SIG_IGN);
  const rlimit lim{limit, limit};
  ::setrlimit(RLIMIT_FSIZE, &lim);
  L::TrainRequest req = t.request();
  req.max_iterations = 2;
  try {
    L::train_policy(req);
  } catch (const apnav::Error& e) {
    const std::string what = e.what();
    bool tmp_left = false;
    for (const auto& f : fs::recursive_directory_iterator(req.out)) tmp_left = tmp_left || f.path().extension() == ".tmp";
    // A policy or checkpoint file of the run, named, its previous version kept.
    const bool named = what.rfind(req.out.string(), 0) == 0 && what.find(".pt: cannot write (File too large); the previous file") != std::string::npos;
    std::exit(named && !tmp_left ? 0 : (named ? 4 : 2));
  }
  std::exit(3);
}
}  // namespace

TEST(Train, ADiskThatFillsWhileACheckpointIsWrittenEndsInAnErrorNotAnAbort) {
  // The child re-executes this test alone: a fork of a process whose LibTorch threads ran hangs in them.
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  SmallTaskRun sizes;
  {
    L::TrainRequest req = sizes.request();
    req.max_iterations = 1;
    L::train_policy(req);
  }
  std::uintmax_t text = 0;
  for (const char* f : {"scenario.yaml", "train.yaml", "metrics.csv"})
    text = std::max(text, fs::file_size(sizes.dir.path() / "run" / f));
  const std::uintmax_t checkpoint = fs::file_size(sizes.dir.path() / "run" / "checkpoint_latest.pt");
  const std::uint64_t limit = text + 4096;
  ASSERT_GT(checkpoint, limit) << "the checkpoint must be the file that does not fit";
  SmallTaskRun t;
  EXPECT_EXIT(train_until_the_disk_fills(t, limit), ::testing::ExitedWithCode(0), "");
}

TEST(Train, SnapshotsKeepThePolicyOfEveryNthIteration) {
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.max_iterations = 3;
  req.snapshot_every = 2;
  req.settings.checkpoint_every = 1;
  req.settings.ppo.learning_rate = 1e-2;
  L::train_policy(req);
  const fs::path snaps = req.out / "snapshots";
  EXPECT_TRUE(fs::exists(snaps / "policy_000000.pt"));  // the network the run started from
  EXPECT_TRUE(fs::exists(snaps / "policy_000002.pt"));
  EXPECT_FALSE(fs::exists(snaps / "policy_000001.pt"));
  EXPECT_FALSE(fs::exists(snaps / "policy_000003.pt"));
  // Resumed with snapshots every iteration (an output option: the run's settings are unchanged).
  L::TrainRequest more = req;
  more.resume = true;
  more.max_iterations = 1;
  more.snapshot_every = 1;
  L::train_policy(more);
  ASSERT_TRUE(fs::exists(snaps / "policy_000004.pt"));
  // A snapshot is the policy of its iteration: iteration 4's equals policy.pt, iteration 2's does not.
  EXPECT_EQ(max_weight_difference(snaps / "policy_000004.pt", req.out / "policy.pt"), 0.0);
  EXPECT_GT(max_weight_difference(snaps / "policy_000002.pt", req.out / "policy.pt"), 1e-4);
  EXPECT_GT(max_weight_difference(snaps / "policy_000000.pt", snaps / "policy_000002.pt"), 1e-4);
}

TEST(Train, ProfilingALearnIterationWritesItsOperatorTrace) {
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.max_iterations = 2;
  req.profile_learn_iteration = 2;
  L::train_policy(req);
  EXPECT_FALSE(fs::exists(req.out / "learner_profile_000001.json"));
  const fs::path trace = req.out / "learner_profile_000002.json";
  ASSERT_TRUE(fs::exists(trace));
  std::ifstream in(trace);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Complete-event spans of the learner's operators, its layers' backward pass among them.
  EXPECT_THAT(text, ::testing::HasSubstr("\"ph\": \"X\""));
  EXPECT_THAT(text, ::testing::HasSubstr("AddmmBackward0"));
}

TEST(Train, TheActionStdFloorHoldsInCollectionAndLoss) {
  // A fresh network's log-stds are near 0 (std about 1): a floor of 3 lifts every one of them, so
  // the reported entropy is exactly the floor's; without it, it is the network's own.
  auto entropy_of = [](double floor) {
    SmallTaskRun t;
    L::TrainRequest req = t.request();
    req.max_iterations = 1;
    req.settings.ppo.min_action_std = floor;
    L::train_policy(req);
    const auto rows = apnav::test::read_csv((req.out / "metrics.csv").string());
    const auto& header = rows.at(0);
    const auto col = static_cast<std::size_t>(std::find(header.begin(), header.end(), "entropy") - header.begin());
    return std::stod(rows.at(1).at(col));
  };
  const double floored = 6 * (std::log(3.0) + 0.5 * std::log(2 * apnav::kPi * std::exp(1.0)));
  EXPECT_NEAR(entropy_of(3.0), floored, 1e-4);
  EXPECT_LT(entropy_of(0.0), floored - 3.0);
}

TEST(Train, APrivilegedCriticTakesTheActorOfAFileAndLearnsAloneFirst) {
  SmallTaskRun t;
  L::TrainRequest req = t.request();
  req.max_iterations = 1;
  req.settings.ppo.learning_rate = 1e-2;
  L::train_policy(req);
  const fs::path shared = req.out / "policy.pt";
  auto file_net = net_of(shared);
  const auto file_params = file_net->named_parameters();
  // A run whose critic also sees ground truth takes the file's actor; in its critic-only
  // iterations the actor does not move even at a large learning rate, the new critic does.
  L::TrainRequest r = t.request();
  r.out = t.dir.path() / "privileged";
  r.init = shared;
  r.max_iterations = 2;
  r.settings.network.critic = "privileged";
  r.settings.warm_start.critic_iterations = 2;
  r.settings.ppo.learning_rate = 1e-2;
  L::train_policy(r);
  auto tuned = net_of(r.out / "policy.pt");
  EXPECT_EQ(tuned->shape.critic_inputs, apnav::kCriticFeatureDim);
  torch::manual_seed(r.settings.seed);
  L::ActorCriticNet fresh(tuned->shape);
  for (const auto& p : tuned->named_parameters()) {
    if (p.key().rfind("critic", 0) == 0) {
      EXPECT_GT((p.value() - fresh->named_parameters()[p.key()]).abs().max().item<double>(), 1e-4) << p.key();
    } else {
      EXPECT_TRUE(torch::equal(p.value(), file_params[p.key()])) << p.key() << " moved in a critic-only iteration";
    }
  }
  EXPECT_GT(tuned->critic_norm->count.item<double>(), 100.0) << "the critic's input statistics were not gathered";
  const auto rows = lines_of(r.out / "metrics.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_THAT(rows[1], HasSubstr(",critic,"));
  EXPECT_THAT(lines_of(r.out / "init.txt").at(1), HasSubstr("its actor only"));
  // The policy file acts as the file it started from: a deployed policy never needs ground truth.
  const float state_row[] = {1, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::vector<float> state;
  for (int k = 0; k < file_net->shape.state_dim; ++k) state.push_back(k < 20 ? state_row[k] : 0.5f);
  apnav::ObservationBatch obs;
  obs.num_envs = 1;
  obs.state_dim = file_net->shape.state_dim;
  obs.state = state.data();
  std::vector<float> a0(6), a1(6);
  for (auto [file, out] : {std::pair{shared, &a0}, std::pair{r.out / "policy.pt", &a1}}) {
    L::ActorCriticModel m(file, 1);
    m.configure(1);
    m.reset(0, 1);
    m.act(obs, *out, false);
  }
  EXPECT_EQ(a0, a1);
  // Back into a shared-critic run: the actor again. Resuming with another critic is refused.
  L::TrainRequest back = t.request();
  back.out = t.dir.path() / "back";
  back.init = r.out / "policy.pt";
  back.max_iterations = 1;
  L::train_policy(back);
  EXPECT_THAT(lines_of(back.out / "init.txt").at(1), HasSubstr("its actor only"));
  L::TrainRequest wrong = t.request();
  wrong.out = r.out;
  wrong.resume = true;
  EXPECT_THAT([&] { L::train_policy(wrong); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("the run was started with other settings")));
}

TEST(Train, ResumeAfterAKillContinuesTheSameRun) {
  apnav::test::TempDir d;
  const auto scenario_file = write_small_task(d);
  const fs::path run = d.path() / "run";
  const std::string common = scenario_file.string() + " --out " + run.string() +
                             " -t mode=ppo -t num_envs=8 -t rollout=16 -t ppo.minibatches=2 -t ppo.epochs=1"
                             " -t checkpoint_every=1 -t network.mlp=[32] -t network.gru=16 -q";
  // Start a long run and kill it hard once it has written its second checkpoint.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + APNAV_CLI + " train " + common + " > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  int status = 0;
  bool exited = false;
  while (std::chrono::steady_clock::now() < deadline && lines_of(run / "metrics.csv").size() < 3 && !exited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    exited = waitpid(pid, &status, WNOHANG) == pid;
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended by itself";
  ASSERT_GE(lines_of(run / "metrics.csv").size(), 3u) << "no checkpoint before the deadline";
  // A second start without --resume is refused; with it, the run goes on from its checkpoint.
  auto again = apnav::test::run_apnav("train " + common + " --iterations 1");
  EXPECT_NE(again.exit_code, 0);
  EXPECT_THAT(again.output, HasSubstr("resume the run with --resume"));
  auto other = apnav::test::run_apnav("train " + common + " -t ppo.gamma=0.9 --resume --iterations 1");
  EXPECT_NE(other.exit_code, 0);
  EXPECT_THAT(other.output, HasSubstr("train.yaml: the run was started with other settings"));
  auto resumed = apnav::test::run_apnav("train " + common + " --resume --iterations 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const auto rows = lines_of(run / "metrics.csv");
  ASSERT_GE(rows.size(), 4u);
  // Iterations 1..n in order, each once, env steps growing by one rollout (8 x 16) per iteration.
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto comma = rows[i].find(',');
    EXPECT_EQ(rows[i].substr(0, comma), std::to_string(i)) << rows[i];
    const auto steps = std::stoll(rows[i].substr(comma + 1));
    EXPECT_EQ(steps, static_cast<long long>(i) * 128) << rows[i];
  }
  EXPECT_TRUE(fs::exists(run / "curves.png"));
  // A corrupt checkpoint is reported, not a crash.
  std::ofstream(run / "checkpoint_latest.pt", std::ios::trunc) << "garbage";
  auto corrupt = apnav::test::run_apnav("train " + common + " --resume --iterations 1");
  EXPECT_NE(corrupt.exit_code, 0);
  EXPECT_THAT(corrupt.output, HasSubstr("checkpoint_latest.pt: not a policy or checkpoint"));
}

TEST(Train, TheTrainingConfigsScenarioOverridesComeBeforeTheCommandLines) {
  apnav::test::TempDir d;
  const std::string scenario = write_small_task(d).string();
  const std::string settings = "mode: ppo\nnum_envs: 4\nrollout: 8\nppo: {minibatches: 2, epochs: 1}\n"
                               "network: {mlp: [16], gru: 8}\n";
  const fs::path config = d.write("train.yaml", settings + "scenario_overrides: [env.episode_timeout_s=3.5]\n");
  auto scenario_of = [](const fs::path& run) {
    std::ifstream in(run / "scenario.yaml");
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string common = "train " + scenario + " --config " + config.string() + " --iterations 1 -q --out ";
  auto r = apnav::test::run_apnav(common + (d.path() / "a").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(scenario_of(d.path() / "a"), HasSubstr("episode_timeout_s: 3.5"));
  r = apnav::test::run_apnav(common + (d.path() / "b").string() + " --set env.episode_timeout_s=4.5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(scenario_of(d.path() / "b"), HasSubstr("episode_timeout_s: 4.5"));
  // Bad entries name the training config and the key.
  const fs::path no_value = d.write("no_value.yaml", settings + "scenario_overrides: [env.episode_timeout_s]\n");
  r = apnav::test::run_apnav("train " + scenario + " --config " + no_value.string() + " --out " + (d.path() / "c").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("no_value.yaml: scenario_overrides:"), HasSubstr("expected KEY.PATH=VALUE")));
  const fs::path wrong_type = d.write("wrong_type.yaml", settings + "scenario_overrides: [env.episode_timeout_s=soon]\n");
  r = apnav::test::run_apnav("train " + scenario + " --config " + wrong_type.string() + " --out " + (d.path() / "e").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, AllOf(HasSubstr("wrong_type.yaml: scenario_overrides:"), HasSubstr("episode_timeout_s")));
  EXPECT_FALSE(fs::exists(d.path() / "c" / "metrics.csv"));
}

TEST(Train, ASmallSeededRunImprovesItsSuccessRate) {
  SmallTaskRun t;
  auto& d = t.dir;
  const auto& scenario_file = t.scenario_file;
  auto& reg = t.registry;
  auto& sc = t.scenario;
  auto& robot = t.robot;
  L::TrainRequest req = t.request();
  req.settings.num_envs = 16;
  req.settings.rollout = 32;
  req.settings.ppo.minibatches = 4;
  req.settings.ppo.epochs = 4;
  req.settings.warm_start.iterations = 6;
  req.settings.ppo.learning_rate = 1e-3;
  req.settings.env_steps = 8 * 16 * 32;
  L::train_policy(req);  // 6 DAgger iterations, 2 of RL (16 x 32 x 8 = 4,096 env steps)
  // The same network untrained, against the trained one, on episodes the training never saw.
  int state_dim = 0;
  {
    apnav::VecEnv probe(sc, robot, apnav::VecEnv::Options{1, 1});
    probe.reset();
    state_dim = probe.observations().state_dim;
  }
  auto shape = tiny_shape();
  shape.state_dim = state_dim;
  shape.mlp = req.settings.network.mlp;
  shape.gru = req.settings.network.gru;
  torch::manual_seed(0);
  L::ActorCriticNet untrained(shape);
  save_policy(untrained, d.path() / "untrained.pt");
  auto success_of = [&](const fs::path& model) {
    auto s2 = apnav::Scenario::load(scenario_file, {"policy.plugin=apnav.policy.actor_critic", "policy.model=" + model.string()}, reg);
    apnav::VecEnv::Options o;
    o.num_envs = 16;
    o.first_episode = 100000;  // episodes the training never saw
    o.episode_limit = 100032;
    apnav::VecEnv env(s2, robot, o);
    apnav::PluginPtr<apnav::Policy> own;
    apnav::Policy& p = apnav::select_policy(s2, reg, "", own);
    p.configure(16);
    env.reset();
    for (int i = 0; i < 16; ++i) p.reset(i, env.policy_seed(i));
    int success = 0, episodes = 0;
    std::vector<float> act(16 * 6);
    while (!env.all_done()) {
      p.act(env.observations(), act);
      env.step(act);
      for (const auto& r : env.finished()) {
        success += r.outcome == apnav::Outcome::kSuccess;
        ++episodes;
        p.reset(r.env, env.policy_seed(r.env));
      }
    }
    return static_cast<double>(success) / episodes;
  };
  const double before = success_of(d.path() / "untrained.pt");
  const double after = success_of(req.out / "policy.pt");
  std::cout << "success of the untrained network " << before << ", after 8 iterations " << after << "\n";
  EXPECT_GE(after, before + 0.3);
}

TEST(CachingCpuAllocator, ReusesLargeBlocksAndFreesSmallOnes) {
  apnav::learning::install_caching_cpu_allocator();
  // A freed block of 64 KiB or more comes back for the next tensor of exactly its size.
  const void* first = nullptr;
  {
    auto t = torch::full({256, 1024}, 3.0f);  // 1 MiB
    first = t.data_ptr();
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(first) % 64, 0u);  // LibTorch's alignment
  }
  {
    auto t = torch::zeros({256, 1024});
    EXPECT_EQ(t.data_ptr(), first);
    EXPECT_EQ(t.sum().item<float>(), 0.0f);  // handed out again, and written by the op as usual
    auto u = torch::zeros({256, 1024});      // the cached block is in use: a new one
    EXPECT_NE(u.data_ptr(), first);
  }
  // Other sizes, small tensors and raw allocations work as before.
  auto small = torch::arange(10, torch::kFloat);
  EXPECT_EQ(small.sum().item<float>(), 45.0f);
  c10::Allocator* alloc = c10::GetCPUAllocator();
  void* raw = alloc->raw_allocate(100000);
  ASSERT_NE(raw, nullptr);
  static_cast<char*>(raw)[99999] = 1;
  alloc->raw_deallocate(raw);
  auto big = torch::ones({300, 1000});
  EXPECT_EQ(big.sum().item<float>(), 300000.0f);
}

TEST(FlopCount, ConvolutionsAndTheNetworksSizesAgreeWithTheirForwardPasses) {
  // One convolution by hand: 5x5, stride 2, padding 2, 1 -> 16 channels on 135 x 240 -> 68 x 120.
  torch::nn::Conv2d c(torch::nn::Conv2dOptions(1, 16, 5).stride(2).padding(2));
  std::array<int, 2> size{135, 240};
  EXPECT_DOUBLE_EQ(L::flops::conv<2>(c, size), 2.0 * 68 * 120 * 16 * 25);
  EXPECT_EQ(size, (std::array<int, 2>{68, 120}));
  EXPECT_EQ(c(torch::zeros({1, 1, 135, 240})).sizes(), (std::vector<std::int64_t>{1, 16, 68, 120}));
  // The sizes the counts walk through end where the networks' linear layers begin.
  for (auto arch : {L::DceArchitecture::kCpu, L::DceArchitecture::kPaper}) {
    auto vae = L::make_vae(arch, 64);
    std::array<int, 2> last{};
    EXPECT_GT(L::flops::dce_encoder(*vae, &last), 0.0);
    const auto& fc = arch == L::DceArchitecture::kCpu ? dynamic_cast<L::CpuVae&>(*vae).fc : dynamic_cast<L::PaperVae&>(*vae).fc0;
    const std::int64_t channels = arch == L::DceArchitecture::kCpu ? 64 : 128;
    EXPECT_EQ(channels * last[0] * last[1], fc->options.in_features());
  }
  for (bool planar : {true, false}) {
    L::ActorCriticShape s = tiny_shape(21);
    s.grid_channels = {8, 16, 16};
    s.planar = planar;
    s.strided = false;
    L::ActorCriticNet net(s);
    int side = 0;
    EXPECT_GT(L::flops::grid_encoder(*net, nullptr, &side), 0.0);
    const int cells = planar ? side * side : side * side * side;
    EXPECT_EQ(16 * cells, net->grid_features) << (planar ? "2-D" : "3-D");
  }
}
