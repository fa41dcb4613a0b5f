# The fast setup's recipe (active_grid_nt_fast.yaml) with the reference's minibatch of 2,048 samples
# (64 sequences x 32) instead of 512: 128 envs per iteration, 2 minibatches, 2 epochs. The first fast
# run's success oscillated between 30 and 63 % over its RL iterations; larger minibatches lower the
# gradient noise, and the KL-adaptive learning rate makes up for the fewer SGD steps per sample.
#   apnav train configs/shipped/active_grid_nt_fast.yaml --set 'policy=~' --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/train_agnt_fast_lb
extends: active_grid_nt_fast.yaml
num_envs: 128
env_steps: 6000000
ppo:
  minibatches: 2
