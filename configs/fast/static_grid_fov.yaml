# Static+Grid+FOV in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/static_grid_fov.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/static_grid_fov
extends: [../variants/static_grid_fov.yaml, ../fragments/fast_setup.yaml]
name: static_grid_fov_fast
description: "Static+Grid+FOV, fast training setup (half-resolution camera)"
