# Training settings of the shipped policy (docs/LEARNING.md, models/MANIFEST.md):
#   apnav train configs/shipped/active_grid_nt.yaml --set 'policy=~' --config configs/train/active_grid_nt.yaml --out runs/train_agnt
# Everything not written here is the built-in default (the reference's APPO hyperparameters).
# PPO: on 2 cores it is faster than APPO (bench_train, docs/PERFORMANCE.md).
mode: ppo
num_envs: 64
rollout: 32
env_steps: 1100000
checkpoint_every: 2
# Imitation of the privileged expert first (DAgger: the share of expert-executed steps falls from
# 1 to 0.1 over the warm-start iterations; the last 8 rollouts are trained on again), then RL from
# the imitating policy.
warm_start:
  iterations: 60
  beta_start: 1.0
  beta_end: 0.1
  replay: 8
