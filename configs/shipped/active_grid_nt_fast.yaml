# Active+Grid+n_t in the fast training setup (fragments/fast_setup.yaml: the camera at 120 x 68, the
# pooled depth code) under the paper's protocol (base.yaml's 10 s episode, success on arrival) with
# the shipped policy, trained under that protocol from nothing to the paper's budget (20.6 M env
# steps; models/MANIFEST.md, `scripts/train_shipped.sh paper_protocol_floor_projected`): the README's
# main job.
#   apnav eval --scenarios configs/shipped/active_grid_nt_fast.yaml --obstacles 0,10,20,30 --episodes 1000
extends: [../variants/active_grid_nt.yaml, ../fragments/fast_setup.yaml]
name: active_grid_nt_fast
description: "Active+Grid+n_t, fast training setup (half-resolution camera)"
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_nt_fast_paper_protocol_full_budget.pt
