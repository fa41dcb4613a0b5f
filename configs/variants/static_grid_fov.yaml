# The paper's Table I variant Static+Grid+FOV. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/static.yaml, ../fragments/grid.yaml, ../fragments/fov.yaml]
name: static_grid_fov
description: "Static+Grid+FOV"
