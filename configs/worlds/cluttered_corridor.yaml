# The shipped mesh world 'cluttered_corridor' (worlds/cluttered_corridor.yaml) with its own start and goal.
extends: ../base.yaml
name: cluttered_corridor
world:
  plugin: apnav.world.mesh
  world: ../../worlds/cluttered_corridor.yaml
env:
  episode_timeout_s: 40
