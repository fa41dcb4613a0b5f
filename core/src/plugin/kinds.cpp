#include <algorithm>
#include <mutex>

#include "apnav/plugin/plugin.hpp"
#include "apnav/stages.hpp"

namespace apnav {

Plugin::~Plugin() = default;

namespace {
std::vector<PluginKind>& kinds_table() {
  // The kinds the scenario's stages hold (apnav/stages.hpp), then any an application registers.
  static std::vector<PluginKind> kinds = [] {
    std::vector<PluginKind> k;
    for (const Stage& s : stages()) k.push_back({s.kind, s.kind_doc});
    return k;
  }();
  return kinds;
}
std::mutex& kinds_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

// A copy taken under the lock: register_plugin_kind may grow the table on another thread.
std::vector<PluginKind> plugin_kinds() {
  std::lock_guard lock(kinds_mutex());
  return kinds_table();
}

void register_plugin_kind(std::string name, std::string description) {
  std::lock_guard lock(kinds_mutex());
  auto& k = kinds_table();
  if (std::none_of(k.begin(), k.end(), [&](const PluginKind& x) { return x.name == name; }))
    k.push_back({std::move(name), std::move(description)});
}

bool is_plugin_kind(std::string_view name) {
  std::lock_guard lock(kinds_mutex());
  const auto& k = kinds_table();
  return std::any_of(k.begin(), k.end(), [&](const PluginKind& x) { return x.name == name; });
}

}  // namespace apnav
