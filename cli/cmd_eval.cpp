// apnav eval: variants x obstacle densities (x mesh worlds) x episodes -> episodes.csv, summary.json,
// table.md, pictures. Under mpirun the episodes are sharded across ranks (k % ranks == rank) and rank
// 0 writes the summary: the same files as one process for the same seed.
#include <fmt/format.h>

#include <iostream>

#include "apnav/error.hpp"
#include "apnav/eval/evaluation.hpp"
#include "cli.hpp"

namespace apnav::cli {
namespace {

// A scenario given by name is looked up as configs/variants/NAME.yaml or configs/NAME.yaml, a world
// as worlds/NAME.yaml: in the working directory first, then in apnav's own tree.
std::filesystem::path find_data(const std::string& value, const std::vector<std::string>& folders) {
  std::filesystem::path p(value);
  if (value.find('/') != std::string::npos || p.extension() == ".yaml") return p;
  std::string tried;
  for (const std::filesystem::path& root : {std::filesystem::current_path(), std::filesystem::path(APNAV_DATA_DIR)})
    for (const auto& folder : folders) {
      const auto candidate = root / folder / (value + ".yaml");
      if (std::filesystem::exists(candidate)) return candidate;
      tried += (tried.empty() ? "" : ", ") + candidate.string();
    }
  throw Error("'" + value + "': not found (tried " + tried + ")");
}

}  // namespace

void add_eval_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("eval", "batch evaluation of variants x obstacle densities (the paper's Table I)");
  struct Opts {
    std::vector<std::string> scenarios = {"active_grid_nt"};
    std::vector<int> obstacles = {30};
    std::vector<std::string> worlds;
    std::vector<std::string> policies;
    eval::Options o;
    bool no_progress = false;
  };
  auto x = std::make_shared<Opts>();
  cmd->add_option("--scenarios", x->scenarios, "scenario files or variant names (configs/variants/NAME.yaml), comma-separated")
      ->delimiter(',');
  cmd->add_option("--obstacles", x->obstacles, "corridor obstacle densities, comma-separated (default 30)")
      ->delimiter(',')
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--worlds", x->worlds, "mesh worlds too: files or names (worlds/NAME.yaml), comma-separated")->delimiter(',');
  cmd->add_option("--episodes", x->o.episodes, "episodes per cell (variant x density or world)")->check(CLI::Range(1, 100000000));
  cmd->add_option("--seed", x->o.seed, "seed: episode k has the same world, start and goal in every variant");
  cmd->add_option("--threads", x->o.threads, "worker threads per process (0: one per core)")->check(CLI::Range(0, 1024));
  cmd->add_option("--envs", x->o.envs, "parallel environments per cell (0: min(episodes, 32))")->check(CLI::Range(0, 65536));
  cmd->add_option("--policy,--policies", x->policies,
                  "policies, comma-separated: expert, hover, random or plugin names (default: each scenario's own); "
                  "with several, each is a row")
      ->delimiter(',');
  cmd->add_option("--set", x->o.sets, "override a value in every scenario: KEY.PATH=VALUE (repeatable)");
  cmd->add_option("--out", x->o.out, "output directory")->required();
  cmd->add_flag("--resume", x->o.resume, "complete an interrupted evaluation in --out");
  cmd->add_option("--pictures", x->o.pictures, "top-down pictures of the first N episodes of each cell")->check(CLI::Range(0, 1000000));
  cmd->add_option("--world-timeout", x->o.world_timeout_s, "episode timeout in mesh worlds (s), at most 1e6")->check(CLI::Range(1e-3, 1e6));
  cmd->add_flag("--no-progress", x->no_progress, "no progress line on stderr");
  cmd->callback([x, &g] {
    eval::Options o = x->o;
    std::vector<std::filesystem::path> scenarios, worlds;
    for (const auto& s : x->scenarios) scenarios.push_back(find_data(s, {"configs/variants", "configs"}));
    for (const auto& w : x->worlds) worlds.push_back(find_data(w, {"worlds"}));
    o.cells = eval::make_cells(scenarios, x->obstacles, worlds, x->policies);
    o.progress = !x->no_progress;
    auto registry = make_registry(g);

    auto comm = job_communicator();
    o.rank = comm->rank();
    o.ranks = comm->size();
    if (o.rank != 0) o.progress = false;
    run_on_ranks(*comm, [&] {
      if (o.ranks > 1 && o.rank == 0) eval::prepare(o);
      comm->barrier();
      eval::run(o, *registry);
      comm->barrier();
      if (o.rank == 0) {
        std::cout << eval::summarize(o);
        std::cout << fmt::format("results: {}/summary.json, {}/episodes.csv, {}/table.md\n", o.out.string(), o.out.string(),
                                 o.out.string());
      }
    });
  });
}

}  // namespace apnav::cli
