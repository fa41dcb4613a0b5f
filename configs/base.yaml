# The base scenario: the paper's task in the paper's evaluation corridor (30 obstacles, open top).
# Variants overlay this file with `extends: base.yaml` and change only what differs.
name: base
description: quadrotor with a pan-tilt camera in a 10-12 m corridor with 30 random obstacles
seed: 0
robot: ../robots/apnav_quadrotor.urdf

env:
  num_envs: 16
  threads: 0
  control_rate_hz: 10
  physics_substeps: 10
  episode_timeout_s: 10

world:
  plugin: apnav.world.corridor
  num_obstacles: 30
  ceiling: false

dynamics:
  plugin: apnav.dynamics.quadrotor

controller:
  plugin: apnav.controller.lee_velocity

action_filters:
  scale:
    plugin: apnav.action_filter.scale
  fov:
    plugin: apnav.action_filter.fov
    enabled: false

policy:
  plugin: apnav.policy.hover

camera_actuator:
  plugin: apnav.actuator.servo

sensors:
  depth:
    plugin: apnav.sensor.depth_camera

mapping:
  local_map:
    plugin: apnav.mapping.local_map
  ground_truth:
    plugin: apnav.mapping.ground_truth
  # The authors' map over their fixed box: their exploration measure beside apnav's (docs/EVALUATION.md).
  reference_map:
    plugin: apnav.mapping.reference_map

# The paper's reward R = r_t + l_t + n_t + p_t, plus the crash penalty. n_t is off by default (the
# paper: "not used unless explicitly stated"); the +n_t variant switches it on.
rewards:
  progress:
    plugin: apnav.reward.progress
  smoothness:
    plugin: apnav.reward.smoothness
  proximity:
    plugin: apnav.reward.proximity
  info_gain:
    plugin: apnav.reward.info_gain
    enabled: false
  collision:
    plugin: apnav.reward.collision

encoder:
  plugin: apnav.encoder.pooled_depth

# The vector observation plus (in the +Grid variants) the local grid.
observation:
  grid: false
