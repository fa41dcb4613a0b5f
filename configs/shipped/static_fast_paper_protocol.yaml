# The Static control of Active+Grid+n_t at 7.86 M env steps (camera fixed on the body, no grid, no n_t; the fast setup's
# Static variant, configs/fast/static.yaml) with its policy, trained exactly as the
# Active+Grid+n_t of its budget was (`scripts/train_shipped.sh paper_protocol_floor_static`: the same recipe, budget
# and snapshot mean; models/MANIFEST.md) under the paper's protocol: the README main job's headline
# pairs the three on the same episodes.
#   apnav eval --scenarios configs/shipped/static_fast_paper_protocol.yaml,configs/shipped/active_grid_nt_fast_paper_protocol.yaml --obstacles 30 --episodes 1000
extends: ../fast/static.yaml
name: static_fast_paper_protocol
description: "Static (camera fixed, no grid), fast training setup, trained as Active+Grid+n_t at 7.86 M env steps was"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_static_fast_paper_protocol.pt
