# The fast setup's recipe (active_grid_nt_fast.yaml) with the reference's minibatch of 2,048 samples
# (64 sequences x 32: 128 envs per iteration, 2 minibatches, 2 epochs) and the reference's channel
# counts in the grid encoder (8, 16, 16). The first fast run's success oscillated between 30 and 63 %
# over its RL iterations; larger minibatches lower the gradient noise, and the KL-adaptive learning
# rate makes up for the fewer SGD steps per sample. The smaller encoder and the larger minibatches
# also halve the learner's time (docs/PERFORMANCE.md).
#   apnav train configs/shipped/active_grid_nt_fast.yaml --set 'policy=~' --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/train_agnt_fast_lb
extends: active_grid_nt_fast.yaml
num_envs: 128
env_steps: 8000000
network:
  grid_channels: [8, 16, 16]
ppo:
  minibatches: 2
