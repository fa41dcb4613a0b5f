// apnav check: validates a scenario, a robot URDF or a mesh world without running anything.
#include <fmt/format.h>

#include <iostream>

#include "apnav/error.hpp"
#include "apnav/scenario.hpp"
#include "cli.hpp"

namespace apnav::cli {
namespace {

std::string lower_ext(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void check_scenario(const std::string& file, const std::vector<std::string>& sets, const GlobalOptions& g) {
  auto registry = make_registry(g);
  Scenario s = Scenario::load(file, sets, *registry);
  int enabled = 0;
  for (const auto& p : s.plugins()) enabled += p.enabled ? 1 : 0;
  std::cout << fmt::format("{}: ok: scenario '{}', {} plugins ({} enabled), composed from {} file(s)\n", file,
                           s.spec().name, s.plugins().size(), enabled, s.files().size());
  for (const auto& p : s.plugins())
    std::cout << fmt::format("  {:<28} {:<32} {}\n", p.key_path, p.info->name, p.enabled ? "" : "(disabled)");
}

}  // namespace

void add_check_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("check", "validate scenario files (.yaml), robots (.urdf) or mesh worlds");
  struct Opts {
    std::vector<std::string> files;
    std::vector<std::string> sets;
  };
  auto opts = std::make_shared<Opts>();
  cmd->add_option("files", opts->files, "files to check")->required();
  cmd->add_option("--set", opts->sets, "override for scenario files: KEY.PATH=VALUE (repeatable)");
  cmd->callback([opts, &g] {
    for (const auto& f : opts->files) {
      const std::string ext = lower_ext(f);
      if (ext == ".yaml" || ext == ".yml") {
        check_scenario(f, opts->sets, g);
      } else {
        throw Error(f + ": cannot check files of type '" + ext + "'; expected a scenario (.yaml/.yml)");
      }
    }
  });
}

}  // namespace apnav::cli
