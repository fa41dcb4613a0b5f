// apnav config show: the fully resolved scenario (overlays, overrides and plugin defaults applied).
#include <fstream>
#include <iostream>

#include "apnav/config/yaml.hpp"
#include "apnav/scenario.hpp"
#include "cli.hpp"

namespace apnav::cli {

void add_config_command(CLI::App& app, const GlobalOptions& g) {
  auto* cfg = app.add_subcommand("config", "inspect scenario configurations");
  cfg->require_subcommand(1);
  auto* show = cfg->add_subcommand("show", "print the fully resolved scenario as YAML");
  struct Opts {
    std::string scenario;
    std::vector<std::string> sets;
    std::string out;
  };
  auto opts = std::make_shared<Opts>();
  show->add_option("scenario", opts->scenario, "scenario YAML file")->required();
  show->add_option("--set", opts->sets, "override a value: KEY.PATH=VALUE (repeatable)");
  show->add_option("--out", opts->out, "write to this file instead of stdout");
  show->callback([opts, &g] {
    auto registry = make_registry(g);
    Scenario s = Scenario::load(opts->scenario, opts->sets, *registry);
    if (!opts->out.empty()) {
      s.save_resolved(opts->out);
      std::cerr << "wrote " << opts->out << "\n";
    } else {
      std::cout << config::to_yaml(s.resolved());
    }
  });
}

}  // namespace apnav::cli
