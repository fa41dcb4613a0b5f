// What a run may allocate, checked before it allocates: a setting that needs more memory than the
// machine has (a mesh world hundreds of metres wide mapped at 0.1 m, 65,536 envs) is refused with
// the amount and what to change, instead of ending in std::bad_alloc or the kernel's OOM killer.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <string_view>

namespace apnav {

/// Bytes this process can still allocate: the smaller of the memory the kernel reports available
/// (MemAvailable) and what the address-space limit (ulimit -v) leaves.
std::uint64_t allocatable_bytes();

/// Resident memory of this process in bytes.
std::uint64_t resident_bytes();

/// Throws apnav::Error when `bytes` exceed allocatable_bytes(): "`what` needs 3.2 GiB; this process
/// can allocate 1.1 GiB more (`hint`)".
void require_memory(std::uint64_t bytes, std::string_view what, std::string_view hint);

/// "3.2 GiB", "18 MiB".
std::string memory_text(std::uint64_t bytes);

/// The cells of a regular grid `dims` (computed in 64 bits); throws apnav::Error naming `what` when
/// the grid has more than 2^31 cells (apnav indexes grids in 32 bits) or needs more memory, at
/// `bytes_per_cell`, than the process can allocate.
std::uint64_t checked_grid_cells(const Eigen::Vector3i& dims, double bytes_per_cell, std::string_view what,
                                 std::string_view hint);

/// `cells` (a grid's cells along each axis, rounded by the caller, in double so nothing overflows)
/// as integers of at least 1; throws apnav::Error naming `what` when an axis exceeds 2^31 cells.
Eigen::Vector3i grid_dims(const Eigen::Vector3d& cells, std::string_view what);

}  // namespace apnav
