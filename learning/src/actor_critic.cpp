#include "apnav/learning/actor_critic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/rng.hpp"
#include "compute_threads.hpp"
#include "fixed_batch.hpp"
#include "policy_file.hpp"

namespace apnav::learning {

struct ActorCriticModel::Impl {
  std::filesystem::path file;
  ActorCriticNet net{nullptr};
  torch::Tensor hidden;  // num_envs x gru
  std::vector<Rng> rngs;
  torch::Tensor pad_state, pad_grid, pad_hidden;  // the last chunk's rows (fixed_chunk)
};

ActorCriticModel::ActorCriticModel(const std::filesystem::path& file, int threads) : impl_(std::make_unique<Impl>()) {
  impl_->file = file;
  auto ar = open_policy_archive(file);
  impl_->net = load_network(ar, file);
  impl_->net->eval();
  set_compute_threads(threads);
}

ActorCriticModel::~ActorCriticModel() = default;

int ActorCriticModel::state_dim() const { return impl_->net->shape.state_dim; }
int ActorCriticModel::grid_cells() const {
  const int s = impl_->net->shape.grid_side;
  return s * s * s;
}
const std::filesystem::path& ActorCriticModel::file() const { return impl_->file; }

void ActorCriticModel::configure(int num_envs) {
  impl_->hidden = torch::zeros({num_envs, impl_->net->shape.gru});
  impl_->rngs.assign(static_cast<std::size_t>(num_envs), Rng(0));
}

void ActorCriticModel::reset(int env, std::uint64_t seed) {
  impl_->hidden[env].zero_();
  impl_->rngs.at(static_cast<std::size_t>(env)).seed(seed);
}

void ActorCriticModel::act(const ObservationBatch& obs, std::span<float> actions, bool sample) {
  auto& m = *impl_;
  if (obs.num_envs != m.hidden.size(0))
    throw Error(fmt::format("{}: configured for {} envs, asked for {}", m.file.string(), m.hidden.size(0), obs.num_envs));
  if (obs.state_dim != state_dim())
    throw Error(fmt::format("{}: the network takes a {}-value state vector, the scenario gives {} (another encoder or "
                            "observation layout?)", m.file.string(), state_dim(), obs.state_dim));
  const bool wants_grid = m.net->shape.grid_side > 0;
  if (wants_grid && (obs.grid == nullptr || obs.grid_cells != grid_cells()))
    throw Error(fmt::format("{}: the network takes the {}-cell local grid; the scenario {}", m.file.string(), grid_cells(),
                            obs.grid ? fmt::format("gives {} cells", obs.grid_cells) : std::string("observes no grid (observation.grid: false)")));
  // The reverse too: a grid the network would silently ignore is a scenario it was not trained for.
  if (!wants_grid && obs.grid != nullptr)
    throw Error(fmt::format("{}: the network takes no local grid (trained with observation.grid: false); the scenario "
                            "observes the {}-cell grid: set observation.grid: false or use a policy trained with the grid",
                            m.file.string(), obs.grid_cells));
  torch::NoGradGuard ng;
  auto state = torch::from_blob(const_cast<float*>(obs.state), {obs.num_envs, obs.state_dim});
  torch::Tensor grid;
  if (wants_grid) grid = torch::from_blob(const_cast<std::uint8_t*>(obs.grid), {obs.num_envs, obs.grid_cells}, torch::kUInt8);
  // In chunks of one size: an env's actions do not depend on how many envs share the call.
  for (std::int64_t first = 0; first < obs.num_envs; first += kFixedBatch) {
    const std::int64_t rows = std::min<std::int64_t>(kFixedBatch, obs.num_envs - first);
    torch::Tensor g;
    if (wants_grid) g = fixed_chunk(grid, first, m.pad_grid);
    auto [mu, log_std, h] =
        m.net->step(m.net->features(fixed_chunk(state, first, m.pad_state), g), fixed_chunk(m.hidden, first, m.pad_hidden));
    m.hidden.narrow(0, first, rows).copy_(h.narrow(0, 0, rows));
    auto mu_c = mu.contiguous();
    auto log_std_c = log_std.contiguous();
    const float* pm = mu_c.data_ptr<float>();
    const float* pl = log_std_c.data_ptr<float>();
    for (std::int64_t r = 0; r < rows; ++r) {
      const auto i = static_cast<std::size_t>(first + r);
      for (int k = 0; k < kActionDim; ++k) {
        const std::size_t j = static_cast<std::size_t>(r) * kActionDim + static_cast<std::size_t>(k);
        float a = pm[j];
        // std::exp per value, not a vectorised exp over the chunk, whose scalar tail rounds otherwise.
        if (sample) a += std::exp(pl[j]) * static_cast<float>(m.rngs[i].normal());
        actions[i * kActionDim + static_cast<std::size_t>(k)] = std::clamp(a, -1.0f, 1.0f);
      }
    }
  }
}

void average_policies(const std::vector<std::filesystem::path>& files, const std::filesystem::path& out) {
  if (files.empty()) throw Error("average: no policy files given");
  torch::NoGradGuard no_grad;
  auto first_ar = open_policy_archive(files.front());
  ActorCriticNet sum = load_network(first_ar, files.front());
  auto sum_params = sum->named_parameters();
  auto sum_buffers = sum->named_buffers();
  for (std::size_t i = 1; i < files.size(); ++i) {
    auto ar = open_policy_archive(files[i]);
    ActorCriticNet net = load_network(ar, files[i]);
    // The shape record (buffers "shape_*") names the whole architecture: equal records, equal tensors.
    for (const auto& b : net->named_buffers()) {
      const auto* mine = sum_buffers.find(b.key());
      if (mine == nullptr || (b.key().starts_with("shape_") && !torch::equal(*mine, b.value())) ||
          mine->sizes() != b.value().sizes())
        throw Error(fmt::format("{}: another network shape than {} (buffer {})", files[i].string(),
                                files.front().string(), b.key()));
      if (!b.key().starts_with("shape_")) mine->add_(b.value());
    }
    for (const auto& p : net->named_parameters()) sum_params[p.key()].add_(p.value());
  }
  const double n = static_cast<double>(files.size());
  for (auto& p : sum_params) p.value().div_(n);
  for (auto& b : sum_buffers)
    if (!b.key().starts_with("shape_")) b.value().div_(n);
  torch::serialize::OutputArchive ar;
  write_format(ar, false);
  write_network(ar, sum);
  if (out.has_parent_path()) make_directories(out.parent_path());
  save_atomically(ar, out);
}

}  // namespace apnav::learning
