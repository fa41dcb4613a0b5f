#include "apnav/stages.hpp"

#include <algorithm>

#include "apnav/scenario.hpp"

namespace apnav {

const std::vector<Stage>& stages() {
  using S = ScenarioSpec;
  static const std::vector<Stage> table = {
      {"world", "world", "apnav::WorldGenerator", "world plugin (generator or mesh)",
       "builds the environment: obstacles, bounds, start and goal", 0,
       "at an episode's start: the world, its bounds, the start and the goal", &S::world},
      {"dynamics", "dynamics", "apnav::Dynamics", "vehicle dynamics plugin",
       "integrates the vehicle's rigid-body state over the physics substeps", 4,
       "every physics substep: the vehicle's state under the wrench", &S::dynamics},
      {"controller", "controller", "apnav::Controller", "velocity controller plugin",
       "turns velocity and yaw-rate commands into a body wrench", 3,
       "every physics substep: the velocity command into a body wrench", &S::controller},
      {"camera_actuator", "actuator", "apnav::CameraActuator", "camera gimbal actuator plugin",
       "moves the camera gimbal toward its setpoints", 5, "after the physics: the gimbal toward its setpoints",
       &S::camera_actuator},
      {"sensors", "sensor", "apnav::Sensor", "named sensor plugins", "renders observations of the world (depth images)", 6,
       "then: the depth image from the new pose", nullptr, &S::sensors},
      {"mapping", "mapping", "apnav::Mapper", "named mapping plugins", "builds occupancy maps and exploration bookkeeping",
       7, "then: the maps from the image (the observed grid, the exploration measures)", nullptr, &S::mapping},
      {"rewards", "reward", "apnav::RewardTerm", "named reward-term plugins; the reward is their sum", "one term of the reward",
       8, "then: the step's reward, the sum of the terms (or an overriding term)", nullptr, &S::rewards},
      {"action_filters", "action_filter", "apnav::ActionFilter", "named action filters, applied in the order written",
       "transforms the policy's raw action before it is applied", 2,
       "the policy's action into setpoints, in the order written", nullptr, &S::action_filters},
      {"encoder", "encoder", "apnav::DepthEncoder", "depth encoder plugin: the latent part of the observation",
       "compresses depth images into the latent vector the policy observes", 9,
       "last: the depth latent of the next observation (all envs at once)", &S::encoder},
      {"policy", "policy", "apnav::Policy", "default policy plugin", "chooses actions from observations", 1,
       "every control step, first: the actions from the observation", &S::policy},
  };
  return table;
}

const Stage* find_stage(std::string_view key) {
  for (const Stage& s : stages())
    if (key == s.key) return &s;
  return nullptr;
}

std::string stage_table_markdown() {
  std::vector<const Stage*> by_step;
  for (const Stage& s : stages()) by_step.push_back(&s);
  std::stable_sort(by_step.begin(), by_step.end(), [](const Stage* a, const Stage* b) { return a->step < b->step; });
  std::string out = "| # | scenario key | kind | plugins | interface | runs |\n|---|---|---|---|---|---|\n";
  for (const Stage* s : by_step)
    out += "| " + std::to_string(s->step) + " | `" + s->key + "` | " + s->kind + " | " + (s->is_list() ? "a named list" : "one") +
           " | `" + s->interface + "` | " + s->when + " |\n";
  return out;
}

}  // namespace apnav
