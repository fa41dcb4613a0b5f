#include "apnav/learning/dce_train.hpp"

#include <fmt/format.h>
#include <torch/torch.h>

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/pictures.hpp"
#include "archive_check.hpp"
#include "compute_threads.hpp"
#include "dce_vae.hpp"
#include "save_atomically.hpp"

namespace apnav::learning {
namespace fs = std::filesystem;
namespace {



struct Data {
  torch::Tensor depth;      // N x 1 x H x W, the reference encoding: -1 invalid, 1 far, else z / max
  torch::Tensor collision;  // N x 1 x H x W in [0, 1]: collision distance / max range (1 = beyond)
  int width = 0, height = 0;
  float max_range = 10.0f;
};

Data load(const fs::path& dir) {
  const fs::path meta_file = dir / "meta.json";
  if (!fs::exists(meta_file)) throw Error(dir.string() + ": not a DCE dataset (no meta.json; make one with apnav dce dataset)");
  nlohmann::json meta;
  try {
    std::ifstream in(meta_file);
    meta = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw Error(meta_file.string() + ": unreadable: " + e.what());
  }
  Data d;
  std::int64_t n = 0;
  try {
    n = meta.at("count").get<std::int64_t>();
    d.width = meta.at("width").get<int>();
    d.height = meta.at("height").get<int>();
    d.max_range = meta.at("max_range").get<float>();
  } catch (const std::exception& e) {
    throw Error(meta_file.string() + ": missing or wrong key (" + e.what() + ")");
  }
  if (d.width != 240 || d.height != 135)
    throw Error(fmt::format("{}: images are {}x{}; this encoder takes 240x135", meta_file.string(), d.width, d.height));
  const std::int64_t px = static_cast<std::int64_t>(d.width) * d.height;
  auto read = [&](const char* name) {
    const fs::path f = dir / name;
    std::error_code ec;
    const auto size = fs::file_size(f, ec);
    if (ec || size != static_cast<std::uintmax_t>(n * px * 2))
      throw Error(fmt::format("{}: expected {} bytes for {} images, found {}", f.string(), n * px * 2, n,
                              ec ? std::string("no file") : std::to_string(size)));
    std::vector<std::uint16_t> raw(static_cast<std::size_t>(n * px));
    std::ifstream in(f, std::ios::binary);
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 2));
    return raw;
  };
  const auto depth = read("depth.u16");
  const auto coll = read("collision.u16");
  d.depth = torch::empty({n, 1, d.height, d.width});
  d.collision = torch::empty({n, 1, d.height, d.width});
  float* dp = d.depth.data_ptr<float>();
  float* cp = d.collision.data_ptr<float>();
  const float inv = 1.0f / (1000.0f * d.max_range);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    dp[i] = depth[i] == 0 ? -1.0f : depth[i] == 65535 ? 1.0f : std::min(1.0f, depth[i] * inv);
    cp[i] = coll[i] == 65535 ? 1.0f : std::min(1.0f, coll[i] * inv);
  }
  return d;
}

void write_example(const torch::Tensor& img, const Data& d, const fs::path& file) {
  DepthFrame f;
  f.width = d.width;
  f.height = d.height;
  f.max_range = d.max_range;
  auto c = img.contiguous();
  const float* p = c.data_ptr<float>();
  f.metres.assign(p, p + d.width * d.height);
  for (float& v : f.metres) v = v >= 0.999f ? std::numeric_limits<float>::infinity() : v * d.max_range;
  write_depth_png(f, file);
}

// What a resumed run must share with its checkpoint to go on as the same run.
struct RunSettings {
  std::int64_t architecture, latent, batch, train_images, held_out_images;
  std::uint64_t seed;
  double learning_rate, kl_weight;
};

// After every epoch: network, optimiser, the random generator (the next epoch's shuffle and latent
// noise) and the progress, written whole or not at all.
void save_checkpoint(const fs::path& file, const RunSettings& s, int epoch, VaeNet& vae, torch::optim::Adam& opt,
                     const DceTrainResult& r) {
  torch::serialize::OutputArchive ar, net, opt_ar;
  vae.save(net);
  ar.write("vae", net);
  opt.save(opt_ar);
  ar.write("optimizer", opt_ar);
  ar.write("settings", torch::tensor({s.architecture, s.latent, s.batch, s.train_images, s.held_out_images,
                                      static_cast<std::int64_t>(s.seed)}, torch::kLong), true);
  ar.write("rates", torch::tensor({s.learning_rate, s.kl_weight}, torch::kDouble), true);
  ar.write("progress", torch::tensor({static_cast<double>(epoch), r.best_held_out_mse, static_cast<double>(r.best_epoch),
                                      r.first_held_out_mse}, torch::kDouble), true);
  ar.write("generator", at::detail::getDefaultCPUGenerator().get_state(), true);
  save_atomically(ar, file);
}

// Restores what save_checkpoint wrote; returns the last finished epoch.
int load_checkpoint(const fs::path& file, const RunSettings& s, VaeNet& vae, torch::optim::Adam& opt, DceTrainResult& r) {
  if (!fs::exists(file)) throw Error(file.string() + ": nothing to resume (no checkpoint; train without --resume)");
  verify_archive(file, "DCE training checkpoint");
  try {
    torch::serialize::InputArchive ar, net, opt_ar;
    ar.load_from(file.string());
    torch::Tensor st, rates, progress, generator;
    ar.read("settings", st, true);
    ar.read("rates", rates, true);
    ar.read("progress", progress, true);
    ar.read("generator", generator, true);
    if (st.numel() != 6 || rates.numel() != 2 || progress.numel() != 4)
      throw std::runtime_error("records of unexpected sizes");
    auto was = st.accessor<std::int64_t, 1>();
    const std::int64_t now[] = {s.architecture, s.latent, s.batch, s.train_images, s.held_out_images,
                                static_cast<std::int64_t>(s.seed)};
    const char* names[] = {"--architecture", "the latent size", "--batch", "the training images (the dataset or --held-out)",
                           "the held-out images (the dataset or --held-out)", "--seed"};
    for (int i = 0; i < 6; ++i) {
      if (was[i] == now[i]) continue;
      auto shown = [i](std::int64_t v) { return i == 0 ? std::string(v == 1 ? "paper" : "cpu") : std::to_string(v); };
      throw Error(fmt::format("{}: {} is {} in the run, {} now; resume with the run's, or train into a new --out",
                              file.string(), names[i], shown(was[i]), shown(now[i])));
    }
    const double now_rates[] = {s.learning_rate, s.kl_weight};
    const char* rate_names[] = {"--lr", "--kl-weight"};
    for (int i = 0; i < 2; ++i)
      if (rates[i].item<double>() != now_rates[i])
        throw Error(fmt::format("{}: {} is {} in the run, {} now; resume with the run's, or train into a new --out",
                                file.string(), rate_names[i], rates[i].item<double>(), now_rates[i]));
    ar.read("vae", net);
    vae.load(net);
    ar.read("optimizer", opt_ar);
    opt.load(opt_ar);
    auto p = progress.accessor<double, 1>();
    r.best_held_out_mse = p[1];
    r.best_epoch = static_cast<int>(p[2]);
    r.first_held_out_mse = p[3];
    at::Generator g = at::detail::getDefaultCPUGenerator();  // a handle to the global generator
    g.set_state(generator);
    return static_cast<int>(p[0]);
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": corrupt checkpoint (" + std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  } catch (const Error&) {
    throw;  // a settings mismatch, already named
  } catch (const std::runtime_error& e) {
    throw Error(file.string() + ": corrupt checkpoint (" + e.what() + ")");
  }
}

// A resumed run's metrics.csv keeps the rows up to its checkpoint's epoch: an epoch the kill cut
// after its row was written is trained again and written once.
void keep_metrics_rows(const fs::path& file, int last_epoch) {
  std::ifstream in(file);
  std::string header, line, kept;
  if (!std::getline(in, header)) throw Error(file.string() + ": missing or empty; the run directory is not whole");
  kept = header + "\n";
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    int epoch = 0;
    const auto comma = line.find(',');
    const auto [end, ec] = std::from_chars(line.data(), line.data() + std::min(comma, line.size()), epoch);
    if (ec != std::errc() || end != line.data() + std::min(comma, line.size()))
      throw Error(fmt::format("{}: row '{}': expected an epoch number first", file.string(), line));
    if (epoch <= last_epoch) kept += line + "\n";
  }
  in.close();
  write_file_atomically(file, kept);
}

}  // namespace

double dce_default_learning_rate(const std::string& architecture) {
  // At 1e-3 the paper network's log-variances swung to +47 and -443 within 200 steps on the dataset
  // of scripts/train_paper_architecture.sh (KL terms of 1e18), at 3e-4 they stayed within [-6.4, 3]
  // (docs/DCE.md).
  return parse_dce_architecture(architecture) == DceArchitecture::kPaper ? 3e-4 : 1e-3;
}

std::int64_t write_dce_encoder(const fs::path& weights, const fs::path& out) {
  std::shared_ptr<VaeNet> vae;
  try {
    vae = load_vae(weights);
  } catch (const c10::Error& e) {
    throw Error(weights.string() + ": not a DCE weights file (" + std::string(e.what_without_backtrace()) + ")");
  } catch (const std::invalid_argument& e) {
    throw Error(weights.string() + ": " + e.what());
  }
  if (fs::weakly_canonical(weights) == fs::weakly_canonical(out))
    throw Error(out.string() + ": --out is the weights file itself; write the encoder to another file");
  if (out.has_parent_path()) make_directories(out.parent_path());
  save_vae(*vae, out, VaeParts::kEncoder);
  std::int64_t n = 0;
  auto children = vae->named_children();
  for (const auto& name : vae->encoder_modules())
    for (const auto& p : children[name]->parameters()) n += p.numel();
  return n;
}

DceTrainResult train_dce(const DceTrainOptions& o) {
  torch::manual_seed(o.seed);
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  set_compute_threads(threads);
  Data d = load(o.data);
  const std::int64_t n = d.depth.size(0);
  const std::int64_t n_eval = std::max<std::int64_t>(1, static_cast<std::int64_t>(o.held_out * static_cast<double>(n)));
  const std::int64_t n_train = n - n_eval;
  if (n_train < 1) throw Error(o.data.string() + ": too few images to train (" + std::to_string(n) + ")");
  auto train_x = d.depth.narrow(0, 0, n_train), train_y = d.collision.narrow(0, 0, n_train);
  auto eval_x = d.depth.narrow(0, n_train, n_eval), eval_y = d.collision.narrow(0, n_train, n_eval);

  std::shared_ptr<VaeNet> vae;
  try {
    vae = make_vae(parse_dce_architecture(o.architecture), o.latent);
  } catch (const std::invalid_argument& e) {
    throw Error(std::string("--architecture: ") + e.what());
  }
  const double learning_rate = o.learning_rate > 0.0 ? o.learning_rate : dce_default_learning_rate(o.architecture);
  torch::optim::Adam opt(vae->parameters(), torch::optim::AdamOptions(learning_rate));
  // In chunks of a training batch: all 900 held-out images of the paper's network in one call took
  // more than the machine's 24 GB (killed by the kernel at the end of its first epoch).
  auto held_out_mse = [&] {
    torch::NoGradGuard ng;
    vae->eval();
    double squared_error = 0.0;
    for (std::int64_t b = 0; b < n_eval; b += o.batch) {
      const std::int64_t k = std::min<std::int64_t>(o.batch, n_eval - b);
      auto [mu, logvar] = vae->encode(eval_x.narrow(0, b, k));
      squared_error += torch::mse_loss(vae->decode(mu), eval_y.narrow(0, b, k), torch::Reduction::Sum).item<double>();
    }
    return squared_error / static_cast<double>(eval_y.numel());
  };
  make_directories(o.out);
  DceTrainResult r;
  r.train_images = static_cast<int>(n_train);
  r.held_out_images = static_cast<int>(n_eval);
  r.learning_rate = learning_rate;
  const RunSettings settings{parse_dce_architecture(o.architecture) == DceArchitecture::kPaper ? 1 : 0,
                             o.latent, o.batch, n_train, n_eval, o.seed, learning_rate, o.kl_weight};
  const fs::path checkpoint = o.out / "checkpoint_latest.pt";
  int first_epoch = 1;
  if (o.resume) {
    const int done = load_checkpoint(checkpoint, settings, *vae, opt, r);
    first_epoch = done + 1;
    keep_metrics_rows(o.out / "metrics.csv", done);
  } else {
    r.first_held_out_mse = held_out_mse();
    std::ofstream fresh(o.out / "metrics.csv");
    fresh << "epoch,train_loss,reconstruction,kl,largest_step_loss,held_out_mse\n"
          << fmt::format("0,,,,,{:.6f}\n", r.first_held_out_mse);
  }
  std::ofstream metrics(o.out / "metrics.csv", std::ios::app);
  {  // What a latent that says nothing can do: every held-out image predicted as the mean training image.
    torch::NoGradGuard ng;
    r.mean_image_mse = torch::mse_loss(train_y.mean(0, true).expand_as(eval_y), eval_y).item<double>();
  }
  if (first_epoch > o.epochs && o.epochs > 0) r.final_held_out_mse = held_out_mse();  // a finished run resumed
  for (int epoch = first_epoch; epoch <= o.epochs; ++epoch) {
    vae->train();
    auto perm = torch::randperm(n_train, torch::kLong);
    double sum = 0.0, sum_rec = 0.0, sum_kl = 0.0, largest = 0.0;
    int batches = 0;
    for (std::int64_t b = 0; b < n_train; b += o.batch) {
      auto idx = perm.narrow(0, b, std::min<std::int64_t>(o.batch, n_train - b));
      auto x = train_x.index_select(0, idx), y = train_y.index_select(0, idx);
      auto [mu, logvar] = vae->encode(x);
      auto z = mu + torch::exp(0.5 * logvar) * torch::randn_like(mu);
      auto recon = vae->decode(z);
      auto rec = torch::mse_loss(recon, y, torch::Reduction::Sum) / static_cast<double>(x.size(0));
      auto kl = -0.5 * torch::sum(1 + logvar - mu.pow(2) - logvar.exp()) / static_cast<double>(x.size(0));
      auto loss = rec + o.kl_weight * kl;
      opt.zero_grad();
      loss.backward();
      opt.step();
      const double step_loss = loss.item<double>();
      sum += step_loss;
      sum_rec += rec.item<double>();
      sum_kl += kl.item<double>();
      largest = std::max(largest, step_loss);
      ++batches;
    }
    r.final_held_out_mse = held_out_mse();
    const double per_step = 1.0 / std::max(1, batches);
    r.largest_step_loss = std::max(r.largest_step_loss, largest);
    metrics << fmt::format("{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n", epoch, sum * per_step, sum_rec * per_step,
                           sum_kl * per_step, largest, r.final_held_out_mse) << std::flush;
    if (r.final_held_out_mse < r.best_held_out_mse) {  // keep the best epoch (written atomically)
      r.best_held_out_mse = r.final_held_out_mse;
      r.best_epoch = epoch;
      save_vae(*vae, o.out / "dce_vae.pt");
    }
    save_checkpoint(checkpoint, settings, epoch, *vae, opt, r);
  }
  r.parameters = 0;
  for (const auto& p : vae->parameters()) r.parameters += p.numel();
  if (o.epochs == 0) r.final_held_out_mse = r.best_held_out_mse = r.first_held_out_mse;
  {
    torch::NoGradGuard ng;
    vae->eval();
    const std::int64_t k = std::min<std::int64_t>(o.examples, n_eval);
    auto [mu, logvar] = vae->encode(eval_x.narrow(0, 0, k));
    auto recon = vae->decode(mu);
    for (std::int64_t i = 0; i < k; ++i) {
      write_example(eval_y[i][0], d, o.out / "examples" / fmt::format("{:02d}_target.png", i));
      write_example(recon[i][0], d, o.out / "examples" / fmt::format("{:02d}_decoded.png", i));
    }
  }
  // dce_vae.pt is the best epoch by held-out error, dce_vae_last.pt the last.
  save_vae(*vae, o.out / "dce_vae_last.pt");
  if (!fs::exists(o.out / "dce_vae.pt")) save_vae(*vae, o.out / "dce_vae.pt");
  r.weights = o.out / "dce_vae.pt";
  return r;
}

}  // namespace apnav::learning
