// Policy and checkpoint files as `apnav run`, `eval` and `train --init/--resume` open them: the zip's
// CRCs, the format record, the network's shape, its weights. Ends in a network or apnav::Error.
#pragma once

#include <string_view>

#include "fuzz_support.hpp"
#include "../learning/src/policy_file.hpp"

namespace apnav::fuzz {

inline void policy_input(std::string_view in) {
  const auto file = write_scratch("policy.pt", in);
  try {
    bool checkpoint = false;
    auto ar = apnav::learning::open_policy_archive(file, &checkpoint);
    auto net = apnav::learning::load_network(ar, file);
    (void)net;
  } catch (const apnav::Error&) {
  }
}

}  // namespace apnav::fuzz
