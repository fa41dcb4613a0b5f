// A training run's directory: its layout, the settings it was started with, and the checks that keep
// a resumed run the same run. Rank 0 alone writes it; the other ranks wait for it (and must see it).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "apnav/communicator.hpp"

namespace apnav::learning {

class RunDirectory {
 public:
  RunDirectory(std::filesystem::path root, Communicator& comm) : root_(std::move(root)), comm_(comm) {}

  /// A file of settings as saved (scenario.yaml, train.yaml) read back and resolved by this build:
  /// keys added to apnav since the run started then appear with their defaults. Throws when the
  /// saved text no longer parses.
  using Reresolve = std::function<std::string(const std::string& file_name, const std::string& saved_yaml)>;

  /// A new run: refuses a directory that holds one; writes the resolved scenario and training
  /// settings. A resume: requires a checkpoint and the same settings (the first differing line is
  /// named). Settings that differ only by keys this build added, at their defaults (what the run
  /// ran with before they existed), are the same settings: `reresolve`, when given, decides that
  /// and the resume goes on with a note naming them. Collective: every rank calls it.
  void open(bool resume, const std::string& scenario_yaml, const std::string& train_yaml,
            const Reresolve& reresolve = {});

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
