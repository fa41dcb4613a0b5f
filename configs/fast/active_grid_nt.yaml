# Active+Grid+n_t in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/active_grid_nt.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/active_grid_nt
extends: [../variants/active_grid_nt.yaml, ../fragments/fast_setup.yaml]
name: active_grid_nt_fast
description: "Active+Grid+n_t, fast training setup (half-resolution camera)"
