// apnav node policy|sim: the policy and the simulator as ROS 2-compatible DDS nodes (docs/DDS.md).
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "apnav/config/compose.hpp"
#include "apnav/config/yaml.hpp"
#include "apnav/error.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "cli.hpp"
#ifdef APNAV_WITH_DDS
#include "apnav/dds/nodes.hpp"
#endif

namespace apnav::cli {

#ifdef APNAV_WITH_DDS
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct NodeOpts {
  std::string scenario, config;
  std::vector<std::string> sets, node_sets;
  int domain = -1;
  bool print_settings = false;
};

void add_node_options(CLI::App* cmd, NodeOpts& o) {
  cmd->add_option("scenario", o.scenario, "scenario YAML file (the one the policy was trained in)")->required();
  cmd->add_option("--config", o.config, "node settings YAML (topics, rates, QoS, watchdog; docs/DDS.md)");
  cmd->add_option("-n,--node-set", o.node_sets, "override a node setting: KEY.PATH=VALUE (repeatable)");
  cmd->add_option("--set", o.sets, "override a scenario value: KEY.PATH=VALUE (repeatable)");
  cmd->add_option("--domain", o.domain, "DDS domain id (same as -n domain_id=N)")->check(CLI::Range(0, 232));
  cmd->add_flag("--print-settings", o.print_settings, "print the resolved node settings as YAML and exit");
}

/// The node settings from defaults, --config, -n and --domain; true when only printing them.
bool load_settings(const NodeOpts& o, dds::NodeSettings& s) {
  config::Node tree = o.config.empty() ? config::Node::map() : config::load_composed(o.config);
  for (const auto& kv : o.node_sets) config::apply_override(tree, kv, "-n");
  if (o.domain >= 0) config::apply_override(tree, "domain_id=" + std::to_string(o.domain), "--domain");
  config::Reader::parse(tree, s, "node");
  if (o.print_settings) std::cout << config::to_yaml(config::Writer::write(s));
  return o.print_settings;
}

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

}  // namespace
#endif

void add_node_command(CLI::App& app, const GlobalOptions& g) {
  auto* node = app.add_subcommand("node", "run the policy or the simulator as a ROS 2-compatible DDS node");
  node->require_subcommand(1);
#ifdef APNAV_WITH_DDS
  {
    auto* cmd = node->add_subcommand("policy", "fly a trained policy on ROS 2 topics (odometry, depth, joints, goal in; setpoints out)");
    auto o = std::make_shared<NodeOpts>();
    auto model = std::make_shared<std::string>();
    auto duration = std::make_shared<double>(0.0);
    add_node_options(cmd, *o);
    cmd->add_option("--model", *model, "policy file written by apnav train (default: the scenario's policy.model)");
    cmd->add_option("--duration", *duration, "stop after this many seconds (default: until SIGINT/SIGTERM)")
        ->check(CLI::Range(0.0, 1e9));
    cmd->callback([o, model, duration, &g] {
      dds::NodeSettings s;
      if (load_settings(*o, s)) return;
      auto registry = make_registry(g);
      std::vector<std::string> sets = o->sets;
      if (!model->empty()) {
        if (!std::filesystem::exists(*model)) throw Error("--model " + *model + ": no such file");
        sets.push_back("policy.plugin=apnav.policy.actor_critic");
        sets.push_back("policy.model=" + std::filesystem::absolute(*model).string());
      }
      Scenario scenario = Scenario::load(o->scenario, sets, *registry);
      if (scenario.spec().robot.empty()) throw ConfigError(o->scenario + ": robot: no robot URDF given");
      RobotModel robot = RobotModel::load(scenario.spec().robot);
      PluginPtr<Policy> own;
      Policy& policy = select_policy(scenario, *registry, "", own);
      dds::PolicyNode node(s, scenario, robot, policy);
      install_signal_handlers();
      std::cerr << fmt::format("apnav node policy: {} on domain {}{}, trigger {}, {} Hz; inputs {} {} {} {}\n",
                               policy.plugin_name(), s.domain_id, s.ros_namespace.empty() ? "" : " namespace " + s.ros_namespace,
                               s.policy.trigger, s.policy.rate_hz, s.topic(s.topics.odometry), s.topic(s.topics.depth),
                               s.topic(s.topics.camera_joint_states), s.topic(s.topics.goal));
      node.run(g_stop, *duration > 0 ? *duration : 1e300);
      const auto st = node.stats();
      auto line = [](const char* name, const dds::InputCounters& c) {
        return fmt::format("  {}: {} received, {} malformed, {} oversized, {} lost in transport\n", name, c.received, c.malformed,
                           c.oversized, c.lost);
      };
      std::cout << fmt::format("apnav node policy: {} commands from the policy, {} holds, {} new goals; longest step {:.1f} ms\n",
                               st.actions, st.holds, st.resets, 1e3 * st.max_step_s)
                << line("odometry", st.odometry) << line("depth", st.depth) << line("camera joints", st.joints)
                << line("goal", st.goal) << line("local map", st.local_map);
      if (!st.last_drop_reason.empty()) std::cout << "  last dropped: " << st.last_drop_reason << "\n";
    });
  }
  {
    auto* cmd = node->add_subcommand("sim", "simulate the robot behind the policy node's topics (lockstep or real time)");
    auto o = std::make_shared<NodeOpts>();
    struct SimOpts {
      std::int64_t episodes = 1;
      std::uint64_t first_episode = 0;
      std::string trajectory;
      bool lockstep = false, realtime = false;
      double duration = 0.0;
    };
    auto so = std::make_shared<SimOpts>();
    add_node_options(cmd, *o);
    cmd->add_option("--episodes", so->episodes, "episodes to fly, then exit")->check(CLI::Range(std::int64_t{1}, std::int64_t{100000000}));
    cmd->add_option("--first-episode", so->first_episode, "index of the first episode (episode k always has the same world)");
    cmd->add_option("--trajectory", so->trajectory, "write the state at every step to this CSV (apnav run --trajectory's format)");
    cmd->add_option("--duration", so->duration, "stop after this many seconds even if episodes remain (default: run them all)")
        ->check(CLI::PositiveNumber);
    auto* ls = cmd->add_flag("--lockstep", so->lockstep, "one control step per command (same as -n sim.mode=lockstep)");
    cmd->add_flag("--realtime", so->realtime, "a control step every control period of wall time (-n sim.mode=realtime)")->excludes(ls);
    cmd->callback([o, so, &g] {
      if (so->lockstep) o->node_sets.push_back("sim.mode=lockstep");
      if (so->realtime) o->node_sets.push_back("sim.mode=realtime");
      dds::NodeSettings s;
      if (load_settings(*o, s)) return;
      auto registry = make_registry(g);
      Scenario scenario = Scenario::load(o->scenario, o->sets, *registry);
      if (scenario.spec().robot.empty()) throw ConfigError(o->scenario + ": robot: no robot URDF given");
      RobotModel robot = RobotModel::load(scenario.spec().robot);
      std::ofstream traj;
      dds::SimNode::Options opts;
      opts.episodes = so->episodes;
      opts.first_episode = so->first_episode;
      if (!so->trajectory.empty()) {
        traj.open(so->trajectory);
        if (!traj) throw Error(so->trajectory + ": cannot write the trajectory file");
        opts.trajectory = &traj;
      }
      dds::SimNode node(s, scenario, robot, opts);
      node.on_episode = [](const EpisodeResult& r) {
        std::cout << fmt::format("episode {}: {} after {} steps ({:.1f} s), {:.2f} m from the goal\n", r.episode,
                                 outcome_name(r.outcome), r.steps, r.duration_s, r.final_goal_distance_m)
                  << std::flush;
      };
      install_signal_handlers();
      std::cerr << fmt::format("apnav node sim: '{}' on domain {}{}, {} mode, {} episode(s)\n", scenario.spec().name,
                               s.domain_id, s.ros_namespace.empty() ? "" : " namespace " + s.ros_namespace, s.sim.mode,
                               so->episodes);
      // --duration: the same stop flag a signal sets, raised by a timer.
      std::atomic<bool> finished{false};
      std::thread timer;
      if (so->duration > 0)
        timer = std::thread([&] {
          const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(so->duration);
          while (!finished && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
          if (!finished) g_stop = true;
        });
      const auto r = node.run(g_stop);
      finished = true;
      if (timer.joinable()) timer.join();
      if (traj.is_open() && !traj.flush())
        throw Error(so->trajectory + ": a write failed (disk full?); the trajectory file is incomplete");
      int success = 0;
      for (const auto& e : r.episodes) success += e.outcome == Outcome::kSuccess;
      std::cout << fmt::format("apnav node sim: {} episodes, {} successes, {} steps; command latency p50 {:.2f} ms, p99 {:.2f} ms "
                               "({} samples); {} resends, {} steps without a fresh command\n",
                               r.episodes.size(), success, r.steps, 1e3 * dds::percentile(r.latencies_s, 50),
                               1e3 * dds::percentile(r.latencies_s, 99), r.latencies_s.size(), r.resends, r.stale_commands);
    });
  }
#else
  (void)g;
  node->allow_extras();
  node->require_subcommand(0);
  node->callback([] { throw Error("this apnav was built without Cyclone DDS (install cyclonedds-dev cyclonedds-tools and rebuild)"); });
#endif
}

}  // namespace apnav::cli
