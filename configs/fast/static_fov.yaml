# Static+FOV in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/static_fov.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/static_fov
extends: [../variants/static_fov.yaml, ../fragments/fast_setup.yaml]
name: static_fov_fast
description: "Static+FOV, fast training setup (half-resolution camera)"
