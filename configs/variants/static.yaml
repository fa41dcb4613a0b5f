# The paper's Table I variant Static. Obstacle density is a parameter:
#   --set world.num_obstacles=0|10|20|30
extends: [../base.yaml, ../fragments/static.yaml]
name: static
description: "Static: body-fixed camera, no local grid"
