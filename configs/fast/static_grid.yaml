# Static+Grid in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/static_grid.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/static_grid
extends: [../variants/static_grid.yaml, ../fragments/fast_setup.yaml]
name: static_grid_fast
description: "Static+Grid, fast training setup (half-resolution camera)"
