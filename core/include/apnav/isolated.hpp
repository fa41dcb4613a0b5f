// Third-party parsers that hostile input can crash or hang (assimp's importers, LibTorch's
// unpickler: found by fuzzing, docs/LIMITS.md) run in a child process with a time and memory limit,
// so that a bad file ends in a message and the caller goes on.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace apnav {

struct IsolatedLimits {
  double seconds = 30.0;                        ///< wall-clock limit of the child
  std::uint64_t memory_bytes = 4ull << 30;      ///< its address-space limit (not under AddressSanitizer)
};

struct IsolatedResult {
  enum class Status { kOk, kError, kCrashed, kTimedOut };
  Status status = Status::kOk;
  std::string payload;  ///< kOk: what `work` returned; kError: the message of what it threw
  int signal = 0;       ///< kCrashed: the signal that ended the child (0: it exited with a failure)
  /// "was killed by signal 6 (Aborted)", "ran past its 30 s limit", for messages.
  [[nodiscard]] std::string describe(const IsolatedLimits& limits) const;
};

/// Runs `work` in a forked child and returns what it returned (bytes, sent back through a pipe) or
/// how it failed: an exception (its message), a crash, or the time limit. The child only runs `work`
/// and exits: call this where no other thread of the process holds a lock `work` needs.
IsolatedResult run_isolated(const std::function<std::string()>& work, const IsolatedLimits& limits = {});

}  // namespace apnav
