# The same scenario with the previous shipped policy (models/policy_active_grid_nt_fast_tuned.pt), trained
# for the reference's success rule (judged at the time limit) and fine-tuned in two stages
# (`scripts/train_shipped.sh tuned`, models/MANIFEST.md). On 1,000 episodes at 30 obstacles (seed 0) it
# succeeds in 73.5 % and crashes in 19.8 %, against the shipped policy's 77.1 / 10.0 % (docs/RESULTS.md).
#   apnav eval --scenarios configs/shipped/active_grid_nt_fast_tuned.yaml,configs/shipped/active_grid_nt_fast.yaml --obstacles 30
extends: active_grid_nt_fast.yaml
name: active_grid_nt_fast_tuned
description: "Active+Grid+n_t, fast training setup, the previous shipped policy (reference's success rule)"
policy:
  model: ../../models/policy_active_grid_nt_fast_tuned.pt
