#include "apnav/scenario.hpp"

#include <fstream>
#include <stdexcept>

#include "apnav/config/compose.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/plugin/policy.hpp"

namespace apnav {
namespace fs = std::filesystem;

namespace detail {
const Stage& checked_stage(std::string_view key, std::string_view kind) {
  const Stage* st = find_stage(key);
  if (st == nullptr || kind != st->kind)
    throw std::logic_error("apnav: stage '" + std::string(key) + "' wired as a " + std::string(kind) + " stage");
  return *st;
}
void plugin_without_interface(const std::string& key_path, const Plugin& plugin, const char* interface) {
  throw PluginError(key_path + ": plugin '" + plugin.plugin_name() + "' does not implement " + interface);
}
}  // namespace detail

namespace {
// The PluginRefs of one stage of the spec, with their key paths.
std::vector<std::pair<std::string, const config::PluginRef*>> refs_of(const ScenarioSpec& s, const Stage& stage) {
  std::vector<std::pair<std::string, const config::PluginRef*>> out;
  if (stage.is_list()) {
    for (const auto& [k, r] : s.*stage.many) out.emplace_back(config::join_path(stage.key, k), &r);
  } else if (const auto& r = s.*stage.one) {
    out.emplace_back(stage.key, &*r);
  }
  return out;
}
}  // namespace

Scenario Scenario::load(const fs::path& file, const std::vector<std::string>& overrides,
                        const PluginRegistry& registry) {
  std::vector<std::string> files;
  config::Node tree = config::load_scenario_tree(file, overrides, &files);
  return from_tree(tree, registry, std::move(files));
}

Scenario Scenario::from_tree(const config::Node& tree, const PluginRegistry& registry,
                             std::vector<std::string> files) {
  Scenario s;
  s.files_ = std::move(files);
  s.spec_ = config::parse<ScenarioSpec>(tree, "");
  for (const Stage& slot : stages()) {
    for (const auto& [key_path, ref] : refs_of(s.spec_, slot)) {
      const PluginInfo* info = registry.find(ref->plugin);
      if (info == nullptr) {
        try {
          (void)registry.get(ref->plugin);
        } catch (const PluginError& e) {
          throw PluginError(ref->origin.str() + ": " + key_path + ".plugin: " + e.what());
        }
      }
      if (info->kind != slot.kind)
        throw PluginError(ref->origin.str() + ": " + key_path + ": plugin '" + info->name + "' is a " + info->kind +
                          " plugin, but '" + std::string(slot.key) + "' takes " + std::string(slot.kind) +
                          " plugins");
      SlotPlugin sp;
      sp.key_path = key_path;
      sp.slot = std::string(slot.key);
      sp.info = info;
      sp.enabled = ref->enabled;
      try {
        sp.plugin = registry.create(info->name, ref->config, key_path);
      } catch (const ConfigError&) {
        throw;  // names the file, the line and the key already
      } catch (const PluginError&) {
        throw;
      } catch (const Error& e) {  // the plugin's constructor: a file it loads, a resource it needs
        // A plugin that starts its message with the key it is about ("model: ...", loading_key in
        // plugin.hpp) gets that key's file and line: the overlay that wrote the value, not the file
        // that named the plugin.
        std::string message = e.what(), key = key_path;
        config::Origin where = ref->origin;
        const auto colon = message.find(": ");
        if (const config::Node* value = colon == std::string::npos ? nullptr : ref->config.find(message.substr(0, colon))) {
          key += "." + message.substr(0, colon);
          where = value->origin();
          message.erase(0, colon + 2);
        }
        throw Error(where.str() + ": " + key + " (plugin '" + info->name + "'): " + message);
      }
      s.plugins_.push_back(std::move(sp));
    }
  }
  return s;
}

Plugin* Scenario::find(std::string_view key_path) const {
  for (const auto& p : plugins_)
    if (p.key_path == key_path && p.enabled) return p.plugin.get();
  return nullptr;
}

config::Node Scenario::resolved() const {
  config::Node root = config::to_node(spec_);
  for (const auto& p : plugins_) {
    // Walk to the slot entry and replace its config keys by the plugin's resolved config.
    config::Node* entry = root.find(p.slot);
    if (entry != nullptr && p.key_path != p.slot) entry = entry->find(p.key_path.substr(p.slot.size() + 1));
    if (entry == nullptr) continue;
    config::Node fresh = config::Node::map();
    fresh.set("plugin", config::Node::scalar(p.info->name, {}, true));
    fresh.set("enabled", config::Node::scalar(p.enabled ? "true" : "false"));
    for (const auto& [k, v] : p.plugin->resolved_config().entries()) fresh.set(k, v);
    *entry = std::move(fresh);
  }
  // Empty named slots and unset optional slots carry no information.
  for (const Stage& slot : stages()) {
    const config::Node* n = root.find(slot.key);
    if (n != nullptr && (n->is_null() || (n->is_map() && n->entries().empty()))) root.erase(slot.key);
  }
  return root;
}

void Scenario::save_resolved(const fs::path& path) const {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  std::ofstream out(path);
  if (!out) throw Error(path.string() + ": cannot write the resolved scenario");
  out << "# Resolved scenario '" << spec_.name << "' (every value used, defaults included).\n";
  out << "# Composed from:";
  for (const auto& f : files_) out << " " << f;
  out << "\n" << config::to_yaml(resolved());
  if (!out) throw Error(path.string() + ": write failed");
}

Policy& select_policy(const Scenario& scenario, const PluginRegistry& registry, const std::string& name,
                      PluginPtr<Policy>& owned, const config::Node& config) {
  if (!name.empty()) {
    const std::string full = name.find('.') == std::string::npos ? "apnav.policy." + name : name;
    owned = registry.create_as<Policy>(full, config, "--policy");
    return *owned;
  }
  auto* p = stage_plugin<Policy>(scenario, "policy");
  if (p == nullptr)
    throw ConfigError("scenario '" + scenario.spec().name + "' has no enabled policy plugin; give one with --policy");
  return *p;
}

}  // namespace apnav
