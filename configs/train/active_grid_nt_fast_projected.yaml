# The shipped recipe (active_grid_nt_fast_large_batch.yaml) with the maps' free space found by
# projection while training (free_space: projection in the local map and the ground truth; the hit
# voxels stay the rays'): no ray is walked (docs/MAPPING.md, docs/PERFORMANCE.md). Evaluations read
# the scenario's own maps (all rays walked).
#   apnav train configs/shipped/active_grid_nt_fast.yaml --set 'policy=~' --config configs/train/active_grid_nt_fast_projected.yaml --out runs/NAME
extends: active_grid_nt_fast_large_batch.yaml
scenario_overrides:
  - mapping.local_map.free_space=projection
  - mapping.ground_truth.free_space=projection
