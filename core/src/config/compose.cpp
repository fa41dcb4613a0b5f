#include "apnav/config/compose.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "apnav/config/archive.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/data_path.hpp"
#include "apnav/error.hpp"
#include "apnav/files.hpp"

namespace apnav::config {
namespace fs = std::filesystem;
namespace {

Node load_rec(const fs::path& file, std::vector<fs::path>& stack, int& loaded, std::vector<std::string>* files) {
  // Bounded so that a long chain cannot exhaust the stack and a diamond of lists cannot multiply.
  if (stack.size() >= static_cast<std::size_t>(limits::kExtendsDepth))
    throw ConfigError(fmt::format("{}: 'extends' nested more than {} files deep (from {}); apnav follows at most {}",
                                  file.string(), limits::kExtendsDepth, stack.front().string(), limits::kExtendsDepth));
  if (++loaded > limits::kExtendsFiles)
    throw ConfigError(fmt::format("{}: the scenario extends more than {} files in all (a file extended twice counts "
                                  "twice); apnav reads at most {}",
                                  stack.front().string(), limits::kExtendsFiles, limits::kExtendsFiles));
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(file, ec);
  if (ec) canon = file;
  if (std::find(stack.begin(), stack.end(), canon) != stack.end()) {
    std::string chain;
    for (const auto& s : stack) chain += s.string() + " -> ";
    chain += canon.string();
    throw ConfigError(file.string() + ": 'extends' cycle: " + chain);
  }
  Node self = load_yaml_file(file);
  if (!self.is_map()) throw_expected(self, "", "a map at the top of the scenario file");

  std::vector<std::pair<fs::path, const Node*>> bases;
  if (const Node* ext = self.find("extends")) {
    auto add = [&](const Node& n) {
      if (!n.is_scalar() || n.value().empty()) throw_expected(n, "extends", "a file path or a list of paths");
      bases.emplace_back(resolve_path(n, n.value()), &n);
    };
    if (ext->is_sequence()) {
      for (const auto& item : ext->items()) add(item);
    } else {
      add(*ext);
    }
  }

  stack.push_back(canon);
  Node result = Node::map(self.origin());
  for (auto& [path, node] : bases) {
    std::error_code e2;
    if (!fs::exists(path, e2)) {
      // Relative to the file first; then a name such as configs/base.yaml in apnav's data directories.
      const bool relative = fs::path(node->value()).is_relative();
      const auto shipped = relative ? find_data_file(node->value()) : std::nullopt;
      if (!shipped)
        throw_at(node->origin(), "extends",
                 "base scenario '" + path.string() + "' not found" +
                     (relative ? " (nor '" + node->value() + "' in apnav's data directories: " + data_search_path_text() + ")"
                               : std::string()));
      path = *shipped;
    }
    merge_into(result, load_rec(path, stack, loaded, files));
  }
  stack.pop_back();
  self.erase("extends");
  merge_into(result, self);
  if (files != nullptr) files->push_back(file.string());
  return result;
}

}  // namespace

Node load_composed(const fs::path& file, std::vector<std::string>* files) {
  std::vector<fs::path> stack;
  int loaded = 0;
  return load_rec(file, stack, loaded, files);
}

void apply_override(Node& root, std::string_view assignment, std::string_view option) {
  const std::string source = std::string(option) + " " + std::string(assignment);
  auto eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0)
    throw ConfigError(source + ": expected KEY.PATH=VALUE, e.g. " + std::string(option) + " a.b=2.0");
  std::string_view key = assignment.substr(0, eq);
  std::string_view text = assignment.substr(eq + 1);

  std::vector<std::string> parts;
  while (true) {
    auto dot = key.find('.');
    std::string_view part = key.substr(0, dot);
    if (part.empty()) throw ConfigError(source + ": empty component in key path '" + std::string(assignment.substr(0, eq)) + "'");
    parts.emplace_back(part);
    if (dot == std::string_view::npos) break;
    key.remove_prefix(dot + 1);
  }

  // Parse the value as YAML, then re-stamp every node with the override as its origin.
  Node value = parse_yaml_value(text, source);
  if (text.find_first_not_of(" \t") == std::string_view::npos) value = Node::scalar("", {}, true);
  value.set_origin_recursive(Origin{source, 0, 0});

  Node* cur = &root;
  std::string path;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    path = join_path(path, parts[i]);
    Node* next = cur->find(parts[i]);
    if (next == nullptr) {
      next = &cur->set(parts[i], Node::map(Origin{source, 0, 0}));
    } else if (!next->is_map()) {
      throw ConfigError(source + ": '" + path + "' is " + std::string(next->type_name()) +
                        " (set at " + next->origin().str() + "), not a map; cannot set a key inside it");
    }
    cur = next;
  }
  if (value.is_null()) {
    cur->erase(parts.back());
  } else {
    Node* existing = cur->find(parts.back());
    if (existing != nullptr) merge_into(*existing, value);
    else cur->set(parts.back(), std::move(value));
  }
}

Node load_scenario_tree(const fs::path& file, const std::vector<std::string>& overrides,
                        std::vector<std::string>* files) {
  Node root = load_composed(file, files);
  for (const auto& o : overrides) apply_override(root, o);
  return root;
}

}  // namespace apnav::config
