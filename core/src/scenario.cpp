#include "apnav/scenario.hpp"

#include <fstream>

#include "apnav/config/compose.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/plugin/policy.hpp"

namespace apnav {
namespace fs = std::filesystem;

const std::vector<ScenarioSlot>& scenario_slots() {
  static const std::vector<ScenarioSlot> slots = {
      {"world", "world", false},           {"dynamics", "dynamics", false},
      {"controller", "controller", false}, {"camera_actuator", "actuator", false},
      {"sensors", "sensor", true},         {"mapping", "mapping", true},
      {"rewards", "reward", true},         {"action_filters", "action_filter", true},
      {"encoder", "encoder", false},       {"policy", "policy", false},
  };
  return slots;
}

namespace {
// The PluginRefs of the spec, by slot, in slot order.
std::vector<std::pair<std::string, const config::PluginRef*>> refs_of(const ScenarioSpec& s, const ScenarioSlot& slot) {
  std::vector<std::pair<std::string, const config::PluginRef*>> out;
  auto one = [&](const std::optional<config::PluginRef>& r) {
    if (r) out.emplace_back(std::string(slot.key), &*r);
  };
  auto many = [&](const config::Named<config::PluginRef>& m) {
    for (const auto& [k, r] : m) out.emplace_back(config::join_path(slot.key, k), &r);
  };
  const std::string_view k = slot.key;
  if (k == "world") one(s.world);
  else if (k == "dynamics") one(s.dynamics);
  else if (k == "controller") one(s.controller);
  else if (k == "camera_actuator") one(s.camera_actuator);
  else if (k == "sensors") many(s.sensors);
  else if (k == "mapping") many(s.mapping);
  else if (k == "rewards") many(s.rewards);
  else if (k == "action_filters") many(s.action_filters);
  else if (k == "encoder") one(s.encoder);
  else if (k == "policy") one(s.policy);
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
  for (const auto& slot : scenario_slots()) {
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
      sp.plugin = registry.create(info->name, ref->config, key_path);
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

std::vector<Plugin*> Scenario::enabled(std::string_view slot) const {
  std::vector<Plugin*> out;
  for (const auto& p : plugins_)
    if (p.slot == slot && p.enabled) out.push_back(p.plugin.get());
  return out;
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
  for (const auto& slot : scenario_slots()) {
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
  auto* p = dynamic_cast<Policy*>(scenario.find("policy"));
  if (p == nullptr)
    throw ConfigError("scenario '" + scenario.spec().name + "' has no enabled policy plugin; give one with --policy");
  return *p;
}

}  // namespace apnav
