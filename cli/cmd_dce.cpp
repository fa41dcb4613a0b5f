// apnav dce: the Deep Collision Encoder's data, its training, and its encoder alone for flying.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "apnav/config/node.hpp"
#include "apnav/error.hpp"
#include "apnav/learning/dce_dataset.hpp"
#ifdef APNAV_WITH_TORCH
#include "apnav/learning/dce_train.hpp"
#endif
#include "cli.hpp"

namespace apnav::cli {

void add_dce_command(CLI::App& app, const GlobalOptions& g) {
  auto* dce = app.add_subcommand("dce", "the Deep Collision Encoder: training data, training, the encoder for flying");
  dce->require_subcommand(1);
  auto* ds = dce->add_subcommand("dataset", "render depth images and their collision images from random poses");
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    std::vector<std::string> worlds;
    std::vector<int> obstacles = {0, 10, 20, 30, 40};
    std::string world_sweep;
    DceDatasetOptions o;
  };
  auto x = std::make_shared<Opts>();
  ds->add_option("scenario", x->scenario, "scenario whose depth camera and corridor settings are used")->required();
  ds->add_option("--images", x->o.images, "images to write")->check(CLI::Range(1, 10000000));
  ds->add_option("--images-per-world", x->o.images_per_world, "images per generated world")->check(CLI::Range(1, 100000));
  ds->add_option("--seed", x->o.seed, "seed");
  ds->add_option("--camera", x->o.camera, "the depth sensor's key in the scenario")->default_val("sensors.depth");
  auto* obstacles = ds->add_option("--obstacles", x->obstacles,
                                   "shorthand for --world-sweep num_obstacles=...; applied when the world has that key "
                                   "(default 0,10,20,30,40)")
                        ->delimiter(',')
                        ->check(CLI::Range(0, 10000));
  ds->add_option("--world-sweep", x->world_sweep,
                 "a key of the scenario's world plugin and the values drawn per world: KEY=V1,V2,...")
      ->excludes(obstacles);
  ds->add_option("--worlds", x->worlds, "mesh-world descriptions mixed in (one world in four), comma-separated")->delimiter(',');
  ds->add_option("--robot-radius", x->o.robot_radius, "radius the obstacles are inflated by (m)")->check(CLI::Range(0.0, 5.0));
  ds->add_option("--voxel", x->o.voxel, "resolution of the clearance field the collision images are traced in (m)")
      ->check(CLI::Range(0.01, 1.0));
  ds->add_option("--previews", x->o.previews, "also write the first N pairs as PNG (previews/)")->check(CLI::Range(0, 100000));
  ds->add_option("--set", x->sets, "override a scenario value: KEY.PATH=VALUE (repeatable)");
  ds->add_option("--out", x->o.out, "output directory")->required();
  ds->callback([x, obstacles, &g] {
    auto registry = make_registry(g);
    Scenario s = Scenario::load(x->scenario, x->sets, *registry);
    RobotModel robot = RobotModel::load(s.spec().robot);
    if (!x->world_sweep.empty()) {
      const auto [key, values] = parse_sweep("--world-sweep", x->world_sweep);
      x->o.world_key = key;
      x->o.world_values = values;
    } else if (const Plugin* w = s.find("world"); w != nullptr && config::find_path(w->resolved_config(), "num_obstacles")) {
      x->o.world_key = "num_obstacles";
      for (int n : x->obstacles) x->o.world_values.push_back(std::to_string(n));
    } else if (obstacles->count() > 0) {
      throw ConfigError("--obstacles: the scenario's world has no key num_obstacles; sweep a key of its own with --world-sweep");
    }
    for (const auto& w : x->worlds) x->o.mesh_worlds.emplace_back(w);
    if (std::filesystem::exists(x->o.out / "meta.json"))
      throw Error(x->o.out.string() + " already holds a dataset (meta.json); choose another --out");
    const auto t0 = std::chrono::steady_clock::now();
    const int n = write_dce_dataset(s, robot, *registry, x->o);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << fmt::format("wrote {} depth + collision images to {} in {:.1f} s ({:.1f} images/s)\n", n,
                             x->o.out.string(), sec, n / sec);
  });
  auto* train = dce->add_subcommand("train", "train the collision-encoding VAE on a dataset (LibTorch, CPU)");
#ifdef APNAV_WITH_TORCH
  auto t = std::make_shared<learning::DceTrainOptions>();
  train->add_option("data", t->data, "dataset directory written by apnav dce dataset")->required();
  train->add_option("--out", t->out, "run directory")->required();
  train->add_option("--epochs", t->epochs, "passes over the training images")->check(CLI::Range(0, 100000));
  train->add_option("--batch", t->batch, "images per gradient step")->check(CLI::Range(1, 100000));
  train->add_option("--lr", t->learning_rate, "Adam learning rate (default: 1e-3 for cpu, 3e-4 for paper)")
      ->check(CLI::PositiveNumber);
  train->add_option("--kl-weight", t->kl_weight, "weight of the KL term (beta)")->check(CLI::NonNegativeNumber);
  train->add_option("--held-out", t->held_out, "share of images kept for evaluation")->check(CLI::Range(0.0, 0.9));
  train->add_option("--seed", t->seed, "seed");
  train->add_option("--architecture", t->architecture, "cpu: the CPU default; paper: the paper's 270 x 480 network")
      ->check(CLI::IsMember({"cpu", "paper"}));
  train->add_option("--threads", t->threads, "LibTorch threads (0: one per core)")->check(CLI::Range(0, 1024));
  train->add_flag("--resume", t->resume, "go on from --out's checkpoint_latest.pt (written after every epoch) to --epochs");
  train->callback([t] {
    if (!t->resume && std::filesystem::exists(t->out / "dce_vae.pt"))
      throw Error((t->out / "dce_vae.pt").string() + " exists; choose another --out" +
                  (std::filesystem::exists(t->out / "checkpoint_latest.pt") ? ", or --resume to go on from its checkpoint" : ""));
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = learning::train_dce(*t);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << fmt::format("trained on {} images, {} held out: held-out reconstruction MSE {:.5f} -> {:.5f} "
                             "(best {:.5f} at epoch {}; the mean training image scores {:.5f}; Adam at {:g}, largest step loss {:.1f}) in {:.1f} s\nweights (best epoch, {} network, {} parameters): {}\n",
                             r.train_images, r.held_out_images, r.first_held_out_mse, r.final_held_out_mse,
                             r.best_held_out_mse, r.best_epoch, r.mean_image_mse, r.learning_rate, r.largest_step_loss, sec, t->architecture, r.parameters, r.weights.string());
  });
#else
  train->allow_extras();
  train->callback([] { throw Error("this apnav was built without LibTorch (install libtorch-dev and rebuild)"); });
#endif
  auto* enc = dce->add_subcommand("encoder", "write a DCE weights file's encoder alone: what flying needs, a fifth of the paper network's file");
#ifdef APNAV_WITH_TORCH
  struct EncoderOpts {
    std::filesystem::path weights, out;
  };
  auto e = std::make_shared<EncoderOpts>();
  enc->add_option("weights", e->weights, "weights written by apnav dce train (dce_vae.pt)")->required()->check(CLI::ExistingFile);
  enc->add_option("--out", e->out, "the encoder's file")->required();
  enc->callback([e] {
    const auto n = learning::write_dce_encoder(e->weights, e->out);
    std::cout << fmt::format("{}: the encoder of {} ({} parameters, {:.1f} MB)\n", e->out.string(), e->weights.string(), n,
                             static_cast<double>(std::filesystem::file_size(e->out)) / 1e6);
  });
#else
  enc->allow_extras();
  enc->callback([] { throw Error("this apnav was built without LibTorch (install libtorch-dev and rebuild)"); });
#endif
}

}  // namespace apnav::cli
