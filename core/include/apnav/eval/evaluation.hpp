// Batch evaluation: variants x the values of a swept key (x other columns such as mesh worlds) x
// episodes, paired (episode k of every variant has the same world, start and goal), reproducible
// whatever the thread or process count, resumable, and summarised in the layout of the paper's Table I.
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

/// A column group of the table: the overrides that turn a row's scenario into this column's.
struct Column {
  std::string name;               ///< "30", "station_hall", "default": in episodes.csv, summary.json, file names
  std::string caption;            ///< in pictures: "30 obstacles"
  std::vector<std::string> sets;  ///< "world.num_obstacles=30"
  bool swept = true;              ///< a value of the swept key (success, timeout, crash), else a setting of its own
                                  ///< such as a mesh world (success, exploration)
};

/// One row of the table, one column group.
struct Cell {
  std::string variant;             ///< row name: the scenario's file stem, plus "/policy" when several
  std::filesystem::path scenario;  ///< scenario file
  std::string policy;              ///< policy plugin ("" = the scenario's own)
  Column column;
};

/// The values of one scenario key, a column each (`--sweep KEY=V1,V2`).
struct Sweep {
  std::string key;                  ///< "world.num_obstacles"; empty: no sweep
  std::vector<std::string> values;
  std::string unit;                 ///< captions read "VALUE UNIT" ("30 obstacles"); empty: "KEY = VALUE"
  /// Scenarios without the key get one column "default" instead of an error (a shorthand such as
  /// --obstacles that means nothing to a mesh world).
  bool only_where_present = false;
};

/// What the table is made of: rows = scenarios x policies, columns = the sweep's values (where the
/// key applies) then `columns`. A row with neither gets the column "default": its scenario as it is.
struct Grid {
  std::vector<std::filesystem::path> scenarios;
  std::vector<std::string> policies;   ///< empty: each scenario's own; with several, rows are "scenario/policy"
  Sweep sweep;
  std::vector<Column> columns;         ///< more columns for every row (mesh worlds)
  std::vector<std::string> sets;       ///< the evaluation's own overrides, applied before the columns'
};

struct Options {
  std::vector<Cell> cells;
  int episodes = 100;                ///< per cell
  std::uint64_t seed = 0;
  int threads = 0;
  int envs = 0;                      ///< parallel environments per cell; 0 = min(episodes, 32)
  std::vector<std::string> sets;     ///< --set overrides applied to every scenario (before each column's)
  std::string column_label = "column";  ///< table.md's first header cell ("# obstacles")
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

/// The cells of `grid`, row by row. Throws ConfigError when a scenario does not load or lacks the
/// swept key (unless `only_where_present`). Loads each scenario once to see which keys it has.
std::vector<Cell> make_cells(const Grid& grid, const PluginRegistry& registry);

}  // namespace apnav::eval
