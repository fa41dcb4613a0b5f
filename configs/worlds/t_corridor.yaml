# The shipped mesh world 't_corridor' (worlds/t_corridor.yaml) with its own start and goal.
extends: ../base.yaml
name: t_corridor
world:
  plugin: apnav.world.mesh
  world: ../../worlds/t_corridor.yaml
env:
  episode_timeout_s: 40
