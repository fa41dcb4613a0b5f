// Batch evaluation: variants x obstacle densities (x mesh worlds) x episodes, paired (episode k of
// every variant has the same world, start and goal), reproducible whatever the thread or process
// count, resumable, and summarised in the layout of the paper's Table I.
//
// Output directory:
//   eval.json      the evaluation's parameters (checked on --resume)
//   episodes.csv   one row per finished episode, appended as each finishes (safe to interrupt)
//   summary.json   metrics per cell (docs/EVALUATION.md lists the keys)
//   table.md       the paper's Table I layout
//   pictures/      top-down pictures of chosen episodes
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "apnav/plugin/registry.hpp"

namespace apnav::eval {

/// One row of the table, one column group: a scenario at one obstacle density or in one mesh world.
struct Cell {
  std::string variant;              ///< row name: the scenario's file stem, plus "/policy" when several
  std::filesystem::path scenario;   ///< scenario file
  std::string policy;               ///< policy plugin ("" = the scenario's own)
  int obstacles = -1;               ///< corridor density; -1 for a mesh world
  std::string world;                ///< mesh world description file ("" for the corridor)
  [[nodiscard]] std::string column() const;  ///< "30" or the world's name
};

struct Options {
  std::vector<Cell> cells;
  int episodes = 100;                ///< per cell
  std::uint64_t seed = 0;
  int threads = 0;
  int envs = 0;                      ///< parallel environments per cell; 0 = min(episodes, 32)
  std::vector<std::string> sets;     ///< --set overrides applied to every scenario
  double world_timeout_s = 90.0;     ///< episode timeout in mesh worlds
  std::filesystem::path out;
  bool resume = false;
  int pictures = 1;                  ///< pictures of the first N episodes of each cell
  int rank = 0;                      ///< this process's share: episodes with k % ranks == rank
  int ranks = 1;
  bool progress = false;             ///< a progress line with ETA on stderr
  std::int64_t stop_after = -1;      ///< stop after this many episodes (tests of interruption)
};

/// Wilson score interval for k successes in n trials (z = 1.96 for 95 %).
struct Interval {
  double rate = 0.0, low = 0.0, high = 0.0;
};
Interval wilson(std::int64_t k, std::int64_t n, double z = 1.96);

/// Checks the output directory: refuses to overwrite earlier results unless resuming, refuses a
/// resume with other parameters or a corrupt episodes.csv; writes eval.json and the csv header.
/// With several processes, rank 0 calls it before the others start (run() calls it for one process).
void prepare(const Options& options);

/// Runs this rank's remaining episodes, appending rows to episodes.csv as each finishes. Returns the
/// number of episodes run.
std::int64_t run(const Options& options, const PluginRegistry& registry);

/// Reads episodes.csv and writes summary.json and table.md. Returns table.md's text.
std::string summarize(const Options& options);

/// Builds the cells of `scenarios` x `policies` x (`obstacles` + `worlds`). An empty policy list
/// means each scenario's own policy; with several policies the rows are "scenario/policy".
std::vector<Cell> make_cells(const std::vector<std::filesystem::path>& scenarios, const std::vector<int>& obstacles,
                             const std::vector<std::filesystem::path>& worlds,
                             const std::vector<std::string>& policies = {});

}  // namespace apnav::eval
