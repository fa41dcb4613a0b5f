# The shipped recipe (active_grid_nt_fast_large_batch.yaml) with lighter maps while training: free
# space walked along one ray per endpoint voxel in the local map and the ground truth (docs/MAPPING.md).
# Measured: 1,024 -> 1,339 env steps/s end to end, 1,410 with two ranks (docs/PERFORMANCE.md); the
# Table I recipe trained with it learned within the spread of its three seeds, and this recipe's
# first stage within 3 points of all rays' windows at the same commit (docs/LEARNING.md).
# Evaluations read the scenario's own maps (all rays).
#   apnav train configs/shipped/active_grid_nt_fast.yaml --set 'policy=~' --config configs/train/active_grid_nt_fast_one_ray_per_voxel.yaml --out runs/NAME
extends: active_grid_nt_fast_large_batch.yaml
scenario_overrides:
  - mapping.local_map.one_ray_per_endpoint_voxel=true
  - mapping.ground_truth.one_ray_per_endpoint_voxel=true
