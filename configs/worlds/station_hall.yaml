# The shipped mesh world 'station_hall' (worlds/station_hall.yaml) with its own start and goal.
extends: ../base.yaml
name: station_hall
world:
  plugin: apnav.world.mesh
  world: ../../worlds/station_hall.yaml
env:
  episode_timeout_s: 90
