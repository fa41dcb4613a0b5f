# Active+Grid+FOV in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/active_grid_fov.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/active_grid_fov
extends: [../variants/active_grid_fov.yaml, ../fragments/fast_setup.yaml]
name: active_grid_fov_fast
description: "Active+Grid+FOV, fast training setup (half-resolution camera)"
