# Training settings of the fast setup (configs/shipped/active_grid_nt_fast.yaml): the shipped
# recipe (DAgger warm start, then PPO) with 2 SGD epochs per rollout instead of 4.
extends: active_grid_nt.yaml
env_steps: 2200000
ppo:
  epochs: 2
