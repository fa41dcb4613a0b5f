# The paper's Table I variant Active+Grid+n_t. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/active.yaml, ../fragments/grid.yaml, ../fragments/nt.yaml]
name: active_grid_nt
description: "Active+Grid+n_t: the paper's method, with the information-gain reward"
