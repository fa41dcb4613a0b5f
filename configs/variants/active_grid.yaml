# The paper's Table I variant Active+Grid. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/active.yaml, ../fragments/grid.yaml]
name: active_grid
description: "Active+Grid: actuated camera with the local occupancy grid"
