// The collision-encoding VAE (private to apnav_learning).
#pragma once

#include <torch/torch.h>

namespace apnav::learning {

// The CPU default of the encoder: the camera's native 135 x 240 input and fewer channels than the
// paper's 270 x 480 network (docs/DCE.md); the decoder mirrors it.
struct VaeImpl : torch::nn::Module {
  explicit VaeImpl(int latent)
      : c1(torch::nn::Conv2dOptions(1, 16, 5).stride(2).padding(2)),
        c2(torch::nn::Conv2dOptions(16, 32, 3).stride(2).padding(1)),
        c3(torch::nn::Conv2dOptions(32, 64, 3).stride(2).padding(1)),
        c4(torch::nn::Conv2dOptions(64, 64, 3).stride(2).padding(1)),
        fc(64 * 9 * 15, 256),
        head(256, 2 * latent),
        dfc(latent, 64 * 9 * 15),
        d1(torch::nn::ConvTranspose2dOptions(64, 64, 3).stride(2).padding(1).output_padding({0, 1})),
        d2(torch::nn::ConvTranspose2dOptions(64, 32, 3).stride(2).padding(1).output_padding({1, 1})),
        d3(torch::nn::ConvTranspose2dOptions(32, 16, 3).stride(2).padding(1).output_padding({1, 1})),
        d4(torch::nn::ConvTranspose2dOptions(16, 1, 5).stride(2).padding(2).output_padding({0, 1})),
        latent_(latent) {
    register_module("c1", c1);
    register_module("c2", c2);
    register_module("c3", c3);
    register_module("c4", c4);
    register_module("fc", fc);
    register_module("head", head);
    register_module("dfc", dfc);
    register_module("d1", d1);
    register_module("d2", d2);
    register_module("d3", d3);
    register_module("d4", d4);
  }
  std::pair<torch::Tensor, torch::Tensor> encode(torch::Tensor x) {
    x = torch::elu(c1(x));
    x = torch::elu(c2(x));
    x = torch::elu(c3(x));
    x = torch::elu(c4(x));
    x = torch::elu(fc(x.flatten(1)));
    auto h = head(x);
    return {h.narrow(1, 0, latent_), h.narrow(1, latent_, latent_)};
  }
  torch::Tensor decode(torch::Tensor z) {
    auto x = torch::relu(dfc(z)).view({-1, 64, 9, 15});
    x = torch::relu(d1(x));
    x = torch::relu(d2(x));
    x = torch::relu(d3(x));
    return torch::sigmoid(d4(x));
  }
  torch::nn::Conv2d c1, c2, c3, c4;
  torch::nn::Linear fc, head, dfc;
  torch::nn::ConvTranspose2d d1, d2, d3, d4;
  int latent_;
};
TORCH_MODULE(Vae);

}  // namespace apnav::learning
