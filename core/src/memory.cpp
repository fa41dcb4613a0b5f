#include "apnav/memory.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "apnav/error.hpp"

namespace apnav {
namespace {

// A field of /proc/<file> in kB ("MemAvailable:", "VmSize:"), in bytes; 0 if absent.
std::uint64_t proc_kb(const char* file, std::string_view field) {
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with(field)) return std::stoull(line.substr(field.size())) * 1024;
  return 0;
}

}  // namespace

std::uint64_t allocatable_bytes() {
  std::uint64_t can = proc_kb("/proc/meminfo", "MemAvailable:");
  if (can == 0) can = std::numeric_limits<std::uint64_t>::max();
  rlimit lim{};
  if (::getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    const std::uint64_t used = proc_kb("/proc/self/status", "VmSize:");
    can = std::min<std::uint64_t>(can, lim.rlim_cur > used ? lim.rlim_cur - used : 0);
  }
  return can;
}

std::uint64_t resident_bytes() { return proc_kb("/proc/self/status", "VmRSS:"); }

std::string memory_text(std::uint64_t bytes) {
  const double b = static_cast<double>(bytes);
  if (b >= 1024.0 * 1024 * 1024) return fmt::format("{:.1f} GiB", b / (1024.0 * 1024 * 1024));
  if (b >= 1024.0 * 1024) return fmt::format("{:.0f} MiB", b / (1024.0 * 1024));
  return fmt::format("{:.0f} KiB", b / 1024.0);
}

void require_memory(std::uint64_t bytes, std::string_view what, std::string_view hint) {
  const std::uint64_t can = allocatable_bytes();
  if (bytes <= can) return;
  throw Error(fmt::format("{} needs {}; this process can allocate {} more ({})", what, memory_text(bytes),
                          memory_text(can), hint));
}

Eigen::Vector3i grid_dims(const Eigen::Vector3d& cells, std::string_view what) {
  Eigen::Vector3i dims;
  for (int k = 0; k < 3; ++k) {
    const double c = cells[k];
    if (!std::isfinite(c) || c > static_cast<double>(std::numeric_limits<std::int32_t>::max()))
      throw Error(fmt::format("{}: {:.3g} cells along axis {}; apnav's grids have at most 2^31 per axis", what, c, k));
    dims[k] = std::max(1, static_cast<int>(c));
  }
  return dims;
}

std::uint64_t checked_grid_cells(const Eigen::Vector3i& dims, double bytes_per_cell, std::string_view what,
                                 std::string_view hint) {
  const std::uint64_t n = static_cast<std::uint64_t>(dims.x()) * static_cast<std::uint64_t>(dims.y()) *
                          static_cast<std::uint64_t>(dims.z());
  if (n > (std::uint64_t{1} << 31))
    throw Error(fmt::format("{}: {} x {} x {} = {:.3g} cells; apnav indexes grids of at most 2^31 cells ({})", what,
                            dims.x(), dims.y(), dims.z(), static_cast<double>(n), hint));
  require_memory(static_cast<std::uint64_t>(std::ceil(static_cast<double>(n) * bytes_per_cell)), what, hint);
  return n;
}

}  // namespace apnav
