// Where apnav finds its shipped data (configs/, robots/, worlds/, models/, the DDS configuration):
// the directories in APNAV_DATA_PATH (colon-separated), then the share/apnav directory beside the
// library (<prefix>/share/apnav next to <prefix>/lib/libapnav_core.so; the build tree has the same
// layout, linked to the checkout at configure time). Nothing is compiled in: a moved install finds
// its data where it now is.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace apnav {

/// The data roots, searched in order.
std::vector<std::filesystem::path> data_search_path();

/// The first root/relative that exists, or nothing. `relative` is a path such as "configs/base.yaml".
std::optional<std::filesystem::path> find_data_file(const std::filesystem::path& relative);

/// The roots as one line for error messages ("/a, /b").
std::string data_search_path_text();

}  // namespace apnav
