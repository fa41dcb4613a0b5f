// Integrity of the zip archives LibTorch writes (policies, checkpoints, DCE weights). LibTorch reads
// them without checking the CRC-32 every zip entry carries, so a file damaged on disk or in transfer
// would load and fly differently; apnav checks every entry before it uses a file.
#pragma once

#include <filesystem>
#include <string_view>

namespace apnav::learning {

/// Reads every entry of the zip archive `file` and checks it against its stored CRC-32. Throws
/// apnav::Error naming the file, `what` it is ("policy file") and the damaged entry.
void verify_archive(const std::filesystem::path& file, std::string_view what);

}  // namespace apnav::learning
