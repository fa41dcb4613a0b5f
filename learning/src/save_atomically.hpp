// Writing LibTorch archives (private to apnav_learning): one way for every file the library writes
// (policies, checkpoints, DCE weights).
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <sstream>

#include "apnav/files.hpp"

namespace apnav::learning {

/// Writes `ar` whole or not at all. The archive is serialised in memory first: LibTorch's file writer
/// finishes the zip in its destructor, and a full disk there would throw out of a destructor.
inline void save_atomically(torch::serialize::OutputArchive& ar, const std::filesystem::path& file) {
  std::ostringstream bytes;
  ar.save_to(bytes);
  write_file_atomically(file, bytes.str());
}

}  // namespace apnav::learning
