mode: ppo
env_steps: 20643840
num_envs: 64
rollout: 32
threads: 0
seed: 0
checkpoint_every: 2
stats_window: 100
network:
  grid_encoder: resnet3d
  grid_channels: [8, 16, 16]
  grid_blocks: 2
  grid_downsample: maxpool
  mlp: [256, 128, 64]
  gru: 64
  critic: shared
ppo:
  gamma: 0.98
  gae_lambda: 0.95
  clip_ratio: 0.2
  value_clip: 1.0
  value_loss_coeff: 2.0
  kl_loss_coeff: 0.1
  entropy_coeff: 0.0
  min_action_std: 0.25
  max_grad_norm: 1.0
  learning_rate: 1e-04
  lr_min: 1e-06
  lr_max: 0.00015
  kl_target: 0.016
  lr_schedule: kl_adaptive
  adam_eps: 1e-06
  epochs: 2
  minibatches: 2
  reward_scale: 0.1
  reward_clip: 1000.0
  normalize_returns: true
  value_bootstrap: true
  bootstrap: time_limit_and_arrival
warm_start:
  imitate: all
  expert_camera: ""
  learning_rate: 0.001
  epochs: 2
  replay: 8
  iterations: 60
  beta_start: 1.0
  beta_end: 0.1
  expert: apnav.policy.expert
  critic_iterations: 0
scenario_overrides: [mapping.local_map.free_space=projection, mapping.ground_truth.free_space=projection]
