// Shared pieces of the `apnav` command-line tool.
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "apnav/communicator.hpp"
#include "apnav/plugin/registry.hpp"

namespace apnav::cli {

/// Options every verb can use.
struct GlobalOptions {
  std::vector<std::string> plugin_path;  ///< --plugin-path, searched before APNAV_PLUGIN_PATH
  bool verbose = false;
};

/// Builds the registry from --plugin-path, APNAV_PLUGIN_PATH and the built-in plugin directory.
std::unique_ptr<PluginRegistry> make_registry(const GlobalOptions& g);

/// MPI_COMM_WORLD when an MPI launcher started this process (mpirun, srun), else the one process.
std::shared_ptr<Communicator> job_communicator();
/// Runs `body`; with several ranks an error on one ends them all (MPI_Abort) after its message,
/// where the others would wait for it in a collective.
void run_on_ranks(Communicator& comm, const std::function<void()>& body);

/// Splits "KEY=V1,V2,..." (--sweep, --world-sweep) into the key and its values; `option` names the
/// option in errors.
std::pair<std::string, std::vector<std::string>> parse_sweep(const std::string& option, const std::string& text);

/// Each verb adds its subcommand; the callback runs it and may throw apnav::Error.
void add_plugins_command(CLI::App& app, const GlobalOptions& g);
void add_config_command(CLI::App& app, const GlobalOptions& g);
void add_check_command(CLI::App& app, const GlobalOptions& g);
void add_run_command(CLI::App& app, const GlobalOptions& g);
void add_world_command(CLI::App& app, const GlobalOptions& g);
void add_eval_command(CLI::App& app, const GlobalOptions& g);
void add_dce_command(CLI::App& app, const GlobalOptions& g);
void add_train_command(CLI::App& app, const GlobalOptions& g);
void add_policy_command(CLI::App& app, const GlobalOptions& g);
void add_node_command(CLI::App& app, const GlobalOptions& g);

}  // namespace apnav::cli
