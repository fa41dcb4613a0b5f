// Verbs whose machinery lands with later parts of the project. They exist now so that scripts and
// --help show the whole tool; running one says plainly that it is not in this build.
#include "apnav/error.hpp"
#include "cli.hpp"

namespace apnav::cli {

void add_pending_commands(CLI::App& app) {
  struct Pending {
    const char* name;
    const char* help;
  };
  static const Pending pending[] = {
      {"node", "run the policy or the simulator as a ROS 2-compatible DDS node"},
  };
  for (const auto& p : pending) {
    auto* cmd = app.add_subcommand(p.name, std::string(p.help) + " [not in this build yet]");
    cmd->allow_extras();
    const std::string name = p.name;
    cmd->callback([name] { throw Error("'apnav " + name + "' is not available in this build yet"); });
  }
}

}  // namespace apnav::cli
