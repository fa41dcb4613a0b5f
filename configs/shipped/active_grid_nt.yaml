# The shipped policy's scenario: Active+Grid+n_t with the trained Deep Collision Encoder and the
# trained actor-critic (models/MANIFEST.md). It is the scenario the policy was trained in: maps
# integrate every 2nd pixel (docs/MAPPING.md, ~2.5x cheaper, ~96 % voxel agreement).
#   apnav eval configs/shipped/active_grid_nt.yaml --obstacles 0,10,20,30 --episodes 1000
extends: ../variants/active_grid_nt.yaml
name: active_grid_nt_shipped
description: "Active+Grid+n_t, the shipped DCE and policy"
encoder:
  plugin: apnav.encoder.dce
  weights: ../../models/dce_cpu_v1.pt
mapping:
  local_map:
    pixel_stride: 2
  ground_truth:
    pixel_stride: 2
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_nt.pt
