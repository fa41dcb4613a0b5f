#include "cli.hpp"

namespace apnav::cli {

std::unique_ptr<PluginRegistry> make_registry(const GlobalOptions& g) {
  std::vector<std::filesystem::path> path(g.plugin_path.begin(), g.plugin_path.end());
  for (auto& p : PluginRegistry::default_search_path()) path.push_back(p);
  return std::make_unique<PluginRegistry>(path);
}

}  // namespace apnav::cli
