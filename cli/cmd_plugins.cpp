// apnav plugins: what the registry finds, with kinds, libraries and config keys.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>

#include "apnav/error.hpp"
#include "apnav/stages.hpp"
#include "cli.hpp"

namespace apnav::cli {
namespace {

void print_fields(const std::vector<config::FieldInfo>& fields, int indent) {
  for (const auto& f : fields) {
    std::string line = fmt::format("{:{}}{}: {}", "", indent, f.key, f.type);
    if (f.required) line += " (required)";
    else if (f.fields.empty()) line += " = " + f.default_yaml;
    if (!f.constraint.empty()) line += ", " + f.constraint;
    std::cout << line << "\n";
    if (!f.doc.empty()) std::cout << fmt::format("{:{}}{}\n", "", indent + 4, f.doc);
    print_fields(f.fields, indent + 2);
  }
}

}  // namespace

void add_plugins_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("plugins", "list the plugins found, with their kinds, libraries and config keys");
  struct Opts {
    std::vector<std::string> libraries;
    std::string kind;
    std::string name;
    bool brief = false;
    bool stages = false;
  };
  auto opts = std::make_shared<Opts>();
  cmd->add_option("name", opts->name, "show only this plugin");
  cmd->add_option("--library", opts->libraries, "also load this library (errors are fatal)");
  cmd->add_option("--kind", opts->kind, "show only plugins of this kind");
  cmd->add_flag("--brief", opts->brief, "one line per plugin, no config keys");
  cmd->add_flag("--stages", opts->stages, "the scenario's plugin stages in the order they run (Markdown), and exit");
  cmd->callback([opts, &g] {
    if (opts->stages) {
      std::cout << stage_table_markdown();
      return;
    }
    auto registry = make_registry(g);
    for (const auto& lib : opts->libraries) registry->load_library(lib);
    if (!opts->kind.empty() && !is_plugin_kind(opts->kind)) {
      std::string kinds;
      for (const auto& k : plugin_kinds()) kinds += (kinds.empty() ? "" : ", ") + k.name;
      throw Error("--kind " + opts->kind + ": unknown kind; expected one of " + kinds);
    }
    if (!opts->name.empty()) (void)registry->get(opts->name);  // a clear error if unknown

    int shown = 0;
    for (const auto& k : plugin_kinds()) {
      for (const auto& p : registry->plugins()) {
        if (p.kind != k.name) continue;
        if (!opts->kind.empty() && p.kind != opts->kind) continue;
        if (!opts->name.empty() && p.name != opts->name) continue;
        ++shown;
        std::cout << fmt::format("{}  [{}]  {}\n", p.name, p.kind, p.description);
        if (!std::any_of(stages().begin(), stages().end(), [&](const Stage& s) { return p.kind == s.kind; }))
          std::cout << "  (no scenario stage holds this kind: the application that registered it creates it)\n";
        if (opts->brief) continue;
        std::cout << fmt::format("  library: {}\n", p.library.string());
        if (p.schema.empty()) std::cout << "  config: (no keys)\n";
        else std::cout << "  config:\n";
        print_fields(p.schema, 4);
        std::cout << "\n";
      }
    }
    if (shown == 0) std::cout << "no plugins found\n";
    for (const auto& r : registry->rejected()) std::cerr << "apnav: warning: rejected " << r.reason << "\n";
    if (!registry->rejected().empty())
      throw Error(std::to_string(registry->rejected().size()) + " plugin librar" +
                  (registry->rejected().size() == 1 ? "y was" : "ies were") + " rejected (see above)");
  });
}

}  // namespace apnav::cli
