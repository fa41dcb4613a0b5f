// apnav: the command-line front end. Every error reaches the user as one clear message and a
// non-zero exit code; nothing escapes as an uncaught exception.
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

#include "apnav/error.hpp"
#include "cli.hpp"

namespace {
// Large buffers (images, grids, network activations) are reused every step; keep glibc from
// returning them to the OS and re-faulting them (a first touch costs ~10 us per page here).
void tune_allocator() {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
}
}  // namespace

int main(int argc, char** argv) {
  tune_allocator();
  CLI::App app{"apnav: reinforcement learning of active perception for aerial navigation", "apnav"};
  // Usage errors read like every other error of apnav's, with the option at fault.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return "apnav: error: " + std::string(e.what()) + "\nRun with --help for more information.\n";
  });
  app.require_subcommand(1);
  app.set_version_flag("--version", "apnav 0.1.0");
  apnav::cli::GlobalOptions global;
  app.add_option("--plugin-path", global.plugin_path,
                 "extra plugin directory or library, searched first (repeatable)");
  app.add_flag("-v,--verbose", global.verbose, "more detail on stderr");

  apnav::cli::add_plugins_command(app, global);
  apnav::cli::add_config_command(app, global);
  apnav::cli::add_check_command(app, global);
  apnav::cli::add_run_command(app, global);
  apnav::cli::add_world_command(app, global);
  apnav::cli::add_eval_command(app, global);
  apnav::cli::add_dce_command(app, global);
  apnav::cli::add_train_command(app, global);
  apnav::cli::add_policy_command(app, global);
  apnav::cli::add_node_command(app, global);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const apnav::Error& e) {
    std::cerr << "apnav: error: " << e.what() << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // A file-system failure is the machine's state, not a bug: name the path and the reason.
    std::cerr << "apnav: error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "apnav: error: out of memory; lower --envs, the world's size or the maps' resolution "
                 "(docs/LIMITS.md: the memory a run needs)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "apnav: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
