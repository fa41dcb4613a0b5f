# The fast training setup (docs/LEARNING.md, docs/PERFORMANCE.md), for any variant: the camera at
# half resolution (120 x 68, same 87 deg field of view), so its rays are as dense as the first
# setup's maps used (pixel stride 2 of 240 x 135); the robot's map integrates every ray, the
# ground-truth bookkeeping and the authors' map every 2nd (7.6 cm apart at 3 m, under the 0.1 m voxel;
# 12.7 cm at the authors' 5 m). The depth latent is the pooled nearest-depth code.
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
