# The shipped recipe (active_grid_nt_fast_projected.yaml: PPO, 2 minibatches of 2,048, 2 epochs, the
# maps' free space by projection while training) with the paper's networks instead of the fast
# setup's: the 3-D ResNet grid encoder with max-pool (8 / 16 / 16 channels, the reference's) and, set
# in the scenario by scripts/train_paper_architecture.sh, the 270 x 480 Deep Collision Encoder (frozen,
# int8) on the full 240 x 135 camera. Only the architecture differs from the shipped policy's run, so
# the two compare the architecture alone (docs/LEARNING.md, "The paper's architecture as a recipe").
#   bash scripts/train_paper_architecture.sh
extends: active_grid_nt_fast_projected.yaml
network:
  grid_encoder: resnet3d
  grid_downsample: maxpool
  grid_channels: [8, 16, 16]
