# The paper's Table I variant Static+Grid. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/static.yaml, ../fragments/grid.yaml]
name: static_grid
description: "Static+Grid: body-fixed camera with the local occupancy grid"
