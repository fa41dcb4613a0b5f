name: active_grid_nt
description: "Active+Grid+n_t: the paper's method, with the information-gain reward"
seed: 0
robot: robots/apnav_quadrotor.urdf
env:
  success_radius: 1.0
  success_rule: reach
  num_envs: 16
  threads: 0
  control_rate_hz: 10.0
  physics_substeps: 10
  episode_timeout_s: 10.0
world:
  plugin: apnav.world.corridor
  enabled: true
  lower_min: [-6.0, -4.0, -3.0]
  lower_max: [-5.0, -2.5, -2.0]
  upper_min: [5.0, 2.5, 2.0]
  upper_max: [6.0, 4.0, 3.0]
  ceiling: false
  wall_thickness: 0.2
  wall_size: 20.0
  num_obstacles: 30
  obstacle_shapes:
    - [0.1, 0.5, 0.5]
    - [0.1, 1.0, 1.0]
    - [0.1, 0.1, 2.0]
    - [0.4, 0.4, 0.4]
  obstacle_region:
    min: [0.3, 0.05, 0.05]
    max: [0.8, 0.9, 0.9]
  num_panels: 0
  panel_size: [0.1, 1.2, 3.0]
  panel_region:
    min: [0.3, 0.05, 0.05]
    max: [0.8, 0.95, 0.95]
  panel_max_yaw: 1.0471975511965976
  start_region:
    min: [0.1, 0.15, 0.15]
    max: [0.2, 0.85, 0.85]
  start_yaw: [-1.5707963267948966, 1.5707963267948966]
  goal_region:
    min: [0.9, 0.1, 0.1]
    max: [0.94, 0.9, 0.9]
  start_clearance: 0.0
dynamics:
  plugin: apnav.dynamics.quadrotor
  enabled: true
  rotor_links: [rotor_0, rotor_1, rotor_2, rotor_3]
  rotor_spin: [1, -1, 1, -1]
  torque_coefficient: 0.07
  thrust_min: 0.1
  thrust_max: 10.0
  motor_time_constant_up: [0.05, 0.08]
  motor_time_constant_down: 0.005
  initial_motor_thrust: hover
  linear_drag: [0.0, 0.0, 0.0]
  quadratic_drag: [0.0, 0.0, 0.0]
  angular_drag: [0.0, 0.0, 0.0]
  initial_velocity: 0.2
  initial_body_rates: 0.2
  disturbance:
    distribution: gaussian
    probability: 0.05
    force: 5.0
    torque: 0.03
controller:
  plugin: apnav.controller.lee_velocity
  enabled: true
  k_vel: [3.0, 3.0, 1.5]
  k_rot: [1.725, 1.725, 0.325]
  k_angvel: [0.45, 0.45, 0.0825]
  randomization: 0.12
  max_yaw_rate: 1.0471975511965976
  gyroscopic_feedforward: true
camera_actuator:
  plugin: apnav.actuator.servo
  enabled: true
  mode: active
  pitch_joint: camera_pitch_joint
  yaw_joint: camera_yaw_joint
  time_constant: [0.2, 0.3]
  rise_time: ~
  rate_limit: 2.0943951023931953
  initial_angle_noise_deg: 5.0
  static_pitch: 0.0
  static_yaw: 0.0
sensors:
  depth:
    plugin: apnav.sensor.depth_camera
    enabled: true
    width: 240
    height: 135
    hfov_deg: 87.0
    min_range: 0.2
    max_range: 10.0
    optical_frame: camera_optical_frame
    pitch_joint: camera_pitch_joint
    yaw_joint: camera_yaw_joint
    mount_position_noise: 0.05
    mount_rotation_noise_deg: 5.0
    noise: true
    noise_model:
      sigma_constant: 0.0
      sigma_linear: 0.0
      sigma_quadratic: 0.001425
      dropout: 0.01
mapping:
  local_map:
    plugin: apnav.mapping.local_map
    enabled: true
    resolution: 0.1
    max_range: 3.0
    merge_run: 8
    pixel_stride: 1
    one_ray_per_endpoint_voxel: false
    free_space: projection
    grid_frame: vehicle
    region_log2: 6
    odometry_drift:
      position_walk: 0.002
      yaw_walk: 0.001
  ground_truth:
    plugin: apnav.mapping.ground_truth
    enabled: true
    resolution: 0.1
    max_range: 3.0
    merge_run: 8
    pixel_stride: 1
    one_ray_per_endpoint_voxel: false
    free_space: projection
  reference_map:
    plugin: apnav.mapping.reference_map
    enabled: true
    box_min: [-6.0, -4.0, -3.0]
    box_max: [6.0, 4.0, 3.0]
    points: [121, 81, 61]
    box: auto
    spacing: 0.1
    free_range: 5.0
    hit_range: 10.0
    no_hit_distance: 1000.0
    samples: 101
    pixel_stride: 1
rewards:
  progress:
    plugin: apnav.reward.progress
    enabled: true
    form: paper
    lambda_d: 10.0
    lambda_e: 10.0
    alpha: 1.0
    approach_weight: 10.0
    recede_weight: 20.0
    gaussians:
      - magnitude: 5.0
        exponent: 1.0
      - magnitude: 5.0
        exponent: 5.0
  smoothness:
    plugin: apnav.reward.smoothness
    enabled: true
    form: paper
    lambda_a: [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]
    weight: 0.01
    magnitude: 0.25
    exponent: 5.0
  proximity:
    plugin: apnav.reward.proximity
    enabled: true
    form: reference
    d_coll: 0.4
    resolution: 0.1
    lambda_p: 0.0038910505836575876
    half_cube: 3
    override_base: -1.0
  info_gain:
    plugin: apnav.reward.info_gain
    enabled: true
    form: paper
    map: ground_truth
    lambda_g: 0.00016726295911591492
    scale: 100.0
  collision:
    plugin: apnav.reward.collision
    enabled: true
    form: paper
    crash_penalty: -100.0
    success_bonus: 0.0
action_filters:
  scale:
    plugin: apnav.action_filter.scale
    enabled: true
    max_speed: 1.0
    max_yaw_rate: 1.0
    camera: true
    camera_pitch_joint: camera_pitch_joint
    camera_yaw_joint: camera_yaw_joint
  fov:
    plugin: apnav.action_filter.fov
    enabled: false
    hfov_deg: 87.0
    vfov_deg: 56.2
    margin_deg: 0.0
encoder:
  plugin: apnav.encoder.dce
  enabled: true
  weights: /work/main/models/dce_paper_v1.pt
  latent: mean
  seed: 0
  threads: 0
  precision: int8
observation:
  grid: true
  position_noise: 0.1
  velocity_noise: 0.05
  attitude_noise: 0.0
