# The paper's Table I variant Active. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/active.yaml]
name: active
description: "Active: the policy points the camera, no local grid"
