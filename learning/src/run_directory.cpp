#include "run_directory.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <sstream>
#include <utility>

#include "apnav/error.hpp"
#include "apnav/files.hpp"

namespace apnav::learning {
namespace fs = std::filesystem;
namespace {

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The first line where two texts differ, for messages.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(sa, la)), hb = static_cast<bool>(std::getline(sb, lb));
    if (!ha && !hb) return "";
    if (!ha || !hb || la != lb) return fmt::format("line {}: run has '{}', now '{}'", line, ha ? la : "", hb ? lb : "");
  }
}

}  // namespace

void RunDirectory::open(bool resume, const std::string& scenario_yaml, const std::string& train_yaml,
                        const Reresolve& reresolve) {
  const fs::path latest = latest_checkpoint();
  if (!comm_.is_root()) {
    comm_.barrier();
    if (resume && !fs::exists(latest))
      throw Error(fmt::format("{}: rank {} cannot see the checkpoint rank 0 resumes from: --out must be on a file system "
                              "every rank sees", latest.string(), comm_.rank()));
    return;
  }
  make_directories(root_);
  if (resume) {
    if (!fs::exists(latest)) throw Error(latest.string() + ": nothing to resume (no checkpoint yet)");
    for (const auto& [name, text] : {std::pair{"scenario.yaml", scenario_yaml}, std::pair{"train.yaml", train_yaml}}) {
      const auto saved = read_text(root_ / name);
      if (saved == text) continue;
      // Both read back by this build the same way (paths alike), so that only what the run would do
      // differently counts.
      std::string saved_now, text_now, why_not;
      if (reresolve) {
        try {
          saved_now = reresolve(name, saved);
          text_now = reresolve(name, text);
        } catch (const Error& e) {
          why_not = fmt::format("; read by this build the saved file does not load: {}", e.what());
        }
      }
      if (!reresolve || !why_not.empty() || saved_now != text_now)
        throw Error(fmt::format("{}: the run was started with other settings than now ({}{}); resume with the same "
                                "scenario and --set values, or start a new --out",
                                (root_ / name).string(),
                                reresolve && why_not.empty() ? first_difference(saved_now, text_now)
                                                             : first_difference(saved, text),
                                why_not));
      // The saved file stays as written: it records what the run was started with.
      std::cerr << fmt::format("apnav train: {}: the same settings as this build reads them (the files differ "
                               "only in form or by keys added since the run started, at their defaults; first: {}); "
                               "resuming\n",
                               (root_ / name).string(), first_difference(saved, text));
    }
  } else {
    if (fs::exists(latest)) throw Error(latest.string() + " exists: resume the run with --resume, or choose another --out");
    write_file_atomically(root_ / "scenario.yaml", scenario_yaml);
    write_file_atomically(root_ / "train.yaml", train_yaml);
  }
  comm_.barrier();
}

}  // namespace apnav::learning
