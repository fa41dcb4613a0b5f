// apnav run: simulate a scenario with a policy for N control steps and report what happened.
#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <optional>

#include "apnav/error.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/pictures.hpp"
#include "apnav/plugin/policy.hpp"
#include "apnav/robot_model.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/vec_env.hpp"
#include "cli.hpp"

namespace apnav::cli {

void add_run_command(CLI::App& app, const GlobalOptions& g) {
  auto* cmd = app.add_subcommand("run", "simulate a scenario with a policy and report what happened");
  struct Opts {
    std::string scenario;
    std::string policy;
    std::vector<std::string> sets;
    int steps = 100;
    int envs = 0;
    int threads = -1;
    std::int64_t episodes = -1;
    std::string out;
    std::string trajectory;
    std::string video;
    int video_env = 0;
    std::string frames_dir;
    std::vector<int> frame_steps = {0, 10, 20, 50};
    std::vector<int> frame_envs = {0};
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("scenario", o->scenario, "scenario YAML file")->required();
  cmd->add_option("--policy", o->policy,
                  "policy plugin: hover, random or any policy plugin name (default: the scenario's policy)");
  auto* steps_opt = cmd->add_option("--steps", o->steps,
                                    "control steps to simulate (default 100; with --episodes: until they are done)")
                       ->check(CLI::Range(1, 100000000));
  cmd->add_option("--envs", o->envs, "number of environments (default: env.num_envs)")->check(CLI::Range(1, 65536));
  cmd->add_option("--threads", o->threads, "worker threads (default: env.threads; never more than the cores)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--episodes", o->episodes, "stop after this many episodes (episode k always has the same world)")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{100000000}));
  cmd->add_option("--set", o->sets, "override a scenario value: KEY.PATH=VALUE (repeatable)");
  cmd->add_option("--out", o->out, "run directory for the resolved scenario (default: runs/run_<scenario name>)");
  cmd->add_option("--trajectory", o->trajectory, "write every env's state at every step to this CSV file");
  cmd->add_option("--video", o->video,
                  "render env --video-env's episodes to this MPEG-4 file at the control rate: the top-down view with the "
                  "camera's field of view and the observed voxels, the depth image and the local grid");
  cmd->add_option("--video-env", o->video_env, "the environment --video renders (default 0)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--save-frames", o->frames_dir,
                  "write depth image, local-grid slices and top-down map PNGs at the --frame-steps into this directory");
  cmd->add_option("--frame-steps", o->frame_steps, "control steps whose frames --save-frames writes (after the step)")
      ->delimiter(',');
  cmd->add_option("--frame-envs", o->frame_envs, "environments whose frames --save-frames writes")->delimiter(',');
  cmd->callback([o, steps_opt, &g] {
    auto registry = make_registry(g);
    Scenario scenario = Scenario::load(o->scenario, o->sets, *registry);
    if (scenario.spec().robot.empty()) throw ConfigError(o->scenario + ": robot: no robot URDF given");
    RobotModel robot = RobotModel::load(scenario.spec().robot);

    PluginPtr<Policy> own_policy;
    Policy* policy = &select_policy(scenario, *registry, o->policy, own_policy);

    const std::string out_dir = o->out.empty() ? "runs/run_" + scenario.spec().name : o->out;
    scenario.save_resolved(std::filesystem::path(out_dir) / "scenario.resolved.yaml");

    std::ofstream traj;
    std::optional<TrajectoryWriter> trajectory;
    if (!o->trajectory.empty()) {
      traj.open(o->trajectory);
      if (!traj) throw Error(o->trajectory + ": cannot write the trajectory file");
      trajectory.emplace(traj, o->trajectory);
    }
    VecEnv::Options opts;
    opts.num_envs = o->envs;
    opts.threads = o->threads;
    opts.episode_limit = o->episodes;
    // --episodes alone runs until they are done; with --steps too, the steps may end it first (said below).
    const bool steps_given = steps_opt->count() > 0;
    if (o->episodes > 0 && !steps_given) o->steps = 100000000;
    if (trajectory) trajectory->attach(opts);
    VecEnv env(scenario, robot, opts);
    const int n = env.num_envs();
    policy->configure(n);
    for (int i = 0; i < n; ++i) policy->reset(i, env.policy_seed(i));

    std::vector<float> actions(static_cast<std::size_t>(n) * kActionDim, 0.0f);
    int counts[4] = {0, 0, 0, 0};
    double sum_return = 0, sum_explored = 0, sum_explored_reference = 0;
    CameraAxisStats camera;  // every finished episode's steps together
    int crashes_located = 0, crashes_seen = 0, crashes_in_map = 0;  // CrashView of the finished crashes
    double sum_last_seen = 0.0;
    std::vector<double> sum_terms(env.reward_terms().size(), 0.0);
    double sum_len = 0, sum_path = 0;
    int episodes = 0;
    int pictures = 0;
    auto save_frames = [&](int step) {
      if (o->frames_dir.empty()) return;
      if (std::find(o->frame_steps.begin(), o->frame_steps.end(), step) == o->frame_steps.end()) return;
      for (int i : o->frame_envs) {
        if (i < 0 || i >= n) throw Error("--frame-envs: env " + std::to_string(i) + " does not exist (0.." + std::to_string(n - 1) + ")");
        const Env& e = env.env(i);
        const std::filesystem::path base = std::filesystem::path(o->frames_dir) / fmt::format("env{}_step{:04d}", i, step);
        if (!e.perception.depth.metres.empty()) {
          write_depth_png(e.perception.depth, base.string() + "_depth.png");
          ++pictures;
        }
        if (e.perception.has_local_grid) {
          write_grid_png(e.perception.local_grid, base.string() + "_grid.png");
          ++pictures;
        }
        if (e.perception.own_map != nullptr) {
          write_topdown_png(*e.perception.own_map, e.world, e.vehicle, e.perception.depth.optical_axis_heading(),
                            e.layout.goal, base.string() + "_map.png");
          ++pictures;
        }
      }
    };
    if (!o->frames_dir.empty() && env.env(0).perception.depth.metres.empty())
      throw ConfigError(o->scenario + ": --save-frames needs a sensor (e.g. apnav.sensor.depth_camera) in the scenario");
    std::optional<EpisodeVideo> video;
    std::vector<TrajectorySample> video_path;
    std::uint64_t video_episode = ~std::uint64_t{0};
    if (!o->video.empty()) {
      if (o->video_env >= n) throw Error("--video-env: env " + std::to_string(o->video_env) + " does not exist (0.." + std::to_string(n - 1) + ")");
      if (env.env(0).perception.depth.metres.empty())
        throw ConfigError(o->scenario + ": --video needs a sensor (e.g. apnav.sensor.depth_camera) in the scenario");
      video.emplace(o->video, 1.0 / env.control_dt());
    }
    // One frame per control step of the chosen env; its trajectory starts again with each episode.
    auto record_video = [&] {
      const Env& e = env.env(o->video_env);
      if (!e.active) return;
      if (e.episode != video_episode) video_path.clear(), video_episode = e.episode;
      video_path.push_back({e.vehicle.position, e.perception.depth.optical_axis_heading()});
      video->add(e.world, e.layout, e.perception, video_path, scenario.spec().env.success_radius,
                 fmt::format("{}  episode {}  step {}", scenario.spec().name, e.episode, e.step));
    };
    if (video) record_video();
    const auto t0 = std::chrono::steady_clock::now();
    int steps_done = 0;
    for (int s = 0; s < o->steps && !env.all_done(); ++s, ++steps_done) {
      policy->act(env.observations(), actions);
      env.step(actions);
      save_frames(s);
      for (const auto& r : env.finished()) {
        ++counts[static_cast<int>(r.outcome)];
        ++episodes;
        sum_len += r.duration_s;
        sum_path += r.path_length_m;
        sum_return += r.episode_return;
        sum_explored += r.explored_fraction;
        sum_explored_reference += r.explored_fraction_reference;
        camera.merge(r.camera);
        if (r.crash_view.located) {
          ++crashes_located;
          crashes_seen += r.crash_view.seen() ? 1 : 0;
          sum_last_seen += r.crash_view.seen() ? r.crash_view.last_seen_s : 0.0;
          crashes_in_map += r.crash_view.own_map_state == LocalGrid::kOccupied ? 1 : 0;
        }
        for (std::size_t k = 0; k < sum_terms.size(); ++k) sum_terms[k] += r.term_sums[k];
        policy->reset(r.env, env.policy_seed(r.env));
      }
      if (trajectory) trajectory->write_step(env);
      if (video) record_video();
    }
    if (trajectory) trajectory->finish();
    if (video) video->close();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double env_steps = static_cast<double>(steps_done) * n;
    std::cout << fmt::format("scenario '{}': robot '{}' ({:.3g} kg), world {}, policy {}\n", scenario.spec().name,
                             robot.name(), robot.mass(), scenario.find("world")->plugin_name(), policy->plugin_name());
    std::cout << fmt::format("{} envs x {} control steps ({:.0f} Hz control, {} physics substeps), {} thread(s)\n", n,
                             steps_done, 1.0 / env.control_dt(), env.substeps(), env.threads());
    std::cout << fmt::format("episodes finished: {}  success {}  crash {}  timeout {}\n", episodes,
                             counts[static_cast<int>(Outcome::kSuccess)], counts[static_cast<int>(Outcome::kCrash)],
                             counts[static_cast<int>(Outcome::kTimeout)]);
    if (o->episodes > 0 && episodes < o->episodes)
      std::cout << fmt::format("stopped by --steps {} after {} of the {} episodes asked for (raise --steps, or leave "
                               "it out to run until they are done)\n",
                               o->steps, episodes, o->episodes);
    if (episodes > 0) {
      std::cout << fmt::format("rates: success {:.1f} %  crash {:.1f} %  timeout {:.1f} %\n",
                               100.0 * counts[static_cast<int>(Outcome::kSuccess)] / episodes,
                               100.0 * counts[static_cast<int>(Outcome::kCrash)] / episodes,
                               100.0 * counts[static_cast<int>(Outcome::kTimeout)] / episodes);
      std::cout << fmt::format("mean episode length {:.2f} s, mean path length {:.2f} m, mean return {:.2f}, mean explored {:.1f} %\n",
                               sum_len / episodes, sum_path / episodes, sum_return / episodes, 100.0 * sum_explored / episodes);
      std::cout << fmt::format("mean explored (the authors' measure) {:.1f} %; camera {:.1f} deg off the direction of "
                               "flight on average, more than 20 deg in {:.1f} % of the steps\n",
                               100.0 * sum_explored_reference / episodes, camera.mean_deg(), 100.0 * camera.off_axis_share());
      std::string terms;
      for (std::size_t k = 0; k < sum_terms.size(); ++k)
        terms += fmt::format("  {} {:.3f}", env.reward_terms()[k], sum_terms[k] / episodes);
      if (!terms.empty()) std::cout << "mean episode sum per reward term:" << terms << "\n";
      if (crashes_located > 0)
        std::cout << fmt::format("crashes: {} whose contact a frame had shown (last a mean {:.2f} s before it), {} held "
                                 "occupied by the robot's own map, of {} located (docs/EVALUATION.md)\n",
                                 crashes_seen, crashes_seen > 0 ? sum_last_seen / crashes_seen : 0.0, crashes_in_map,
                                 crashes_located);
    }
    std::cout << fmt::format("wall time {:.3f} s: {:.0f} env steps/s\n", wall, env_steps / std::max(wall, 1e-9));
    std::cout << fmt::format("resolved scenario: {}/scenario.resolved.yaml\n", out_dir);
    if (pictures > 0) std::cout << fmt::format("wrote {} pictures to {}\n", pictures, o->frames_dir);
  });
}

}  // namespace apnav::cli
