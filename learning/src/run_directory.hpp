// A training run's directory: its layout, the settings it was started with, and the checks that keep
// a resumed run the same run. Rank 0 alone writes it; the other ranks wait for it (and must see it).
#pragma once

#include <filesystem>
#include <string>

#include "apnav/communicator.hpp"

namespace apnav::learning {

class RunDirectory {
 public:
  RunDirectory(std::filesystem::path root, Communicator& comm) : root_(std::move(root)), comm_(comm) {}

  /// A new run: refuses a directory that holds one; writes the resolved scenario and training
  /// settings. A resume: requires a checkpoint and the same settings (the first differing line is
  /// named). Collective: every rank calls it.
  void open(bool resume, const std::string& scenario_yaml, const std::string& train_yaml);

  [[nodiscard]] const std::filesystem::path& root() const { return root_; }
  [[nodiscard]] std::filesystem::path latest_checkpoint() const { return root_ / "checkpoint_latest.pt"; }
  [[nodiscard]] std::filesystem::path best_checkpoint() const { return root_ / "checkpoint_best.pt"; }
  [[nodiscard]] std::filesystem::path policy() const { return root_ / "policy.pt"; }
  [[nodiscard]] std::filesystem::path best_policy() const { return root_ / "policy_best.pt"; }
  [[nodiscard]] std::filesystem::path metrics() const { return root_ / "metrics.csv"; }

 private:
  std::filesystem::path root_;
  Communicator& comm_;
};

}  // namespace apnav::learning
