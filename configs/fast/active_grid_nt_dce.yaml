# Active+Grid+n_t with the paper's depth input (issue 22 item 3): the Deep Collision Encoder's 64-D
# latent (models/dce_cpu_v1.pt, docs/DCE.md) instead of the pooled depth code. The DCE was trained on
# the base camera's 240 x 135 images, so the camera keeps that size; the maps integrate every 2nd
# pixel and the bookkeeping every 4th, so they cast as many rays as the fast setup's 120 x 68.
#   scripts/table1.sh active_grid_nt_dce
extends: [../variants/active_grid_nt.yaml, ../fragments/fast_setup.yaml]
name: active_grid_nt_dce
description: "Active+Grid+n_t, the DCE latent as the depth input (the paper's pipeline), fast maps"
sensors:
  depth:
    width: 240
    height: 135
encoder:
  plugin: apnav.encoder.dce
  weights: ../../models/dce_cpu_v1.pt
mapping:
  local_map:
    pixel_stride: 2
  ground_truth:
    pixel_stride: 4
  reference_map:
    pixel_stride: 4
