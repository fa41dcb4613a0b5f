// apnav.policy.actor_critic: a policy trained by `apnav train` (LibTorch), batched over envs with one
// recurrent state per env, reset at every episode start.
#include "apnav/learning/actor_critic.hpp"
#include "apnav/plugin/policy.hpp"

namespace apnav::plugins {

struct ActorCriticPolicyConfig {
  std::filesystem::path model;
  std::string action = "mean";
  int threads = 0;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("model", model, "policy.pt (or a checkpoint) written by apnav train", required, file_path);
    a("action", action, "mean: the Gaussian's mean (deployment); sample: draw from it (the reference's evaluation)",
      one_of({"mean", "sample"}));
    a("threads", threads, "LibTorch threads (0: leave LibTorch's default)", between(0, 1024));
  }
};

class ActorCriticPolicy final : public Policy {
 public:
  using Config = ActorCriticPolicyConfig;
  explicit ActorCriticPolicy(const Config& c)
      : model_(loading_key("model", [&] { return learning::ActorCriticModel(c.model, c.threads); })),
        sample_(c.action == "sample") {}
  void configure(int num_envs) override { model_.configure(num_envs); }
  void reset(int env, std::uint64_t seed) override { model_.reset(env, seed); }
  PerceptionProducts reads() const override { return perception_product::kNone; }
  void act(const ObservationBatch& obs, std::span<float> actions) override { model_.act(obs, actions, sample_); }

 private:
  learning::ActorCriticModel model_;
  bool sample_;
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::ActorCriticPolicy, "apnav.policy.actor_critic",
             "recurrent actor-critic trained by apnav train (LibTorch): grid ResNet + MLP + GRU + Gaussian head")
