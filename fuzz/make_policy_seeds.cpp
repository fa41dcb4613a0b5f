// Writes the policy harness's seeds: a policy and a checkpoint-format file of a tiny network (a few
// KiB, so that mutations reach every part), to the directory given.
#include <filesystem>
#include <iostream>

#include "policy_file.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_policy_seeds DIR\n";
    return 2;
  }
  namespace L = apnav::learning;
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  L::ActorCriticShape s;
  s.state_dim = 5;
  s.grid_side = 21;
  s.grid_channels = {2};
  s.blocks = 1;
  s.mlp = {4};
  s.gru = 4;
  torch::manual_seed(0);
  L::ActorCriticNet net(s);
  for (bool checkpoint : {false, true}) {
    torch::serialize::OutputArchive ar;
    L::write_format(ar, checkpoint);
    L::write_network(ar, net);
    L::save_atomically(ar, dir / (checkpoint ? "tiny_checkpoint.pt" : "tiny_policy.pt"));
  }
  return 0;
}
