// Training the Deep Collision Encoder (a VAE over depth images whose decoder reconstructs the
// collision image) on data written by `apnav dce dataset`. LibTorch stays behind this header.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace apnav::learning {

struct DceTrainOptions {
  std::filesystem::path data;        ///< a dataset directory (meta.json, depth.u16, collision.u16)
  std::filesystem::path out;         ///< run directory: weights, metrics.csv, decoded examples
  int epochs = 10;
  int batch = 32;
  /// Adam's rate; 0: the architecture's default (dce_default_learning_rate). At 1e-3 the paper's
  /// network's log-variances diverge within its first 200 steps (docs/DCE.md).
  double learning_rate = 0.0;
  double kl_weight = 3.0;            ///< beta; the authors' weights were trained with 3
  double held_out = 0.1;             ///< share of the images kept for evaluation
  int latent = 64;
  std::string architecture = "cpu";  ///< cpu (the CPU default) or paper (270 x 480, docs/DCE.md)
  int examples = 4;                  ///< decoded held-out examples written as PNG
  std::uint64_t seed = 0;
  int threads = 0;                   ///< LibTorch intra-op threads; 0 = one per core
  bool resume = false;               ///< go on from `out`/checkpoint_latest.pt (written after every epoch)
};

struct DceTrainResult {
  int train_images = 0, held_out_images = 0;
  double first_held_out_mse = 0.0;   ///< reconstruction error before training
  double mean_image_mse = 0.0;       ///< baseline: every held-out image predicted by the mean training image
  double final_held_out_mse = 0.0;   ///< after the last epoch
  double best_held_out_mse = 1e30;   ///< of the best epoch (whose weights dce_vae.pt holds)
  int best_epoch = 0;
  std::filesystem::path weights;
  std::int64_t parameters = 0;       ///< of the whole VAE (encoder + decoder)
  double learning_rate = 0.0;        ///< the rate used (options' or the architecture's default)
  double largest_step_loss = 0.0;    ///< the largest loss of one step in the epochs run (a divergence shows here)
};

/// Writes the encoder of a DCE weights file alone to `out` (what apnav.encoder.dce and int8 need; the
/// decoder serves training only and holds most of the paper network's weights); returns the encoder's
/// parameter count. Throws apnav::Error naming the file when `weights` is not a DCE weights file.
std::int64_t write_dce_encoder(const std::filesystem::path& weights, const std::filesystem::path& out);

/// Adam's default rate for an architecture ("cpu": 1e-3, "paper": 3e-4); throws std::invalid_argument
/// on another name.
double dce_default_learning_rate(const std::string& architecture);

/// Trains, writing `out`/dce_vae.pt (the epoch with the lowest held-out error), dce_vae_last.pt (the
/// last epoch), metrics.csv (per epoch: the mean loss of its steps, that loss's reconstruction and KL
/// parts per image, its largest step's loss, the held-out MSE), decoded held-out examples and, after
/// every epoch, checkpoint_latest.pt (network, optimiser, random generator), from which `resume` goes
/// on as if the run had not stopped. Throws apnav::Error on a missing or malformed dataset, and on a
/// resume whose settings differ from the checkpoint's (naming the option).
DceTrainResult train_dce(const DceTrainOptions& options);

}  // namespace apnav::learning
