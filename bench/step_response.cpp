// Measures the closed-loop response of the default quadrotor + Lee velocity controller (nominal
// gains, no disturbance): 63 % rise times of velocity steps and of a yaw-rate step. The figures in
// docs/DYNAMICS.md come from this program: build/bin/step_response
#include <cmath>
#include <cstdio>
#include <functional>

#include "apnav/config/yaml.hpp"
#include "apnav/plugin/registry.hpp"
#include "apnav/plugin/sim_plugins.hpp"
#include "apnav/robot_model.hpp"

int main() {
  apnav::PluginRegistry reg(apnav::PluginRegistry::default_search_path());
  const apnav::RobotModel robot = apnav::RobotModel::load(APNAV_SOURCE_DIR "/robots/apnav_quadrotor.urdf");
  auto dyn = reg.create_as<apnav::Dynamics>(
      "apnav.dynamics.quadrotor",
      apnav::config::parse_yaml("disturbance: {distribution: none}\ninitial_velocity: 0\ninitial_body_rates: 0\n", "cfg"),
      "dynamics");
  auto ctl = reg.create_as<apnav::Controller>("apnav.controller.lee_velocity",
                                              apnav::config::parse_yaml("randomization: 0\n", "cfg"), "controller");
  dyn->bind(robot);
  ctl->bind(robot);
  auto rise = [&](const apnav::Command& c, const std::function<double(const apnav::VehicleState&)>& y, double target) {
    auto ds = dyn->make_state();
    auto cs = ctl->make_state();
    apnav::Rng rng(1);
    apnav::VehicleState v;
    dyn->reset(*ds, v, rng);
    ctl->reset(*cs, rng);
    for (int i = 1; i <= 1000; ++i) {
      dyn->step(*ds, v, ctl->compute(*cs, v, c), 0.01, rng);
      if (y(v) >= (1.0 - std::exp(-1.0)) * target) return 0.01 * i;
    }
    return -1.0;
  };
  apnav::Command vx, vz, yaw;
  vx.velocity = apnav::Vec3(1, 0, 0);
  vz.velocity = apnav::Vec3(0, 0, 0.5);
  yaw.yaw_rate = 0.5;
  std::printf("robot %s, mass %.3f kg, physics dt 0.01 s\n", robot.name().c_str(), robot.mass());
  std::printf("vx step 1 m/s:     63%% rise %.2f s (velocity loop alone: 1/k_vel,x = %.2f s)\n",
              rise(vx, [](const auto& v) { return v.velocity.x(); }, 1.0), 1.0 / 3.0);
  std::printf("vz step 0.5 m/s:   63%% rise %.2f s (velocity loop alone: 1/k_vel,z = %.2f s)\n",
              rise(vz, [](const auto& v) { return v.velocity.z(); }, 0.5), 1.0 / 1.5);
  std::printf("yaw-rate 0.5 rad/s: 63%% rise %.2f s\n", rise(yaw, [](const auto& v) { return v.body_rates.z(); }, 0.5));
  return 0;
}
