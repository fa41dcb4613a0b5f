# The fast setup's recipe (active_grid_nt_fast.yaml) with the reference's minibatch of 2,048 samples
# (64 sequences x 32: 128 envs per iteration, 2 minibatches, 2 epochs) and the reference's channel
# counts in the grid encoder (8, 16, 16). The first fast run's success oscillated between 30 and 63 %
# over its RL iterations; larger minibatches lower the gradient noise, and the KL-adaptive learning
# rate makes up for the fewer SGD steps per sample. The smaller encoder and the larger minibatches
# also halve the learner's time (docs/PERFORMANCE.md).
# Train with the reference's success rule (`env.success_rule=at_timeout`: episodes run to the time-out
# and succeed if the robot is then within 1 m of the goal). Under the paper's rule (the episode ends on
# arrival) the reward's goal term (up to 10 per step near the goal) with the bootstrapped time-out
# value pays more for hovering just outside the 1 m than for arriving: in such a run the time-outs
# rose from 20 to 50 % while the return rose (docs/LEARNING.md). Evaluation keeps the paper's rule.
#   apnav train configs/shipped/active_grid_nt_fast.yaml --set 'policy=~' --set env.success_rule=at_timeout --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/train_agnt_fast_lb
extends: active_grid_nt_fast.yaml
num_envs: 128
env_steps: 8000000
network:
  grid_channels: [8, 16, 16]
ppo:
  minibatches: 2
