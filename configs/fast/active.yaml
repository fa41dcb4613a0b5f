# Active in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/active.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/active
extends: [../variants/active.yaml, ../fragments/fast_setup.yaml]
name: active_fast
description: "Active, fast training setup (half-resolution camera)"
