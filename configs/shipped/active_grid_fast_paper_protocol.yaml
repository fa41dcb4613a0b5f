# The Active+Grid control of Active+Grid+n_t at 7.86 M env steps (the active camera and the local grid, no n_t; the fast
# setup's Active+Grid variant, configs/fast/active_grid.yaml) with its policy, trained exactly as the
# Active+Grid+n_t of its budget was (`scripts/train_shipped.sh paper_protocol_floor_active_grid`: the same
# recipe, budget and snapshot mean; models/MANIFEST.md) under the paper's protocol.
#   apnav eval --scenarios configs/shipped/static_fast_paper_protocol.yaml,configs/shipped/active_grid_fast_paper_protocol.yaml,configs/shipped/active_grid_nt_fast_paper_protocol.yaml --obstacles 30 --episodes 1000
extends: ../fast/active_grid.yaml
name: active_grid_fast_paper_protocol
description: "Active+Grid (no n_t), fast training setup, trained as Active+Grid+n_t at 7.86 M env steps was"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_fast_paper_protocol.pt
