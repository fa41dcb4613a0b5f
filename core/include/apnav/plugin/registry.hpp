// Finds plugin libraries on the search path, checks their descriptors and creates plugins by name.
#pragma once

#include <deque>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "apnav/config/archive.hpp"
#include "apnav/error.hpp"
#include "apnav/plugin/abi.h"
#include "apnav/plugin/plugin.hpp"

namespace apnav {

/// What the registry knows of one loaded plugin.
struct PluginInfo {
  std::string name;
  std::string kind;
  std::string description;
  std::filesystem::path library;
  std::vector<config::FieldInfo> schema;
  const ApnavPluginDescriptor* descriptor = nullptr;
};

/// A library found on the search path but refused, and why.
struct RejectedLibrary {
  std::filesystem::path library;
  std::string reason;
};

/// Destroys a plugin through its own library's `destroy`.
struct PluginDeleter {
  void (*destroy)(ApnavPluginInstance*) = nullptr;
  void operator()(Plugin* p) const;
};
template <class T>
using PluginPtr = std::unique_ptr<T, PluginDeleter>;

class PluginRegistry {
 public:
  /// APNAV_PLUGIN_PATH (colon-separated directories or library files), then the plugin directory
  /// next to libapnav_core (<libdir>/apnav/plugins, the same in the build and install trees).
  static std::vector<std::filesystem::path> default_search_path();
  /// The plugin directory that ships with this apnav.
  static std::filesystem::path builtin_plugin_dir();

  /// An empty registry; call scan() or load_library().
  PluginRegistry() = default;
  /// Scans `search_path`: every `*.so` in each directory (sorted by name), or the file itself.
  /// Libraries that fail to load are recorded in rejected(), never thrown: one broken file on the
  /// path must not stop unrelated plugins from working.
  explicit PluginRegistry(const std::vector<std::filesystem::path>& search_path);
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  void scan(const std::vector<std::filesystem::path>& search_path);

  /// Loads one library. Throws PluginError naming the library, what was expected and what was
  /// found: not a shared library, no entry point, API version or descriptor size mismatch,
  /// toolchain mismatch, unknown kind, malformed name, duplicate name.
  const PluginInfo& load_library(const std::filesystem::path& library);

  [[nodiscard]] const PluginInfo* find(std::string_view name) const;
  /// Like find(), but throws a PluginError listing the search path, the plugins found and the
  /// rejected libraries when `name` is unknown.
  [[nodiscard]] const PluginInfo& get(std::string_view name) const;

  [[nodiscard]] const std::deque<PluginInfo>& plugins() const { return plugins_; }
  [[nodiscard]] const std::vector<RejectedLibrary>& rejected() const { return rejected_; }
  [[nodiscard]] const std::vector<std::filesystem::path>& search_path() const { return search_path_; }

  /// Creates plugin `name` from `config` (strict). `key_path` names the scenario slot in messages.
  PluginPtr<Plugin> create(std::string_view name, const config::Node& config,
                           const std::string& key_path) const;

  /// Creates a plugin and checks it is of the kind of Interface (Interface::kKind).
  template <class Interface>
  PluginPtr<Interface> create_as(std::string_view name, const config::Node& config,
                                 const std::string& key_path) const {
    check_kind(get(name), Interface::kKind, key_path);
    PluginPtr<Plugin> p = create(name, config, key_path);
    auto* typed = dynamic_cast<Interface*>(p.get());
    if (typed == nullptr) throw_not_implementing(get(name), Interface::kKind, key_path);
    PluginDeleter d = p.get_deleter();
    p.release();
    return PluginPtr<Interface>(typed, d);
  }

  static void check_kind(const PluginInfo& info, std::string_view expected, const std::string& key_path);

 private:
  [[noreturn]] static void throw_not_implementing(const PluginInfo& info, std::string_view kind,
                                                  const std::string& key_path);
  std::deque<PluginInfo> plugins_;  // a deque: load_library hands out references that later loads keep valid
  std::vector<RejectedLibrary> rejected_;
  std::vector<std::filesystem::path> search_path_;
};

}  // namespace apnav
