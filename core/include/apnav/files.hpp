// Reading and writing whole files, checked. The limits on what apnav reads make a hostile or mistaken
// input end in a message that names the file and the limit, in bounded memory and time, instead of
// exhausting the machine or its stack (docs/LIMITS.md lists them with the memory a run needs). Every
// write is checked and atomic, so a full disk names the file and leaves the previous one whole.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace apnav::limits {

/// A scenario or training-settings file (YAML). The shipped ones are under 8 KiB.
inline constexpr std::uintmax_t kScenarioFileBytes = 4u << 20;
/// Nodes one YAML document may expand to, aliases counted at every use (the shipped base: ~300).
inline constexpr std::size_t kYamlNodes = 200'000;
/// Files in one scenario's `extends` chain, nested (depth) and in all (a file extended twice counts twice).
inline constexpr int kExtendsDepth = 32;
inline constexpr int kExtendsFiles = 256;
/// A robot description (URDF). The authors' robot is 4 KiB.
inline constexpr std::uintmax_t kRobotFileBytes = 16u << 20;
/// Element nesting of a robot description (a URDF needs 5: robot, link, collision, geometry, box).
inline constexpr int kXmlDepth = 64;
/// Links of one robot.
inline constexpr int kRobotLinks = 10'000;
/// One mesh import (assimp, in a child process): its time and address space. A 36 MB OBJ of 800,000
/// triangles takes 1.6 s on the project's machine (docs/LIMITS.md).
inline constexpr double kMeshImportSeconds = 8.0;
inline constexpr std::uint64_t kMeshImportBytes = 3ull << 30;

}  // namespace apnav::limits

namespace apnav {

/// Reads the whole of `path`, a regular file of at most `max_bytes`, into `text`. Returns the reason
/// it cannot (not found, not a regular file such as a device or a pipe, too large, unreadable), as a
/// message starting with the path and naming `what` ("scenario file") and the limit; empty on success.
std::string read_whole_file(const std::filesystem::path& path, std::uintmax_t max_bytes, std::string_view what,
                            std::string& text);

/// The same, throwing `E` with the message.
template <class E>
std::string read_whole_file_or_throw(const std::filesystem::path& path, std::uintmax_t max_bytes,
                                     std::string_view what) {
  std::string text;
  if (std::string why = read_whole_file(path, max_bytes, what, text); !why.empty()) throw E(why);
  return text;
}

/// Where XML `text` nests elements deeper than `max_depth`, a message with the line; empty otherwise.
/// Runs before any XML parser sees the text: the parsers apnav links recurse once per level.
std::string xml_nesting_problem(std::string_view text, int max_depth);

/// Writes `bytes` to a temporary file beside `file`, flushes it to disk, then renames it over `file`:
/// `file` is either its old self or the whole new text. Throws apnav::Error naming `file` and the
/// reason (a full disk, a read-only directory); the temporary file is removed.
void write_file_atomically(const std::filesystem::path& file, std::string_view bytes);

/// Creates `dir` and its parents where missing. Throws apnav::Error naming the directory and the
/// reason (a read-only file system, a file in the way).
void make_directories(const std::filesystem::path& dir);

}  // namespace apnav
