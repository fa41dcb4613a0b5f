# The paper's Table I variant Active+Grid+FOV. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/active.yaml, ../fragments/grid.yaml, ../fragments/fov.yaml]
name: active_grid_fov
description: "Active+Grid+FOV"
