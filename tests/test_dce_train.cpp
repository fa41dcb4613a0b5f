// Training the collision-encoding VAE: it learns on a small seeded dataset, and bad datasets get a
// clear error.
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apnav/error.hpp"
#include "apnav/rng.hpp"
#include "apnav/learning/dce_dataset.hpp"
#include "apnav/learning/dce_encoder.hpp"
#include "apnav/learning/dce_train.hpp"
#include "apnav/plugin/task_plugins.hpp"
#include "apnav/sim/vec_env.hpp"
#include "sim_support.hpp"

using ::testing::AllOf;
using ::testing::HasSubstr;

namespace {
// A small seeded dataset of the base scenario's corridors in DIR/data, 12 images per world.
std::filesystem::path write_small_dataset(const apnav::test::TempDir& d, int images, double voxel) {
  auto s = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml", {}, apnav::test::builtin_registry());
  apnav::DceDatasetOptions data;
  data.camera = "sensors.depth";
  data.images = images;
  data.images_per_world = 12;
  data.voxel = voxel;
  data.out = d.path() / "data";
  apnav::write_dce_dataset(s, apnav::RobotModel::load(s.spec().robot), apnav::test::builtin_registry(), data);
  return data.out;
}

// metrics.csv's epoch rows (after the header and the untrained row 0) as numbers.
std::vector<std::vector<double>> epoch_rows(const std::filesystem::path& metrics) {
  std::ifstream in(metrics);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "epoch,train_loss,reconstruction,kl,largest_step_loss,held_out_mse");
  std::getline(in, line);  // epoch 0: the held-out error before training only
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}
}  // namespace

TEST(DceTrain, HeldOutReconstructionImprovesOnASmallDataset) {
  apnav::test::TempDir d;
  apnav::learning::DceTrainOptions o;
  o.data = write_small_dataset(d, 48, 0.1);
  o.out = d.path() / "run";
  o.epochs = 6;
  o.batch = 4;
  o.held_out = 0.25;
  o.seed = 1;
  const auto r = apnav::learning::train_dce(o);
  EXPECT_EQ(r.train_images, 36);
  EXPECT_EQ(r.held_out_images, 12);
  EXPECT_LT(r.final_held_out_mse, 0.7 * r.first_held_out_mse);
  EXPECT_TRUE(std::filesystem::exists(o.out / "dce_vae.pt"));
  EXPECT_TRUE(std::filesystem::exists(o.out / "dce_vae_last.pt"));
  EXPECT_GE(r.best_epoch, 1);
  EXPECT_LE(r.best_held_out_mse, r.final_held_out_mse);
  EXPECT_TRUE(std::filesystem::exists(o.out / "examples" / "00_decoded.png"));
  EXPECT_DOUBLE_EQ(r.learning_rate, 1e-3);  // the CPU network's default
  // Per epoch: the mean step loss is its reconstruction part plus beta times its KL part, and no
  // step's loss is below the mean.
  const auto rows = epoch_rows(o.out / "metrics.csv");
  ASSERT_EQ(rows.size(), 6u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 6u);
    EXPECT_NEAR(row[1], row[2] + o.kl_weight * row[3], 1e-5 * row[1]);
    EXPECT_GT(row[3], 0.0);
    EXPECT_GE(row[4], row[1]);
    EXPECT_LE(row[4], r.largest_step_loss + 1e-6);  // the file holds 6 decimals
  }

  // The trained encoder drives the observation: a scenario with apnav.encoder.dce.
  auto with_dce = apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml",
                                        {"encoder={plugin: apnav.encoder.dce, weights: \"" + (o.out / "dce_vae.pt").string() + "\"}",
                                         "env.num_envs=2"},
                                        apnav::test::builtin_registry());
  apnav::RobotModel robot = apnav::RobotModel::load(with_dce.spec().robot);
  apnav::VecEnv env(with_dce, robot);
  const auto obs = env.observations();
  ASSERT_EQ(obs.state_dim, 84);
  bool differs = false;
  for (int k = 20; k < 84; ++k) {
    ASSERT_TRUE(std::isfinite(obs.state[k]));
    differs = differs || obs.state[k] != obs.state[84 + k];
  }
  EXPECT_TRUE(differs);  // two envs, two worlds, two latents
  // Mean latents are deterministic.
  apnav::learning::DceEncoder a(o.out / "dce_vae.pt", false, 0, 1), b(o.out / "dce_vae.pt", false, 0, 1);
  std::vector<float> img(135 * 240, 0.5f), za(64), zb(64);
  a.encode(img.data(), 1, za.data());
  b.encode(img.data(), 1, zb.data());
  EXPECT_EQ(za, zb);

  // The paper's 270 x 480 network trains on the same data and its file records the architecture:
  // the encoder loads it without being told.
  o.out = d.path() / "paper";
  o.architecture = "paper";
  o.epochs = 2;
  const auto p = apnav::learning::train_dce(o);
  EXPECT_GT(p.parameters, 2 * r.parameters);
  EXPECT_LT(p.final_held_out_mse, p.first_held_out_mse);
  EXPECT_DOUBLE_EQ(p.learning_rate, 3e-4);  // the paper network's default: 1e-3 diverges on it
  apnav::learning::DceEncoder paper(o.out / "dce_vae.pt", false, 0, 1);
  EXPECT_EQ(paper.latent_dim(), 64);
  paper.encode(img.data(), 1, za.data());
  for (float v : za) EXPECT_TRUE(std::isfinite(v));
  // Its encoder alone flies the same: the same latents in float and int8, from a file a fifth the size.
  const auto encoder_file = d.path() / "paper_encoder.pt";
  const auto encoder_parameters = apnav::learning::write_dce_encoder(o.out / "dce_vae.pt", encoder_file);
  EXPECT_GT(encoder_parameters, 0);
  EXPECT_LT(5 * encoder_parameters, 2 * p.parameters);
  EXPECT_LT(std::filesystem::file_size(encoder_file), std::filesystem::file_size(o.out / "dce_vae.pt") / 4);
  for (auto precision : {apnav::learning::DcePrecision::kFloat32, apnav::learning::DcePrecision::kInt8}) {
    apnav::learning::DceEncoder whole(o.out / "dce_vae.pt", false, 0, 1, precision), alone(encoder_file, false, 0, 1, precision);
    whole.encode(img.data(), 1, za.data());
    alone.encode(img.data(), 1, zb.data());
    EXPECT_EQ(za, zb);
  }
  EXPECT_THAT([&] { apnav::learning::write_dce_encoder(o.out / "metrics.csv", d.path() / "x.pt"); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("metrics.csv")));
  o.architecture = "nonsense";
  o.out = d.path() / "nonsense";
  EXPECT_THAT([&] { apnav::learning::train_dce(o); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("--architecture: DCE architecture must be cpu or paper")));
}

TEST(DceTrain, AResumedRunGoesOnAsIfItHadNotStopped) {
  apnav::test::TempDir d;
  apnav::learning::DceTrainOptions o;
  o.data = write_small_dataset(d, 24, 0.2);
  o.epochs = 3;
  o.batch = 4;
  o.held_out = 0.25;
  o.seed = 2;
  o.threads = 1;
  o.examples = 0;
  o.out = d.path() / "whole";
  const auto whole = apnav::learning::train_dce(o);
  // The same run stopped after its first epoch, a row of a second epoch written as the kill came,
  // then resumed to the third.
  o.out = d.path() / "stopped";
  o.epochs = 1;
  apnav::learning::train_dce(o);
  ASSERT_TRUE(std::filesystem::exists(o.out / "checkpoint_latest.pt"));
  { std::ofstream(o.out / "metrics.csv", std::ios::app) << "2,9.999999,9.999999,0.0,9.999999,9.999999\n"; }
  o.epochs = 3;
  o.resume = true;
  const auto resumed = apnav::learning::train_dce(o);
  auto text = [&](const char* name) {
    std::ifstream in(d.path() / name);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(text("stopped/metrics.csv"), text("whole/metrics.csv"));
  EXPECT_EQ(resumed.best_epoch, whole.best_epoch);
  EXPECT_DOUBLE_EQ(resumed.final_held_out_mse, whole.final_held_out_mse);
  EXPECT_DOUBLE_EQ(resumed.first_held_out_mse, whole.first_held_out_mse);
  apnav::learning::DceEncoder a(d.path() / "whole" / "dce_vae_last.pt", false, 0, 1),
      b(d.path() / "stopped" / "dce_vae_last.pt", false, 0, 1);
  std::vector<float> img(135 * 240), za(64), zb(64);
  for (std::size_t i = 0; i < img.size(); ++i) img[i] = static_cast<float>(i % 97) / 97.0f;
  a.encode(img.data(), 1, za.data());
  b.encode(img.data(), 1, zb.data());
  EXPECT_EQ(za, zb);
  // A resume must be the same run: another batch is refused, naming the option; so is a directory
  // with nothing to resume.
  o.batch = 8;
  EXPECT_THAT([&] { apnav::learning::train_dce(o); },
              ::testing::ThrowsMessage<apnav::Error>(AllOf(HasSubstr("checkpoint_latest.pt: --batch is 4 in the run, 8 now"),
                                                           HasSubstr("new --out"))));
  o.batch = 4;
  o.out = d.path() / "empty";
  EXPECT_THAT([&] { apnav::learning::train_dce(o); },
              ::testing::ThrowsMessage<apnav::Error>(HasSubstr("checkpoint_latest.pt: nothing to resume")));
}

TEST(DceTrain, BadDatasetsAreNamed) {
  apnav::test::TempDir d;
  apnav::learning::DceTrainOptions o;
  o.data = d.path() / "none";
  o.out = d.path() / "run";
  try {
    apnav::learning::train_dce(o);
    FAIL();
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("not a DCE dataset (no meta.json"));
  }
  d.write("short/meta.json", R"({"count": 3, "width": 240, "height": 135, "max_range": 10.0})");
  d.write("short/depth.u16", "too short");
  o.data = d.path() / "short";
  try {
    apnav::learning::train_dce(o);
    FAIL();
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("depth.u16: expected 194400 bytes for 3 images, found 9"));
  }
  d.write("garbled/meta.json", "{not json");
  o.data = d.path() / "garbled";
  EXPECT_THROW(apnav::learning::train_dce(o), apnav::Error);
  // Weights that are not this network's.
  const auto bogus = d.write("bogus.pt", "not a torch archive");
  try {
    apnav::learning::DceEncoder enc(bogus, false, 0, 1);
    FAIL();
  } catch (const apnav::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bogus.pt: not a DCE weights file (not a zip archive"));
  }
  EXPECT_THROW(apnav::learning::DceEncoder(d.path() / "missing.pt", false, 0, 1), apnav::Error);
}

TEST(DceEncoder, AnImagesLatentDoesNotDependOnHowManyShareTheCall) {
  // LibTorch's convolutions round a row differently with the batch's size; the encoder runs in
  // chunks of one size, so an env's latent is the same whatever the number of envs (issue 22:
  // an evaluation's table must not depend on --envs or its MPI ranks).
  // int8's too (its calibration seeded: two encoders quantize alike).
  using apnav::learning::DcePrecision;
  for (const char* architecture : {"cpu", "paper"})
    for (const DcePrecision precision : {DcePrecision::kFloat32, DcePrecision::kInt8}) {
    auto enc = apnav::learning::DceEncoder::untrained(architecture, 3, 1, precision);
    const int n = 11, pixels = 135 * 240, dim = enc->latent_dim();
    std::vector<float> images(static_cast<std::size_t>(n) * pixels);
    apnav::Rng rng(4);
    for (float& v : images) v = static_cast<float>(rng.uniform());
    std::vector<float> all(static_cast<std::size_t>(n) * dim), parts(all.size()), one(all.size());
    enc->encode(images.data(), n, all.data());
    enc->encode(images.data(), 5, parts.data());
    enc->encode(images.data() + 5 * pixels, n - 5, parts.data() + 5 * dim);
    for (int i = 0; i < n; ++i) enc->encode(images.data() + i * pixels, 1, one.data() + i * dim);
    EXPECT_EQ(all, parts) << architecture;
    EXPECT_EQ(all, one) << architecture;
    if (precision == DcePrecision::kInt8) {
      std::vector<float> again(all.size());
      apnav::learning::DceEncoder::untrained(architecture, 3, 1, precision)->encode(images.data(), n, again.data());
      EXPECT_EQ(all, again) << architecture << ": a second int8 encoder";
    }
  }
}

namespace {
struct LatentDifference {
  double largest = 0, worst = 0, mean = 0;  // the largest |latent| of float32, the largest and mean differences
};

/// The shipped trained encoder (models/dce_cpu_v1.pt) on the corridor's rendered depth images, in
/// float32 and in `precision`: the latents the policy would see.
LatentDifference trained_latents_against_float32(const std::string& precision, const std::string& model = "dce_cpu_v1.pt") {
  const std::string weights = std::string(APNAV_SOURCE_DIR) + "/models/" + model;
  auto load = [&](const std::string& p) {
    return apnav::Scenario::load(std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml",
                                 {"encoder={plugin: apnav.encoder.dce, weights: \"" + weights + "\", precision: " + p + "}",
                                  "env.num_envs=8"},
                                 apnav::test::builtin_registry());
  };
  auto fp32 = load("float32"), reduced = load(precision);
  apnav::RobotModel robot = apnav::RobotModel::load(fp32.spec().robot);
  apnav::VecEnv a(fp32, robot), b(reduced, robot);
  const auto oa = a.observations(), ob = b.observations();
  EXPECT_EQ(oa.state_dim, ob.state_dim);
  LatentDifference d;
  int n = 0;
  for (int e = 0; e < 8; ++e)
    for (int k = 20; k < 84; ++k) {
      const double x = oa.state[e * oa.state_dim + k], y = ob.state[e * ob.state_dim + k];
      d.largest = std::max(d.largest, std::abs(x));
      d.worst = std::max(d.worst, std::abs(x - y));
      d.mean += std::abs(x - y);
      ++n;
    }
  d.mean /= n;
  std::printf("%s, %s against float32: largest difference %.4g, mean %.4g, largest |latent| %.4g\n", model.c_str(),
              precision.c_str(), d.worst, d.mean, d.largest);
  return d;
}
}  // namespace

TEST(DceEncoder, BFloat16LatentsOfTheTrainedEncoderStayCloseToFloat32s) {
  if (!apnav::learning::cpu_has_bfloat16()) {
    EXPECT_THAT([&] { trained_latents_against_float32("bfloat16"); },
                ::testing::ThrowsMessage<apnav::ConfigError>(HasSubstr("precision: bfloat16 needs")));
    GTEST_SKIP() << "this CPU has no AVX-512 BF16";
  }
  const auto d = trained_latents_against_float32("bfloat16");
  EXPECT_GT(d.worst, 0.0);  // bfloat16 did run
  EXPECT_LT(d.worst, 0.03 * d.largest);
  EXPECT_LT(d.mean, 0.005 * d.largest);
}

TEST(DceEncoder, Int8LatentsOfTheTrainedEncoderStayCloseToFloat32s) {
  // Calibrated on synthetic images, judged on rendered ones.
  ASSERT_TRUE(apnav::learning::int8_inference_available()) << "Debian's LibTorch has oneDNN's quantized engine";
  const auto d = trained_latents_against_float32("int8");
  // A precision it does not know is named with the choices.
  EXPECT_THAT([] { trained_latents_against_float32("int4"); },
              ::testing::ThrowsMessage<apnav::ConfigError>(AllOf(HasSubstr("precision"), HasSubstr("int8"))));
  // Measured: 1.4 % and 0.28 % of the largest latent with AVX-512 VNNI, 1.4 % and 0.35 % with
  // oneDNN's kernels for CPUs without it (ONEDNN_MAX_CPU_ISA=AVX2, 7-bit weights): the bounds hold for both.
  EXPECT_GT(d.worst, 0.0);  // int8 did run
  EXPECT_LT(d.worst, 0.04 * d.largest);
  EXPECT_LT(d.mean, 0.01 * d.largest);
}

TEST(DceEncoder, Int8LatentsOfThePapersEncoderStayCloseToFloat32s) {
  // models/dce_paper_v1.pt, the encoder that scripts/train_paper_architecture.sh trains its policy with.
  // Measured: 0.86 % and 0.16 % of the largest latent with VNNI, 0.66 % and 0.14 % held to AVX2 (8-bit
  // weights there saturated oneDNN's 16-bit sums: 15 % and 2.4 %).
  ASSERT_TRUE(apnav::learning::int8_inference_available()) << "Debian's LibTorch has oneDNN's quantized engine";
  const auto d = trained_latents_against_float32("int8", "dce_paper_v1.pt");
  EXPECT_GT(d.worst, 0.0);
  EXPECT_LT(d.worst, 0.04 * d.largest);
  EXPECT_LT(d.mean, 0.01 * d.largest);
}
