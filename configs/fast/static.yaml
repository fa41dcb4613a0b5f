# Static in the fast training setup (fragments/fast_setup.yaml). Train it:
#   apnav train configs/fast/static.yaml --config configs/train/active_grid_nt_fast_large_batch.yaml --out runs/static
extends: [../variants/static.yaml, ../fragments/fast_setup.yaml]
name: static_fast
description: "Static, fast training setup (half-resolution camera)"
