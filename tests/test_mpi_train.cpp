// Data-parallel training over MPI: the ranks' update equals one process's on all their data, a
// killed 2-rank run resumes, and a rank that dies ends the job instead of hanging it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "process_support.hpp"
#include "test_support.hpp"

using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> lines_of(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// An empty 5-6 m corridor without maps: cheap episodes.
fs::path write_small_task(const apnav::test::TempDir& d) {
  return d.write("small_task.yaml",
                 "extends: " + std::string(APNAV_SOURCE_DIR) + "/configs/base.yaml\n"
                 "name: small_task\n"
                 "env: {episode_timeout_s: 8}\n"
                 "world: {plugin: apnav.world.corridor, num_obstacles: 0, lower_min: [0, 0, 0], lower_max: [0, 0, 0],\n"
                 "        upper_min: [5, 3, 2.5], upper_max: [6, 3.5, 3], ceiling: true}\n"
                 "mapping: ~\n"
                 "rewards: {info_gain: ~, proximity: ~}\n");
}

std::string train_args(const fs::path& scenario, const fs::path& run) {
  return " train " + scenario.string() + " --out " + run.string() +
         " -t mode=ppo -t num_envs=4 -t rollout=16 -t ppo.minibatches=2 -t ppo.epochs=1 -t checkpoint_every=1"
         " -t network.mlp=[32] -t network.gru=16 -t warm_start.iterations=0 -q";
}

/// `mpirun -np 2 apnav train ...` in the background (its own process group), output into `log`.
pid_t start_two_ranks(const std::string& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    const std::string cmd = "exec " + apnav::test::mpirun(2) + APNAV_CLI + args + " > " + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// Waits until metrics.csv has `rows` data rows or `pid` ends; false when it ended first.
bool wait_for_rows(const fs::path& run, std::size_t rows, pid_t pid) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (std::chrono::steady_clock::now() < deadline) {
    if (lines_of(run / "metrics.csv").size() >= rows + 1) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace

TEST(MpiTrain, TwoRanksHoldTheWeightsOfOneProcessGivenBothRanksData) {
  auto r = apnav::test::run_command(apnav::test::mpirun(2) + APNAV_MPI_LEARN_CHECK);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("between ranks 0\n"));
  EXPECT_THAT(r.output, HasSubstr("\nok\n"));
}

TEST(MpiTrain, ATwoRankRunKilledAndResumedContinues) {
  apnav::test::TempDir d;
  const auto scenario = write_small_task(d);
  const fs::path run = d.path() / "run";
  const pid_t pid = start_two_ranks(train_args(scenario, run), d.path() / "first.log");
  const bool got = wait_for_rows(run, 2, pid);
  kill(-pid, SIGKILL);  // mpirun and both ranks at once
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(got) << apnav::test::read_text((d.path() / "first.log").string());
  // One process cannot take over a 2-rank run's checkpoint: it says so.
  auto single = apnav::test::run_apnav(train_args(scenario, run) + " --resume --iterations 1");
  EXPECT_NE(single.exit_code, 0);
  EXPECT_THAT(single.output, HasSubstr("written by a run of 2 ranks, resumed with 1"));
  auto resumed = apnav::test::run_command(apnav::test::mpirun(2) + APNAV_CLI + train_args(scenario, run) +
                                          " --resume --iterations 2");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  const auto rows = lines_of(run / "metrics.csv");
  ASSERT_GE(rows.size(), 5u);
  // Iterations 1..n, each once, env steps growing by both ranks' rollouts (2 x 4 envs x 16 steps).
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto comma = rows[i].find(',');
    EXPECT_EQ(rows[i].substr(0, comma), std::to_string(i)) << rows[i];
    EXPECT_EQ(std::stoll(rows[i].substr(comma + 1)), static_cast<long long>(i) * 128) << rows[i];
  }
  EXPECT_THAT(resumed.output, HasSubstr("policy: " + (run / "policy.pt").string()));
}

TEST(MpiTrain, ARankThatDiesEndsTheJobWithAMessage) {
  apnav::test::TempDir d;
  const auto scenario = write_small_task(d);
  const fs::path run = d.path() / "run", log = d.path() / "job.log";
  const pid_t pid = start_two_ranks(train_args(scenario, run), log);
  ASSERT_TRUE(wait_for_rows(run, 1, pid)) << apnav::test::read_text(log.string());
  // Kill one rank (mpirun's child); the other waits in a collective for it unless the job ends.
  auto children = apnav::test::run_command("pgrep -P " + std::to_string(pid));
  ASSERT_EQ(children.exit_code, 0) << "no ranks under mpirun " << pid;
  const pid_t rank = std::stoi(children.output.substr(children.output.rfind('\n', children.output.size() - 2) + 1));
  kill(rank, SIGKILL);
  const int code = apnav::test::wait_for(pid, 120);
  kill(-pid, SIGKILL);  // whatever remains, should the job hang
  EXPECT_NE(code, -1) << "the job went on after a rank died";
  EXPECT_NE(code, 0);
  EXPECT_THAT(apnav::test::read_text(log.string()), HasSubstr("signal 9"));
}
