// Files of the actor-critic (private to apnav_learning): a policy file holds the network under
// "net"; a training checkpoint adds "optimizer" and "trainer". Both start with a format record, so
// a loader can tell an apnav file from any other archive before it reads tensors.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "actor_critic_net.hpp"
#include "archive_check.hpp"
#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/isolated.hpp"
#include "save_atomically.hpp"

namespace apnav::learning {

inline constexpr std::int64_t kPolicyFileMagic = 0x61706e6176706f6c;  // "apnavpol"
inline constexpr std::int64_t kPolicyFileVersion = 1;

inline void write_format(torch::serialize::OutputArchive& ar, bool checkpoint) {
  ar.write("apnav_format", torch::tensor(std::vector<std::int64_t>{kPolicyFileMagic, kPolicyFileVersion, checkpoint ? 1 : 0}, torch::kLong), true);
}

/// Opens an apnav policy or checkpoint file; `checkpoint` says which it is. Throws apnav::Error.
inline torch::serialize::InputArchive open_policy_archive(const std::filesystem::path& file, bool* checkpoint = nullptr) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw Error(file.string() + ": policy file not found");
  verify_archive(file, "policy or checkpoint file");
  // LibTorch's unpickler aborts the process on some damaged archives whose CRCs hold (an exception
  // through a noexcept frame; found by fuzzing): it reads the file in a child process first.
  const IsolatedLimits limits{60.0, 8ull << 30};
  const IsolatedResult probe = run_isolated(
      [&] {
        torch::serialize::InputArchive probe_ar;
        try {
          probe_ar.load_from(file.string());
        } catch (const c10::Error& e) {
          throw Error(std::string(e.what_without_backtrace()).substr(0, 160));
        }
        return std::string();
      },
      limits);
  if (probe.status == IsolatedResult::Status::kError)
    throw Error(file.string() + ": not a policy or checkpoint written by apnav train (unreadable archive: " +
                probe.payload + ")");
  if (probe.status != IsolatedResult::Status::kOk)
    throw Error(file.string() + ": not a policy or checkpoint written by apnav train: LibTorch's reader " +
                probe.describe(limits) + " on it");
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(file.string());
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": not a policy or checkpoint written by apnav train (unreadable archive: " +
                std::string(e.what_without_backtrace()).substr(0, 160) + ")");
  }
  torch::Tensor fmt;
  if (!ar.try_read("apnav_format", fmt, true) || fmt.numel() != 3 || fmt.scalar_type() != torch::kLong ||
      fmt[0].item<std::int64_t>() != kPolicyFileMagic)
    throw Error(file.string() + ": not a policy or checkpoint written by apnav train (no apnav format record)");
  if (fmt[1].item<std::int64_t>() != kPolicyFileVersion)
    throw Error(file.string() + ": format version " + std::to_string(fmt[1].item<std::int64_t>()) + ", this apnav reads " +
                std::to_string(kPolicyFileVersion));
  if (checkpoint) *checkpoint = fmt[2].item<std::int64_t>() != 0;
  return ar;
}

/// Builds the network a file records and loads its weights and statistics. Throws apnav::Error.
inline ActorCriticNet load_network(torch::serialize::InputArchive& ar, const std::filesystem::path& file) {
  try {
    torch::serialize::InputArchive net_ar;
    ar.read("net", net_ar);
    ActorCriticNet net(read_shape(net_ar));
    net->load(net_ar);
    return net;
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": corrupt or mismatched network (" + std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  } catch (const std::runtime_error& e) {
    throw Error(file.string() + ": corrupt or mismatched network (" + e.what() + ")");
  }
}

inline void write_network(torch::serialize::OutputArchive& ar, ActorCriticNet& net) {
  torch::serialize::OutputArchive net_ar;
  net->save(net_ar);
  ar.write("net", net_ar);
}

}  // namespace apnav::learning
