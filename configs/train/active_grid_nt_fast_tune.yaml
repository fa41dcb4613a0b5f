# The shipped policy's second stage (docs/LEARNING.md): RL from a first stage's checkpoint
# (`apnav train --init`) with the learning rate capped at 1.5e-4. In the first stage (the large-batch
# recipe) the KL-adaptive rule kept the rate at 3-8e-4 and the success windows stayed near 60 %;
# from its iteration 295 with this cap (the rate then sat at the cap, KL 0.003-0.005) they rose to
# about 70 %. Train with `--set env.success_rule=at_timeout --set rewards.proximity.form=reference`,
# as the first stage (scripts/train_shipped.sh).
extends: active_grid_nt_fast_large_batch.yaml
warm_start:
  iterations: 0
ppo:
  lr_max: 1.5e-4
