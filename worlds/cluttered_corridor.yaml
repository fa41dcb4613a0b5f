# Written by `apnav world export cluttered_corridor`; the mesh is loaded back through assimp.
name: cluttered_corridor
description: "15 m x 3 m corridor, 3 m high, with panels, boxes and a pillar"
meshes:
  - {file: cluttered_corridor.obj, scale: 1.0, up_axis: z, xyz: [0, 0, 0], rpy: [0, 0, 0]}
start: [0.800, 0.000, 1.200]
start_yaw: 0.0000
goal: [14.200, 0.000, 1.200]
bounds: {min: [0.000, -1.500, 0.000], max: [15.000, 1.500, 3.000]}
