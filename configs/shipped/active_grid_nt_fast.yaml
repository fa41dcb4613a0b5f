# Active+Grid+n_t in the fast training setup (docs/LEARNING.md, docs/PERFORMANCE.md): the camera at
# half resolution (120 x 68, same 87 deg field of view), so its rays are as dense as the shipped
# setup's maps used (pixel stride 2 of 240 x 135); the robot's map integrates every ray, the
# ground-truth bookkeeping and the authors' map every 2nd (7.6 cm apart at 3 m, under the 0.1 m voxel;
# 12.7 cm at the authors' 5 m).
#   apnav eval --scenarios configs/shipped/active_grid_nt_fast.yaml --obstacles 0,10,20,30 --episodes 1000
extends: ../variants/active_grid_nt.yaml
name: active_grid_nt_fast
description: "Active+Grid+n_t, fast training setup (half-resolution camera)"
sensors:
  depth:
    width: 120
    height: 68
encoder:
  plugin: apnav.encoder.pooled_depth
mapping:
  local_map:
    pixel_stride: 1
  ground_truth:
    pixel_stride: 2
  reference_map:
    pixel_stride: 2
policy:
  plugin: apnav.policy.actor_critic
  model: ../../models/policy_active_grid_nt_fast_tuned.pt
