# The Active+Grid control of the shipped policy (the active camera and the local grid, no n_t; the fast
# setup's Active+Grid variant, configs/fast/active_grid.yaml) with its policy, trained exactly as the
# shipped Active+Grid+n_t was (`scripts/train_shipped.sh paper_protocol_floor_projected_active_grid`:
# the same recipe, the paper's budget of 20.6 M env steps, the same snapshot mean; models/MANIFEST.md)
# under the paper's protocol.
#   apnav eval --scenarios configs/shipped/active_grid_fast_full_budget.yaml,configs/shipped/active_grid_nt_fast.yaml --obstacles 30 --episodes 1000
extends: ../fast/active_grid.yaml
name: active_grid_fast_full_budget
description: "Active+Grid (no n_t), fast training setup, trained as the shipped Active+Grid+n_t was (20.6 M env steps)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_fast_full_budget.pt
