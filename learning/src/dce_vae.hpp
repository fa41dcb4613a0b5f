// The collision-encoding VAE (private to apnav_learning). Two architectures with one interface:
// 135 x 240 depth in (the camera's native image, reference encoding), 135 x 240 collision image out.
#pragma once

#include <torch/torch.h>

#include "archive_check.hpp"
#include "save_atomically.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace apnav::learning {

enum class DceArchitecture : std::int64_t { kCpu = 0, kPaper = 1 };

/// The encoder's convolutional trunk as a sequence of operations, so that one definition of each
/// network serves every arithmetic: float (FloatTrunkOps: training, float inference) and int8
/// (dce_int8.hpp: the same calls on quantized tensors, each known by its place in the sequence).
struct TrunkOps {
  virtual ~TrunkOps() = default;
  virtual torch::Tensor conv(torch::nn::Conv2d& c, const torch::Tensor& x) = 0;
  virtual torch::Tensor elu(const torch::Tensor& x) = 0;
  virtual torch::Tensor add(const torch::Tensor& a, const torch::Tensor& b) = 0;
  /// The trunk's output in float, for the fully connected head.
  virtual torch::Tensor to_float(const torch::Tensor& x) = 0;
};

struct FloatTrunkOps final : TrunkOps {
  torch::Tensor conv(torch::nn::Conv2d& c, const torch::Tensor& x) override { return c(x); }
  torch::Tensor elu(const torch::Tensor& x) override { return torch::elu(x); }
  torch::Tensor add(const torch::Tensor& a, const torch::Tensor& b) override { return a + b; }
  torch::Tensor to_float(const torch::Tensor& x) override { return x; }
};

struct VaeNet : torch::nn::Module {
  VaeNet(DceArchitecture arch, int latent) : latent_(latent), arch_(arch) {
    // Recorded in the weights file, so that a loader builds the right network before reading it.
    register_buffer("architecture", torch::tensor({static_cast<std::int64_t>(arch)}, torch::kLong));
    register_buffer("latent_dim", torch::tensor({static_cast<std::int64_t>(latent)}, torch::kLong));
  }
  /// x: N x 1 x 135 x 240 -> (mu, log sigma^2), each N x latent.
  std::pair<torch::Tensor, torch::Tensor> encode(torch::Tensor x) {
    FloatTrunkOps ops;
    return encode_with(ops, std::move(x));
  }
  /// The same with the trunk's operations done by `ops`.
  virtual std::pair<torch::Tensor, torch::Tensor> encode_with(TrunkOps& ops, torch::Tensor x) = 0;
  /// z: N x latent -> N x 1 x 135 x 240 in [0, 1].
  virtual torch::Tensor decode(torch::Tensor z) = 0;
  /// The submodules encode_with uses (what flying needs; the rest is the decoder, for training only).
  virtual std::vector<std::string> encoder_modules() const = 0;
  int latent_;
  DceArchitecture arch_;
};

// The CPU default: five stride-2 convolutions (16, 32, 64, 64, 64 channels, ELU) down to 64 x 5 x 8,
// one 256-unit layer, the (mu, log sigma^2) head; the decoder mirrors it.
struct CpuVae final : VaeNet {
  explicit CpuVae(int latent) : VaeNet(DceArchitecture::kCpu, latent) {
    using namespace torch::nn;
    c1 = register_module("c1", Conv2d(Conv2dOptions(1, 16, 5).stride(2).padding(2)));
    c2 = register_module("c2", Conv2d(Conv2dOptions(16, 32, 3).stride(2).padding(1)));
    c3 = register_module("c3", Conv2d(Conv2dOptions(32, 64, 3).stride(2).padding(1)));
    c4 = register_module("c4", Conv2d(Conv2dOptions(64, 64, 3).stride(2).padding(1)));
    c5 = register_module("c5", Conv2d(Conv2dOptions(64, 64, 3).stride(2).padding(1)));
    fc = register_module("fc", Linear(64 * 5 * 8, 256));
    head = register_module("head", Linear(256, 2 * latent));
    dfc = register_module("dfc", Linear(latent, 64 * 5 * 8));
    d0 = register_module("d0", ConvTranspose2d(ConvTranspose2dOptions(64, 64, 3).stride(2).padding(1)));
    d1 = register_module("d1", ConvTranspose2d(ConvTranspose2dOptions(64, 64, 3).stride(2).padding(1).output_padding({0, 1})));
    d2 = register_module("d2", ConvTranspose2d(ConvTranspose2dOptions(64, 32, 3).stride(2).padding(1).output_padding({1, 1})));
    d3 = register_module("d3", ConvTranspose2d(ConvTranspose2dOptions(32, 16, 3).stride(2).padding(1).output_padding({1, 1})));
    d4 = register_module("d4", ConvTranspose2d(ConvTranspose2dOptions(16, 1, 5).stride(2).padding(2).output_padding({0, 1})));
  }
  std::pair<torch::Tensor, torch::Tensor> encode_with(TrunkOps& o, torch::Tensor x) override {
    x = o.elu(o.conv(c1, x));
    x = o.elu(o.conv(c2, x));
    x = o.elu(o.conv(c3, x));
    x = o.elu(o.conv(c4, x));
    x = o.to_float(o.elu(o.conv(c5, x)));
    auto h = head(torch::elu(fc(x.flatten(1))));
    return {h.narrow(1, 0, latent_), h.narrow(1, latent_, latent_)};
  }
  torch::Tensor decode(torch::Tensor z) override {
    auto x = torch::relu(dfc(z)).view({-1, 64, 5, 8});
    x = torch::relu(d0(x));
    x = torch::relu(d1(x));
    x = torch::relu(d2(x));
    x = torch::relu(d3(x));
    return torch::sigmoid(d4(x));
  }
  std::vector<std::string> encoder_modules() const override { return {"c1", "c2", "c3", "c4", "c5", "fc", "head"}; }
  torch::nn::Conv2d c1{nullptr}, c2{nullptr}, c3{nullptr}, c4{nullptr}, c5{nullptr};
  torch::nn::Linear fc{nullptr}, head{nullptr}, dfc{nullptr};
  torch::nn::ConvTranspose2d d0{nullptr}, d1{nullptr}, d2{nullptr}, d3{nullptr}, d4{nullptr};
};

// The paper's network (reference doc section 6.2) on a 270 x 480 input: the 135 x 240 image is
// upsampled 2x (bilinear) in front of it and its 270 x 480 reconstruction average-pooled back.
struct PaperVae final : VaeNet {
  explicit PaperVae(int latent) : VaeNet(DceArchitecture::kPaper, latent) {
    using namespace torch::nn;
    auto conv = [&](const char* n, int i, int o, int k, int s, torch::ExpandingArray<2> p) {
      return register_module(n, Conv2d(Conv2dOptions(i, o, k).stride(s).padding(p)));
    };
    conv0 = conv("conv0", 1, 32, 5, 2, 2);
    conv0_1 = conv("conv0_1", 32, 32, 3, 2, 2);
    conv1_0 = conv("conv1_0", 32, 32, 5, 2, 1);
    conv1_1 = conv("conv1_1", 32, 64, 3, 1, 1);
    conv0_jump_2 = conv("conv0_jump_2", 32, 64, 4, 2, 1);
    conv2_0 = conv("conv2_0", 64, 64, 5, 2, 2);
    conv2_1 = conv("conv2_1", 64, 128, 3, 2, 1);
    conv1_jump_3 = conv("conv1_jump_3", 64, 128, 5, 4, {2, 1});
    conv3_0 = conv("conv3_0", 128, 128, 5, 2, 0);
    fc0 = register_module("fc0", Linear(2304, 512));
    fc1 = register_module("fc1", Linear(512, 2 * latent));
    dfc0 = register_module("dfc0", Linear(latent, 512));
    dfc1 = register_module("dfc1", Linear(512, 128 * 9 * 15));
    auto convt = [&](const char* n, int i, int o, int k, int s, int p, torch::ExpandingArray<2> op) {
      return register_module(n, ConvTranspose2d(ConvTranspose2dOptions(i, o, k).stride(s).padding(p).output_padding(op)));
    };
    t0 = convt("t0", 128, 128, 3, 1, 1, 0);
    t1 = convt("t1", 128, 64, 5, 2, 2, {0, 1});
    t2 = convt("t2", 64, 32, 6, 4, 2, 0);
    t3 = convt("t3", 32, 16, 6, 2, 0, {0, 1});
    t4 = convt("t4", 16, 1, 4, 2, 2, 0);
  }
  std::pair<torch::Tensor, torch::Tensor> encode_with(TrunkOps& o, torch::Tensor x) override {
    namespace F = torch::nn::functional;
    x = F::interpolate(x, F::InterpolateFuncOptions().size(std::vector<std::int64_t>{270, 480})
                              .mode(torch::kBilinear).align_corners(false));
    auto x0 = o.elu(o.conv(conv0_1, o.conv(conv0, x)));
    auto x1 = o.elu(o.add(o.conv(conv1_1, o.conv(conv1_0, x0)), o.conv(conv0_jump_2, x0)));
    auto x2 = o.elu(o.add(o.conv(conv2_1, o.conv(conv2_0, x1)), o.conv(conv1_jump_3, x1)));
    auto h = fc1(torch::elu(fc0(o.to_float(o.conv(conv3_0, x2)).flatten(1))));
    return {h.narrow(1, 0, latent_), h.narrow(1, latent_, latent_)};
  }
  torch::Tensor decode(torch::Tensor z) override {
    auto x = dfc1(torch::relu(dfc0(z))).view({-1, 128, 9, 15});
    x = torch::relu(t0(x));
    x = torch::relu(t1(x));
    x = torch::relu(t2(x));
    x = torch::relu(t3(x));
    return torch::avg_pool2d(torch::sigmoid(t4(x)), 2);
  }
  std::vector<std::string> encoder_modules() const override {
    return {"conv0", "conv0_1", "conv1_0", "conv1_1", "conv0_jump_2", "conv2_0", "conv2_1", "conv1_jump_3", "conv3_0", "fc0", "fc1"};
  }
  torch::nn::Conv2d conv0{nullptr}, conv0_1{nullptr}, conv1_0{nullptr}, conv1_1{nullptr}, conv0_jump_2{nullptr},
      conv2_0{nullptr}, conv2_1{nullptr}, conv1_jump_3{nullptr}, conv3_0{nullptr};
  torch::nn::Linear fc0{nullptr}, fc1{nullptr}, dfc0{nullptr}, dfc1{nullptr};
  torch::nn::ConvTranspose2d t0{nullptr}, t1{nullptr}, t2{nullptr}, t3{nullptr}, t4{nullptr};
};

inline DceArchitecture parse_dce_architecture(const std::string& name) {
  if (name == "cpu") return DceArchitecture::kCpu;
  if (name == "paper") return DceArchitecture::kPaper;
  throw std::invalid_argument("DCE architecture must be cpu or paper, not '" + name + "'");
}

inline std::shared_ptr<VaeNet> make_vae(DceArchitecture arch, int latent) {
  if (arch == DceArchitecture::kPaper) return std::make_shared<PaperVae>(latent);
  return std::make_shared<CpuVae>(latent);
}

enum class VaeParts { kWhole, kEncoder };

/// Writes the whole VAE, or its encoder alone (a file for flying: the paper's decoder holds 4/5 of
/// its weights), whole or not at all.
inline void save_vae(VaeNet& vae, const std::filesystem::path& file, VaeParts parts = VaeParts::kWhole) {
  torch::serialize::OutputArchive ar;
  if (parts == VaeParts::kWhole) {
    vae.save(ar);
  } else {
    for (const auto& b : vae.named_buffers(/*recurse=*/false)) ar.write(b.key(), b.value(), /*is_buffer=*/true);
    ar.write("encoder_only", torch::tensor({std::int64_t{1}}, torch::kLong), /*is_buffer=*/true);
    auto children = vae.named_children();
    for (const auto& name : vae.encoder_modules()) {
      torch::serialize::OutputArchive child;
      children[name]->save(child);
      ar.write(name, child);
    }
  }
  save_atomically(ar, file);
}

/// Builds the network a weights file records and loads it (an encoder-only file leaves the decoder
/// at its initial weights); c10::Error on a file that is not one.
inline std::shared_ptr<VaeNet> load_vae(const std::filesystem::path& file) {
  verify_archive(file, "DCE weights file");
  torch::serialize::InputArchive ar;
  ar.load_from(file.string());
  torch::Tensor arch, latent;
  ar.read("architecture", arch, /*is_buffer=*/true);
  ar.read("latent_dim", latent, /*is_buffer=*/true);
  const auto a = arch.item<std::int64_t>();
  const auto l = latent.item<std::int64_t>();
  if ((a != 0 && a != 1) || l < 1 || l > 4096)
    throw std::invalid_argument("unknown architecture id " + std::to_string(a) + " or latent size " + std::to_string(l));
  auto vae = make_vae(static_cast<DceArchitecture>(a), static_cast<int>(l));
  torch::Tensor encoder_only;
  if (ar.try_read("encoder_only", encoder_only, /*is_buffer=*/true)) {
    auto children = vae->named_children();
    for (const auto& name : vae->encoder_modules()) {
      torch::serialize::InputArchive child;
      ar.read(name, child);
      children[name]->load(child);
    }
  } else {
    vae->load(ar);
  }
  return vae;
}

}  // namespace apnav::learning
