// The C++ side of a plugin: the Plugin base class, the known kinds and APNAV_PLUGIN(), which turns
// a class into a loadable library by defining the C entry point of abi.h.
//
//   class ProgressReward final : public apnav::RewardTerm {   // kind comes from the base: "reward"
//    public:
//     using Config = ProgressConfig;                           // a Describable struct
//     explicit ProgressReward(const Config& config);
//     ...
//   };
//   APNAV_PLUGIN(ProgressReward, "apnav.reward.progress", "progress toward the goal (paper eq. r_t)")
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "apnav/config/archive.hpp"
#include "apnav/config/node.hpp"
#include "apnav/error.hpp"
#include "apnav/plugin/abi.h"

#define APNAV_STR_DETAIL(x) #x
#define APNAV_STR(x) APNAV_STR_DETAIL(x)
#if defined(_GLIBCXX_RELEASE)
#define APNAV_CXX_ABI_TAG \
  "libstdc++-" APNAV_STR(_GLIBCXX_RELEASE) "-cxx11abi" APNAV_STR(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define APNAV_CXX_ABI_TAG "libc++-" APNAV_STR(_LIBCPP_ABI_VERSION)
#else
#define APNAV_CXX_ABI_TAG "unknown"
#endif

namespace apnav {

/// Base of every plugin. A plugin object holds its configuration only; per-environment state lives
/// in buffers the host owns and passes in, so envs can be reset, copied and stepped in parallel.
class Plugin {
 public:
  Plugin() = default;
  Plugin(const Plugin&) = delete;
  Plugin& operator=(const Plugin&) = delete;
  virtual ~Plugin();

  /// The dotted name the plugin was created under.
  [[nodiscard]] const std::string& plugin_name() const { return plugin_name_; }
  /// Every config value the plugin uses, defaults included (what `config show` prints).
  [[nodiscard]] const config::Node& resolved_config() const { return resolved_config_; }

  /// Called by the generated factory; not for plugin code.
  void set_identity(std::string name, config::Node resolved) {
    plugin_name_ = std::move(name);
    resolved_config_ = std::move(resolved);
  }

 private:
  std::string plugin_name_;
  config::Node resolved_config_;
};

/// A config with no keys, for plugins that take none.
struct NoConfig {
  template <class A>
  void describe(A& /*a*/) {}
};

/// A plugin kind: the stage of the pipeline a plugin fills.
struct PluginKind {
  std::string name;
  std::string description;
};

/// The kinds the host accepts: world, dynamics, controller, actuator, sensor, mapping, reward,
/// action_filter, encoder, policy, plus any added with register_plugin_kind().
std::vector<PluginKind> plugin_kinds();
/// Adds a kind (an application embedding apnav may define its own stages). Idempotent.
void register_plugin_kind(std::string name, std::string description);
[[nodiscard]] bool is_plugin_kind(std::string_view name);

/// Runs `load` (a constructor's work on one config key: a file it reads, say) and, if it throws,
/// rethrows its message as "KEY: message": the scenario then reports the error at the file and line
/// that wrote that key (Scenario::from_tree).
template <class Load>
decltype(auto) loading_key(const char* key, Load&& load) {
  try {
    return load();
  } catch (const Error& e) {
    throw Error(std::string(key) + ": " + e.what());
  }
}

namespace detail {
template <class T>
const char* schema_json() {
  static const std::string json = config::schema_to_json(config::SchemaWriter::of(typename T::Config{}));
  return json.c_str();
}
template <class T>
ApnavPluginInstance* create(const char* name, const ApnavPluginConfig* cfg, const char* key_path) {
  const auto& node = *reinterpret_cast<const config::Node*>(cfg);
  auto config = config::parse<typename T::Config>(node, key_path != nullptr ? key_path : "");
  T* plugin = new T(config);
  plugin->set_identity(name, config::to_node(config));
  return reinterpret_cast<ApnavPluginInstance*>(static_cast<Plugin*>(plugin));
}
inline void destroy(ApnavPluginInstance* p) { delete reinterpret_cast<Plugin*>(p); }
}  // namespace detail

}  // namespace apnav

/// Declares the single plugin of this library. Use once, at namespace scope, in one source file.
#define APNAV_PLUGIN(Class, Name, Description)                                                    \
  extern "C" APNAV_PLUGIN_EXPORT const ApnavPluginDescriptor* apnav_plugin_descriptor(void) {     \
    static const ApnavPluginDescriptor descriptor = {                                             \
        APNAV_PLUGIN_API_VERSION,                                                                 \
        static_cast<uint32_t>(sizeof(ApnavPluginDescriptor)),                                     \
        Class::kKind,                                                                             \
        Name,                                                                                     \
        Description,                                                                              \
        APNAV_CXX_ABI_TAG,                                                                        \
        &::apnav::detail::schema_json<Class>,                                                     \
        [](const ApnavPluginConfig* c, const char* p) { return ::apnav::detail::create<Class>(Name, c, p); }, \
        &::apnav::detail::destroy,                                                                \
    };                                                                                            \
    return &descriptor;                                                                           \
  }
