# The paper's Table I variant Static+FOV. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/static.yaml, ../fragments/fov.yaml]
name: static_fov
description: "Static+FOV: body-fixed camera, velocity inside the field of view"
