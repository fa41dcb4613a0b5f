# The paper's Table I variant Active+FOV. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/active.yaml, ../fragments/fov.yaml]
name: active_fov
description: "Active+FOV"
