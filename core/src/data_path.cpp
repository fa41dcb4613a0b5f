#include "apnav/data_path.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <string>
#include <string_view>

// Set by core/CMakeLists.txt from the install layout; the usual layout for builds that do not (fuzz/).
#ifndef APNAV_DATA_FROM_LIB
#define APNAV_DATA_FROM_LIB "../share/apnav"
#endif

namespace apnav {
namespace fs = std::filesystem;

std::vector<fs::path> data_search_path() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("APNAV_DATA_PATH")) {
    std::string_view s(env);
    for (;;) {
      const auto colon = s.find(':');
      if (const auto part = s.substr(0, colon); !part.empty()) out.emplace_back(std::string(part));
      if (colon == std::string_view::npos) break;
      s.remove_prefix(colon + 1);
    }
  }
  // The library's own location, as the built-in plugin directory is found; APNAV_DATA_FROM_LIB is the
  // install layout's relative path from the library directory to the data ("../share/apnav").
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&data_search_path), &info) != 0 && info.dli_fname != nullptr) {
    std::error_code ec;
    const fs::path lib = fs::canonical(info.dli_fname, ec);
    if (!ec) out.push_back((lib.parent_path() / APNAV_DATA_FROM_LIB).lexically_normal());
  }
  return out;
}

std::optional<fs::path> find_data_file(const fs::path& relative) {
  for (const auto& root : data_search_path()) {
    std::error_code ec;
    if (fs::exists(root / relative, ec)) return root / relative;
  }
  return std::nullopt;
}

std::string data_search_path_text() {
  std::string out;
  for (const auto& root : data_search_path()) out += (out.empty() ? "" : ", ") + root.string();
  return out.empty() ? "(none)" : out;
}

}  // namespace apnav
