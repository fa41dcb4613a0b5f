# Written by `apnav world export t_corridor`; the mesh is loaded back through assimp.
name: t_corridor
description: "T-shaped corridor: 12 m stem, 14 m crossbar, 2.5 m wide, 3 m high"
meshes:
  - {file: t_corridor.obj, scale: 1.0, up_axis: z, xyz: [0, 0, 0], rpy: [0, 0, 0]}
start: [1.000, 0.000, 1.200]
start_yaw: 0.0000
goal: [13.250, 6.000, 1.200]
bounds: {min: [0.000, -7.000, 0.000], max: [14.500, 7.000, 3.000]}
