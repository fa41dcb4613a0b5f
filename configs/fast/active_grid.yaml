# Active+Grid in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/active_grid.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/active_grid
extends: [../variants/active_grid.yaml, ../fragments/fast_setup.yaml]
name: active_grid_fast
description: "Active+Grid, fast training setup (half-resolution camera)"
