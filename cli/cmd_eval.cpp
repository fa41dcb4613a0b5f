// apnav eval: variants x the values of a swept key (x mesh worlds) x episodes -> episodes.csv,
// summary.json, table.md, pictures. Under mpirun the episodes are sharded across ranks (k % ranks == rank) and rank
// 0 writes the summary: the same files as one process for the same seed.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <tuple>

#include "apnav/data_path.hpp"
#include "apnav/error.hpp"
#include "apnav/eval/evaluation.hpp"
#include "cli.hpp"

namespace apnav::cli {
namespace {

// A scenario given by name is looked up as configs/table1/NAME.yaml (a Table I variant with its
// shipped policy), configs/variants/NAME.yaml (a variant's definition), configs/NAME.yaml or
// configs/worlds/NAME.yaml, a world as worlds/NAME.yaml: in the working directory first, then in
// apnav's data directories (APNAV_DATA_PATH, the install's share/apnav).
std::filesystem::path find_data(const std::string& value, const std::vector<std::string>& folders) {
  std::filesystem::path p(value);
  if (value.find('/') != std::string::npos || p.extension() == ".yaml") return p;
  std::string tried;
  std::vector<std::filesystem::path> roots = data_search_path();
  roots.insert(roots.begin(), std::filesystem::current_path());
  for (const auto& root : roots)
    for (const auto& folder : folders) {
      const auto candidate = root / folder / (value + ".yaml");
      if (std::filesystem::exists(candidate)) return candidate;
      tried += (tried.empty() ? "" : ", ") + candidate.string();
    }
  throw Error("'" + value + "': not found (tried " + tried + ")");
}

}  // namespace

std::pair<std::string, std::vector<std::string>> parse_sweep(const std::string& option, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw ConfigError(option + " '" + text + "': expected KEY=V1,V2,... (e.g. world.num_obstacles=0,10,20,30)");
  std::vector<std::string> values;
  for (std::size_t at = eq + 1;;) {
    const auto comma = text.find(',', at);
    values.push_back(text.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
    if (values.back().empty()) throw ConfigError(option + " '" + text + "': an empty value");
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return {text.substr(0, eq), values};
}

void add_eval_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("eval", "batch evaluation of variants x obstacle densities or any swept key (the paper's Table I)");
  struct Opts {
    std::vector<std::string> scenarios = {"active_grid_nt"};
    std::vector<int> obstacles = {30};
    std::string sweep;
    double world_timeout_s = 90.0;
    std::vector<std::string> worlds;
    std::vector<std::string> policies;
    eval::Options o;
    bool no_progress = false;
  };
  auto x = std::make_shared<Opts>();
  cmd->add_option("--scenarios", x->scenarios, "scenario files or names: a Table I variant with its shipped policy (configs/table1/NAME.yaml), "
                  "configs/variants/NAME.yaml, configs/NAME.yaml, configs/worlds/NAME.yaml; comma-separated")
      ->delimiter(',');
  auto* obstacles = cmd->add_option("--obstacles", x->obstacles,
                                    "shorthand for --sweep world.num_obstacles=...; applied to the scenarios that have "
                                    "that key (default 30)")
                        ->delimiter(',')
                        ->check(CLI::Range(0, 10000));
  cmd->add_option("--sweep", x->sweep, "a column per value of one scenario key: KEY=V1,V2,... (every scenario must have it)")
      ->excludes(obstacles);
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
  cmd->add_option("--world-timeout", x->world_timeout_s, "episode timeout in mesh worlds (s), at most 1e6")->check(CLI::Range(1e-3, 1e6));
  cmd->add_flag("--no-progress", x->no_progress, "no progress line on stderr");
  cmd->callback([x, obstacles, &g] {
    eval::Options o = x->o;
    auto registry = make_registry(g);
    eval::Grid grid;
    for (const auto& s : x->scenarios) grid.scenarios.push_back(find_data(s, {"configs/table1", "configs/variants", "configs", "configs/worlds"}));
    grid.policies = x->policies;
    grid.sets = o.sets;
    if (!x->sweep.empty()) {
      std::tie(grid.sweep.key, grid.sweep.values) = parse_sweep("--sweep", x->sweep);
      o.column_label = grid.sweep.key;
    } else {
      grid.sweep = {"world.num_obstacles", {}, "obstacles", true};
      for (int n : x->obstacles) grid.sweep.values.push_back(std::to_string(n));
      o.column_label = "# obstacles";
    }
    // A mesh world is the row's scenario with its world replaced and a longer episode.
    for (const auto& w : x->worlds) {
      const auto file = find_data(w, {"worlds"});
      const std::string name = file.stem().string();
      grid.columns.push_back({name, name,
                              {"world={plugin: apnav.world.mesh, world: \"" + std::filesystem::absolute(file).string() + "\"}",
                               fmt::format("env.episode_timeout_s={}", x->world_timeout_s)},
                              false});
    }
    o.cells = eval::make_cells(grid, *registry);
    if (obstacles->count() > 0 &&
        std::none_of(o.cells.begin(), o.cells.end(), [](const eval::Cell& c) { return !c.column.sets.empty() && c.column.swept; }))
      throw ConfigError("--obstacles: none of the scenarios has the key world.num_obstacles; sweep a key of theirs with --sweep");
    o.progress = !x->no_progress;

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
