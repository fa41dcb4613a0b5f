// apnav policy: work on trained policy files (docs/LEARNING.md).
#include <fmt/format.h>

#include <iostream>

#include "apnav/error.hpp"
#include "cli.hpp"
#ifdef APNAV_WITH_TORCH
#include "apnav/learning/actor_critic.hpp"
#endif

namespace apnav::cli {

void add_policy_command(CLI::App& app, const GlobalOptions& g) {
  (void)g;
  auto* cmd = app.add_subcommand("policy", "work on trained policy files");
  cmd->require_subcommand(1);
  auto* avg = cmd->add_subcommand(
      "average", "write a policy whose weights and statistics are the means of several files' (e.g. a run's snapshots)");
  struct Opts {
    std::vector<std::string> files;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  avg->add_option("files", o->files, "policy files or checkpoints of one network shape")->required();
  avg->add_option("--out", o->out, "the averaged policy file")->required();
#ifdef APNAV_WITH_TORCH
  avg->callback([o] {
    std::vector<std::filesystem::path> files(o->files.begin(), o->files.end());
    learning::average_policies(files, o->out);
    std::cout << fmt::format("{}: the mean of {} policies\n", o->out, files.size());
  });
#else
  // Holds the options CLI11 writes into, as the LibTorch callback does (ASan: a use after free).
  avg->callback([o] { throw Error("this apnav was built without LibTorch (install libtorch-dev and rebuild)"); });
#endif
}

}  // namespace apnav::cli
