// Mesh files through assimp as a mesh world reads them: the first byte picks the format (by file
// extension, as apnav passes it), the rest is the file.
#pragma once

#include <string>
#include <string_view>

#include "apnav/error.hpp"
#include "apnav/world.hpp"
#include "fuzz_support.hpp"

namespace apnav::fuzz {

/// A hang costs the fuzzer this much per input (apnav's own limit is 8 s).
inline constexpr double kImportSeconds = 1.0;

inline void mesh_input(std::string_view in) {
  if (in.empty()) return;
  static const char* ext[] = {".obj", ".stl", ".ply", ".glb", ".gltf", ".dae", ".off"};
  const auto file = write_scratch(std::string("mesh") + ext[static_cast<unsigned char>(in[0]) % 7], in.substr(1));
  try {
    (void)apnav::load_mesh(file, 1.0, "auto", kImportSeconds);
  } catch (const apnav::Error&) {
  }
}

}  // namespace apnav::fuzz
