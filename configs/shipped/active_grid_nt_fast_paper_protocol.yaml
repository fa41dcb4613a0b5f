# Active+Grid+n_t at its controls' budget: the policy shipped until 2026-12-25, trained exactly as
# the Static and Active+Grid controls were (`scripts/train_shipped.sh paper_protocol_floor`: 7.86 M
# env steps, the mean of snapshots 1280-1920; models/MANIFEST.md) under the paper's protocol. The
# README main job's headline pairs the three on the same episodes.
#   apnav eval --scenarios configs/shipped/static_fast_paper_protocol.yaml,configs/shipped/active_grid_fast_paper_protocol.yaml,configs/shipped/active_grid_nt_fast_paper_protocol.yaml --obstacles 30 --episodes 1000
extends: active_grid_nt_fast.yaml
name: active_grid_nt_fast_paper_protocol
description: "Active+Grid+n_t, fast training setup, at its controls' budget (7.86 M env steps)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_nt_fast_paper_protocol.pt
