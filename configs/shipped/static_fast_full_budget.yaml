# The Static control of the shipped policy (camera fixed on the body, no grid, no n_t; the fast setup's
# Static variant, configs/fast/static.yaml) with its policy, trained exactly as the shipped
# Active+Grid+n_t was (`scripts/train_shipped.sh paper_protocol_floor_projected_static`: the same recipe,
# the paper's budget of 20.6 M env steps, the same snapshot mean; models/MANIFEST.md) under the paper's
# protocol.
#   apnav eval --scenarios configs/shipped/static_fast_full_budget.yaml,configs/shipped/active_grid_fast_full_budget.yaml,configs/shipped/active_grid_nt_fast.yaml --obstacles 30 --episodes 1000
extends: ../fast/static.yaml
name: static_fast_full_budget
description: "Static (camera fixed, no grid), fast training setup, trained as the shipped Active+Grid+n_t was (20.6 M env steps)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_static_fast_full_budget.pt
