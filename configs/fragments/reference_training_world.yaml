# The reference implementation's training world instead of the evaluation corridor: 35 random boxes,
# 3 thin upright panels (0.1 x 1.2 x 3 m) and a closed ceiling (reference doc sections 1.3 and 8,
# item 12). The released policy is trained here and evaluated at 10/20/30 boxes without panels or
# ceiling. Fine-tuning apnav's policy here did not raise its success in the 30-box corridor
# (docs/LEARNING.md, runs/tune10_refworld).
world:
  num_obstacles: 35
  num_panels: 3
  ceiling: true
