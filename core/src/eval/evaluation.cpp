#include "apnav/eval/evaluation.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "apnav/error.hpp"
#include "apnav/files.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/pictures.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/vec_env.hpp"

namespace apnav::eval {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

const char* const kHeader =
    "variant,column,episode,outcome,steps,duration_s,path_length_m,final_goal_distance_m,return,"
    "explored_fraction,explored_fraction_reference,camera_off_axis_deg,camera_off_axis_share,camera_off_axis_hist,"
    "crash_contact_seen,crash_contact_last_seen_s,crash_contact_off_axis_deg,crash_contact_off_travel_deg,"
    "crash_contact_own_map,terms";
constexpr int kFields = 20;
// The header before the crash columns: such files are still read (and resumed), their crashes unviewed.
const char* const kHeaderBeforeCrashView =
    "variant,column,episode,outcome,steps,duration_s,path_length_m,final_goal_distance_m,return,"
    "explored_fraction,explored_fraction_reference,camera_off_axis_deg,camera_off_axis_share,camera_off_axis_hist,terms";
constexpr int kFieldsBeforeCrashView = 15;
// crash_contact_own_map's words, indexed by CrashView::own_map_state (LocalGrid's cell states).
constexpr std::array<const char*, 3> kOwnMapStates = {"unknown", "free", "occupied"};

struct Row {
  std::string variant, column;
  std::uint64_t episode = 0;
  std::string outcome;
  int steps = 0;
  double duration = 0, path = 0, final_distance = 0, ret = 0, explored = 0, explored_reference = 0;
  double camera_off_axis_deg = 0, camera_off_axis_share = 0;
  std::array<std::int64_t, CameraAxisStats::kBins> camera_hist{};
  std::int64_t camera_steps = 0;  ///< steps in camera_hist (0: no camera, or never flown fast enough)
  /// A crash whose contact was located (the crash_contact_ fields; empty in the file otherwise).
  bool crash_viewed = false;
  double crash_last_seen_s = -1, crash_off_axis_deg = 0, crash_off_travel_deg = 0;  ///< -1: never shown
  std::string crash_own_map;  ///< occupied, free, unknown, or empty (no own map)
  std::string terms;
};

std::string key_of(const std::string& variant, const std::string& column) { return variant + "|" + column; }

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// Strict reading: any malformed line is an error naming the file and line; nothing is rewritten.
// `crash_columns`, if given, says whether the file has the crash_contact_ fields (a new file will).
std::vector<Row> read_rows(const fs::path& csv, bool* crash_columns = nullptr) {
  if (crash_columns != nullptr) *crash_columns = true;
  std::vector<Row> rows;
  std::error_code ec;
  if (!fs::exists(csv, ec)) return rows;
  std::ifstream in(csv, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.empty()) return rows;
  const std::string where = csv.string();
  if (text.back() != '\n')
    throw Error(where + ": the last line is incomplete (the run was killed while writing it?); delete that line "
                        "and pass --resume again");
  std::istringstream lines(text);
  std::string line;
  int n = 0;
  int fields = kFields;
  while (std::getline(lines, line)) {
    ++n;
    if (n == 1) {
      if (line == kHeaderBeforeCrashView) {
        fields = kFieldsBeforeCrashView;
        if (crash_columns != nullptr) *crash_columns = false;
      } else if (line != kHeader)
        throw Error(where + ":1: not an apnav episodes file: expected the header '" + std::string(kHeader) + "'");
      continue;
    }
    const auto f = split(line, ',');
    auto bad = [&](const std::string& what) {
      return Error(fmt::format("{}:{}: corrupt episode row ({}); the file is left as it is", where, n, what));
    };
    if (static_cast<int>(f.size()) != fields)
      throw bad(fmt::format("expected {} fields, found {}", fields, f.size()));
    Row r;
    try {
      r.variant = f[0];
      r.column = f[1];
      r.episode = std::stoull(f[2]);
      r.outcome = f[3];
      r.steps = std::stoi(f[4]);
      r.duration = std::stod(f[5]);
      r.path = std::stod(f[6]);
      r.final_distance = std::stod(f[7]);
      r.ret = std::stod(f[8]);
      r.explored = std::stod(f[9]);
      r.explored_reference = std::stod(f[10]);
      r.camera_off_axis_deg = std::stod(f[11]);
      r.camera_off_axis_share = std::stod(f[12]);
      const auto bins = split(f[13], ';');
      if (bins.size() != r.camera_hist.size()) throw bad(fmt::format("camera_off_axis_hist: expected {} counts", r.camera_hist.size()));
      for (std::size_t b = 0; b < bins.size(); ++b) {
        r.camera_hist[b] = std::stoll(bins[b]);
        r.camera_steps += r.camera_hist[b];
      }
      if (fields == kFields && !f[14].empty()) {
        r.crash_viewed = true;
        if (f[14] != "0" && f[14] != "1") throw bad("crash_contact_seen '" + f[14] + "' is not 0, 1 or empty");
        if ((f[14] == "1") == f[15].empty())
          throw bad("crash_contact_last_seen_s must be given exactly when crash_contact_seen is 1");
        r.crash_last_seen_s = f[15].empty() ? -1.0 : std::stod(f[15]);
        if (f[15].size() > 0 && !(r.crash_last_seen_s >= 0)) throw bad("crash_contact_last_seen_s is negative");
        r.crash_off_axis_deg = std::stod(f[16]);
        r.crash_off_travel_deg = std::stod(f[17]);
        r.crash_own_map = f[18];
        if (!r.crash_own_map.empty() &&
            std::find(kOwnMapStates.begin(), kOwnMapStates.end(), r.crash_own_map) == kOwnMapStates.end())
          throw bad("crash_contact_own_map '" + r.crash_own_map + "' is not occupied, free, unknown or empty");
      }
      r.terms = f[static_cast<std::size_t>(fields - 1)];
    } catch (const Error&) {
      throw;
    } catch (const std::exception&) {
      throw bad("a number field is not a number");
    }
    if (r.outcome != "success" && r.outcome != "crash" && r.outcome != "timeout")
      throw bad("outcome '" + r.outcome + "' is not success, crash or timeout");
    if (r.variant.empty() || r.column.empty()) throw bad("empty variant or column");
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string format_row(const Cell& cell, const EpisodeResult& r, const std::vector<std::string>& term_names,
                       bool crash_columns) {
  std::string terms;
  for (std::size_t k = 0; k < term_names.size(); ++k)
    terms += fmt::format("{}{}={:.6g}", k == 0 ? "" : ";", term_names[k], r.term_sums[k]);
  std::string hist;
  for (std::size_t b = 0; b < r.camera.hist.size(); ++b) hist += fmt::format("{}{}", b == 0 ? "" : ";", r.camera.hist[b]);
  const CrashView& v = r.crash_view;
  const std::string crash =
      !crash_columns ? std::string()
      : v.located    ? fmt::format("{},{},{:.4g},{:.4g},{}", v.seen() ? 1 : 0,
                                   v.seen() ? fmt::format("{:.3f}", v.last_seen_s) : std::string(), v.off_axis_deg,
                                   v.off_travel_deg, v.own_map_state < 0 ? "" : kOwnMapStates[static_cast<std::size_t>(v.own_map_state)])
                     : std::string(",,,,");
  return fmt::format("{},{},{},{},{},{:.3f},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.4g},{:.4g},{},{}{}\n", cell.variant,
                     cell.column.name, r.episode, outcome_name(r.outcome), r.steps, r.duration_s, r.path_length_m, r.final_goal_distance_m,
                     r.episode_return, r.explored_fraction, r.explored_fraction_reference, r.camera.mean_deg(),
                     r.camera.off_axis_share(), hist, crash_columns ? crash + "," : std::string(), terms);
}

// Appends one whole line with a single write(): lines from parallel processes never interleave.
void append_line(const fs::path& csv, const std::string& line) {
  const int fd = ::open(csv.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw Error(csv.string() + ": cannot open for appending");
  const ssize_t w = ::write(fd, line.data(), line.size());
  ::close(fd);
  if (w != static_cast<ssize_t>(line.size())) throw Error(csv.string() + ": write failed (disk full?)");
}

Json params_json(const Options& o) {
  Json cells = Json::array();
  for (const auto& c : o.cells)
    cells.push_back({{"variant", c.variant}, {"scenario", fs::absolute(c.scenario).lexically_normal().string()},
                     {"policy", c.policy}, {"column", c.column.name}, {"sets", c.column.sets}, {"swept", c.column.swept}});
  return {{"episodes", o.episodes}, {"seed", o.seed}, {"sets", o.sets}, {"cells", cells}};
}

std::vector<std::string> cell_overrides(const Options& o, const Cell& c) {
  std::vector<std::string> sets = o.sets;
  sets.push_back("seed=" + std::to_string(o.seed));
  sets.insert(sets.end(), c.column.sets.begin(), c.column.sets.end());
  return sets;
}

}  // namespace

Interval wilson(std::int64_t k, std::int64_t n, double z) {
  if (n <= 0) return {0.0, 0.0, 0.0};
  const double p = static_cast<double>(k) / static_cast<double>(n), nn = static_cast<double>(n), z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double center = (p + z2 / (2 * nn)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn)) / denom;
  return {p, std::max(0.0, center - half), std::min(1.0, center + half)};
}

std::vector<Cell> make_cells(const Grid& grid, const PluginRegistry& registry) {
  const Sweep& sw = grid.sweep;
  if (!sw.key.empty() && sw.values.empty()) throw ConfigError("sweep of '" + sw.key + "': no values");
  std::set<std::string> seen;
  for (const auto& v : sw.values)
    if (!seen.insert(v).second) throw ConfigError("sweep of '" + sw.key + "': the value '" + v + "' is given twice");
  std::vector<Cell> cells;
  const std::vector<std::string> ps = grid.policies.empty() ? std::vector<std::string>{""} : grid.policies;
  for (const auto& s : grid.scenarios) {
    std::vector<Column> columns;
    if (!sw.key.empty()) {
      const bool present = config::find_path(Scenario::load(s, grid.sets, registry).resolved(), sw.key) != nullptr;
      if (!present && !sw.only_where_present)
        throw ConfigError(fmt::format("{}: sweep of '{}': the scenario has no such key", s.string(), sw.key));
      if (present)
        for (const auto& v : sw.values)
          columns.push_back({v, sw.unit.empty() ? sw.key + " = " + v : v + " " + sw.unit, {sw.key + "=" + v}, true});
    }
    columns.insert(columns.end(), grid.columns.begin(), grid.columns.end());
    if (columns.empty()) columns.push_back({"default", s.stem().string(), {}, true});
    for (const auto& p : ps) {
      const std::string row = s.stem().string() + (ps.size() > 1 ? "/" + p : "");
      for (const auto& c : columns) cells.push_back({row, s, p, c});
    }
  }
  return cells;
}

void prepare(const Options& o) {
  const fs::path params = o.out / "eval.json";
  make_directories(o.out);
  const Json want = params_json(o);
  if (fs::exists(params)) {
    if (!o.resume)
      throw Error(o.out.string() + " already holds an evaluation (eval.json); pass --resume to complete it, or "
                                   "choose another --out");
    Json have;
    try {
      std::ifstream in(params);
      have = Json::parse(in);
    } catch (const std::exception& e) {
      throw Error(params.string() + ": unreadable (" + e.what() + "); the directory is left as it is");
    }
    for (auto it = want.begin(); it != want.end(); ++it)
      if (!have.contains(it.key()) || have[it.key()] != it.value())
        throw Error(fmt::format("{}: --resume with other parameters: '{}' was {} and is now {}", params.string(), it.key(),
                                have.contains(it.key()) ? have[it.key()].dump() : "absent", it.value().dump()));
    (void)read_rows(o.out / "episodes.csv");  // validate before anything is appended
    return;
  }
  if (fs::exists(o.out / "episodes.csv") && !o.resume)
    throw Error((o.out / "episodes.csv").string() + " exists without eval.json; choose another --out");
  std::ofstream(params) << want.dump(2) << "\n";
  if (!fs::exists(o.out / "episodes.csv")) append_line(o.out / "episodes.csv", std::string(kHeader) + "\n");
}

std::int64_t run(const Options& o, const PluginRegistry& registry) {
  if (o.rank == 0 && o.ranks == 1) prepare(o);
  const fs::path csv = o.out / "episodes.csv";
  std::set<std::string> done;
  bool crash_columns = true;  // a file begun before the crash fields is resumed in its own format
  for (const auto& r : read_rows(csv, &crash_columns)) done.insert(key_of(r.variant, r.column) + "#" + std::to_string(r.episode));

  // What this process still has to run.
  std::vector<std::vector<std::uint64_t>> todo(o.cells.size());
  std::int64_t total = 0;
  for (std::size_t c = 0; c < o.cells.size(); ++c) {
    const std::string key = key_of(o.cells[c].variant, o.cells[c].column.name);
    for (int k = 0; k < o.episodes; ++k)
      if (k % o.ranks == o.rank && !done.count(key + "#" + std::to_string(k))) todo[c].push_back(static_cast<std::uint64_t>(k));
    total += static_cast<std::int64_t>(todo[c].size());
  }
  std::int64_t ran = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  for (std::size_t c = 0; c < o.cells.size() && (o.stop_after < 0 || ran < o.stop_after); ++c) {
    if (todo[c].empty()) continue;
    const Cell& cell = o.cells[c];
    Scenario scenario = Scenario::load(cell.scenario, cell_overrides(o, cell), registry);
    const std::string file_stem = [&] {
      std::string v = cell.variant;
      std::replace(v.begin(), v.end(), '/', '-');
      return v + "_" + cell.column.name;
    }();
    scenario.save_resolved(o.out / "scenarios" / (file_stem + ".yaml"));
    RobotModel robot = RobotModel::load(scenario.spec().robot);
    PluginPtr<Policy> own;
    Policy* policy = &select_policy(scenario, registry, cell.policy, own);
    std::vector<std::uint64_t> list = todo[c];
    if (o.stop_after >= 0 && static_cast<std::int64_t>(list.size()) > o.stop_after - ran)
      list.resize(static_cast<std::size_t>(o.stop_after - ran));
    std::map<std::uint64_t, std::vector<TrajectorySample>> traj;
    VecEnv::Options vo;
    vo.num_envs = std::min<int>(static_cast<int>(list.size()), o.envs > 0 ? o.envs : 32);
    vo.threads = o.threads;
    vo.episode_list = list;
    // The maps nothing here reads are left out (the local map where neither the observation nor a
    // reward term reads the grid; in the shipped variants the proximity term does) with their random
    // draws kept, so the episodes are the same as with every map running. Read here: both
    // exploration figures (the episode rows) and the seen voxels (the pictures).
    vo.skip_unread_mappers = true;
    vo.extra_reads = policy->reads() | perception_product::kExploration | perception_product::kExplorationReference |
                     perception_product::kObserved;
    std::vector<std::string> term_names;
    const double success_radius = scenario.spec().env.success_radius;
    auto camera_heading = [](const Env& e) { return e.perception.depth.optical_axis_heading(); };
    vo.on_episode_end = [&](const Env& e, const EpisodeResult& r) {
      append_line(csv, format_row(cell, r, term_names, crash_columns));
      ++ran;
      if (static_cast<int>(r.episode) < o.pictures) {
        auto& t = traj[r.episode];
        t.push_back({r.final_state.position, camera_heading(e)});
        write_episode_png(e.world, e.layout, e.perception.observed, t, r.outcome == Outcome::kCrash, success_radius,
                          fmt::format("{}  {}  episode {}: {}", cell.variant, cell.column.caption, r.episode,
                                      outcome_name(r.outcome)),
                          o.out / "pictures" / fmt::format("{}_ep{:04d}.png", file_stem, r.episode));
        traj.erase(r.episode);
      }
    };
    VecEnv env(scenario, robot, vo);
    term_names = env.reward_terms();
    const int n = env.num_envs();
    policy->configure(n);
    auto reset_policy = [&](int i) { policy->reset(i, env.policy_seed(i)); };
    for (int i = 0; i < n; ++i) reset_policy(i);
    std::vector<float> actions(static_cast<std::size_t>(n) * kActionDim, 0.0f);
    auto record = [&] {
      for (int i = 0; i < n; ++i) {
        const Env& e = env.env(i);
        if (e.active && static_cast<int>(e.episode) < o.pictures) traj[e.episode].push_back({e.vehicle.position, camera_heading(e)});
      }
    };
    record();
    while (!env.all_done()) {
      policy->act(env.observations(), actions);
      env.step(actions);
      for (const auto& r : env.finished()) reset_policy(r.env);
      record();
      if (o.progress) {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_print > std::chrono::seconds(1)) {
          last_print = now;
          const double el = std::chrono::duration<double>(now - t0).count();
          const double rate = ran / std::max(el, 1e-9);
          const int eta = rate > 0 ? static_cast<int>((total - ran) / rate) : -1;
          const std::string eta_text = eta < 0 ? "--:--" : fmt::format("{:d}:{:02d}", eta / 60, eta % 60);
          std::cerr << fmt::format("\r[{} / {}] cell {}/{}: {} of {} episodes, {:.2f} episodes/s, ETA {}   ",
                                   cell.variant, cell.column.name, c + 1, o.cells.size(), ran, total, rate, eta_text)
                    << std::flush;
        }
      }
    }
  }
  if (o.progress) std::cerr << "\n";
  return ran;
}

namespace {

// Mean and a normal-approximation 95 % interval of per-episode values, clamped to [lo, hi].
Json mean_interval(const std::vector<double>& v, double lo, double hi) {
  const double n = static_cast<double>(v.size());
  if (v.empty()) return Json{{"mean", nullptr}, {"ci95_low", nullptr}, {"ci95_high", nullptr}, {"episodes", 0}};
  double sum = 0, sq = 0;
  for (double x : v) sum += x, sq += x * x;
  const double mean = sum / n;
  const double sd = v.size() > 1 ? std::sqrt(std::max(0.0, (sq - sum * mean) / (n - 1))) : 0.0;
  const double half = v.size() > 1 ? 1.96 * sd / std::sqrt(n) : 0.0;
  return Json{{"mean", mean}, {"ci95_low", std::max(lo, mean - half)}, {"ci95_high", std::min(hi, mean + half)},
              {"episodes", v.size()}};
}

}  // namespace

std::string summarize(const Options& o) {
  const auto rows = read_rows(o.out / "episodes.csv");
  std::map<std::string, std::vector<const Row*>> by_cell;
  for (const auto& r : rows) by_cell[key_of(r.variant, r.column)].push_back(&r);
  Json cells = Json::array();
  std::map<std::string, Json> metrics;
  for (const auto& cell : o.cells) {
    const std::string key = key_of(cell.variant, cell.column.name);
    auto list = by_cell[key];
    std::sort(list.begin(), list.end(), [](const Row* a, const Row* b) { return a->episode < b->episode; });
    std::int64_t n = 0, s = 0, c = 0, t = 0;
    double time_sum = 0, path_sum = 0, ret_sum = 0;
    std::vector<double> explored, explored_reference, off_axis_deg, off_axis_share;
    std::vector<double> crash_last_seen_s, crash_off_axis_deg, crash_off_travel_deg;
    std::int64_t crashes_viewed = 0, crashes_seen = 0;
    std::map<std::string, std::int64_t> crash_own_map;
    std::vector<std::int64_t> hist(CameraAxisStats::kBins, 0);
    for (const Row* r : list) {
      ++n;
      s += r->outcome == "success";
      c += r->outcome == "crash";
      t += r->outcome == "timeout";
      explored.push_back(r->explored);
      explored_reference.push_back(r->explored_reference);
      if (r->camera_steps > 0) {  // episodes with a camera, flown fast enough to have a direction
        off_axis_deg.push_back(r->camera_off_axis_deg);
        off_axis_share.push_back(r->camera_off_axis_share);
        for (std::size_t b = 0; b < hist.size(); ++b) hist[b] += r->camera_hist[b];
      }
      if (r->crash_viewed) {
        ++crashes_viewed;
        if (r->crash_last_seen_s >= 0) {
          ++crashes_seen;
          crash_last_seen_s.push_back(r->crash_last_seen_s);
        }
        crash_off_axis_deg.push_back(r->crash_off_axis_deg);
        crash_off_travel_deg.push_back(r->crash_off_travel_deg);
        if (!r->crash_own_map.empty()) ++crash_own_map[r->crash_own_map];
      }
      ret_sum += r->ret;
      if (r->outcome == "success") {
        time_sum += r->duration;
        path_sum += r->path;
      }
    }
    auto rate_of = [](std::int64_t k, std::int64_t of) {
      const Interval w = wilson(k, of);
      return Json{{"count", k}, {"rate", w.rate}, {"ci95_low", w.low}, {"ci95_high", w.high}};
    };
    auto rate = [&](std::int64_t k) { return rate_of(k, n); };
    Json m = {{"variant", cell.variant},
              {"scenario", cell.scenario.string()},
              {"policy", cell.policy.empty() ? "(scenario's)" : cell.policy},
              {"column", cell.column.name},
              {"sets", cell.column.sets},
              {"episodes", n},
              {"success", rate(s)},
              {"timeout", rate(t)},
              {"crash", rate(c)},
              {"exploration", mean_interval(explored, 0.0, 1.0)},
              {"exploration_reference", mean_interval(explored_reference, 0.0, 1.0)},
              {"camera_off_axis_deg", mean_interval(off_axis_deg, 0.0, 180.0)},
              {"camera_off_axis_share", mean_interval(off_axis_share, 0.0, 1.0)},
              // Where the crashes touched: had a frame shown that point (CrashView, docs/EVALUATION.md)?
              {"crash_contact",
               {{"located", crashes_viewed},
                {"seen", rate_of(crashes_seen, crashes_viewed)},
                {"last_seen_s", mean_interval(crash_last_seen_s, 0.0, 1e9)},
                {"off_axis_deg", mean_interval(crash_off_axis_deg, 0.0, 180.0)},
                {"off_travel_deg", mean_interval(crash_off_travel_deg, 0.0, 180.0)},
                {"own_map", {{"occupied", crash_own_map["occupied"]}, {"free", crash_own_map["free"]},
                             {"unknown", crash_own_map["unknown"]}}}}},
              {"time_to_goal_s", s > 0 ? Json(time_sum / static_cast<double>(s)) : Json(nullptr)},
              {"path_length_m", s > 0 ? Json(path_sum / static_cast<double>(s)) : Json(nullptr)},
              {"mean_return", n > 0 ? Json(ret_sum / static_cast<double>(n)) : Json(nullptr)}};
    metrics[key] = m;
    cells.push_back(m);
    if (!off_axis_deg.empty()) {
      std::string stem = cell.variant;
      std::replace(stem.begin(), stem.end(), '/', '-');
      write_histogram_png(hist, CameraAxisStats::kBinDeg, "angle between the optical axis and the velocity (deg)",
                          CameraAxisStats::kOffAxisDeg,
                          fmt::format("{}  {}: camera off the direction of flight", cell.variant, cell.column.caption),
                          o.out / "pictures" / fmt::format("{}_{}_camera_axis.png", stem, cell.column.name));
    }
  }
  Json summary = {{"seed", o.seed}, {"episodes_per_cell", o.episodes}, {"cells", cells}};
  std::ofstream(o.out / "summary.json") << summary.dump(2) << "\n";

  // table.md: rows = variants, column groups = the swept values (success, timeout, crash), then the
  // other columns such as mesh worlds (success, exploration), exploration at a row's last swept value last.
  std::vector<std::string> variants, swept, others;
  std::map<std::string, std::string> last_swept;  // per row
  for (const auto& c : o.cells) {
    if (std::find(variants.begin(), variants.end(), c.variant) == variants.end()) variants.push_back(c.variant);
    auto& list = c.column.swept ? swept : others;
    if (std::find(list.begin(), list.end(), c.column.name) == list.end()) list.push_back(c.column.name);
    if (c.column.swept) last_swept[c.variant] = c.column.name;
  }
  auto pct = [](const Json* m, const char* metric, const char* field) {
    if (m == nullptr) return std::string("-");
    const Json& x = m->at(metric).at(field);
    return x.is_number() ? fmt::format("{:.1f}%", 100.0 * x.get<double>()) : std::string("-");
  };
  auto find = [&](const std::string& v, const std::string& column) -> const Json* {
    const auto it = metrics.find(key_of(v, column));
    return it == metrics.end() ? nullptr : &it->second;
  };
  std::string head = "| " + o.column_label + " |", sub = "|---|", second = "| |";
  for (const auto& d : swept) {
    head += fmt::format(" {} | | |", d);
    sub += "---|---|---|";
    second += " Success | Timeout | Crash |";
  }
  for (const auto& w : others) {
    head += fmt::format(" {} | | |", w);
    sub += "---|---|---|";
    second += " Success | Exploration | Exploration, authors' |";
  }
  if (!swept.empty()) {
    const bool one_last = std::all_of(last_swept.begin(), last_swept.end(), [&](const auto& e) { return e.second == swept.back(); });
    head += " | | |";
    sub += "---|---|---|";
    second += fmt::format(" *Exploration* ({0}) | *Exploration, authors'* ({0}) | *Camera > 20 deg off* ({0}) |",
                          one_last ? swept.back() : "a row's last");
  }
  std::string table = head + "\n" + sub + "\n" + second + "\n";
  for (const auto& v : variants) {
    std::string line = "| " + v + " |";
    for (const auto& d : swept) {
      const Json* m = find(v, d);
      line += " " + pct(m, "success", "rate") + " | " + pct(m, "timeout", "rate") + " | " + pct(m, "crash", "rate") + " |";
    }
    for (const auto& w : others) {
      const Json* m = find(v, w);
      line += " " + pct(m, "success", "rate") + " | " + pct(m, "exploration", "mean") + " | " +
              pct(m, "exploration_reference", "mean") + " |";
    }
    if (!swept.empty()) {
      const auto last = last_swept.find(v);
      const Json* m = last == last_swept.end() ? nullptr : find(v, last->second);
      line += " " + pct(m, "exploration", "mean") + " | " + pct(m, "exploration_reference", "mean") + " | " +
              pct(m, "camera_off_axis_share", "mean") + " |";
    }
    table += line + "\n";
  }
  std::set<std::string> policies;
  for (const auto& c : o.cells) policies.insert(c.policy.empty() ? "each scenario's own" : c.policy);
  std::string plist;
  for (const auto& p : policies) plist += (plist.empty() ? "" : ", ") + p;
  table += fmt::format("\n{} episodes per cell, seed {}, policy {}. 95 % Wilson intervals of every rate are in summary.json.\n",
                       o.episodes, o.seed, plist);
  std::ofstream(o.out / "table.md") << table;
  return table;
}

}  // namespace apnav::eval
