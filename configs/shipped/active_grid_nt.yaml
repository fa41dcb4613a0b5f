# The shipped policy's scenario: Active+Grid+n_t with the trained actor-critic (models/MANIFEST.md).
# It is the scenario the policy was trained in: maps integrate every 2nd pixel (docs/MAPPING.md,
# ~2.5x cheaper, ~96 % voxel agreement), and the depth latent is the pooled nearest-depth code:
# with the shipped DCE (models/dce_cpu_v1.pt), whose reconstructions lose single obstacles, the
# imitating student flying alone crashed in 70 % of its episodes (docs/LEARNING.md).
#   apnav eval configs/shipped/active_grid_nt.yaml --obstacles 0,10,20,30 --episodes 1000
extends: ../variants/active_grid_nt.yaml
name: active_grid_nt_shipped
description: "Active+Grid+n_t, the shipped policy"
encoder:
  plugin: apnav.encoder.pooled_depth
mapping:
  local_map:
    pixel_stride: 2
  ground_truth:
    pixel_stride: 2
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_nt.pt
