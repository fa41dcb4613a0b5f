# Written by `apnav world export station_hall`; the mesh is loaded back through assimp.
name: station_hall
description: "station hall: 48 m platform between two tracks, pillars, benches, kiosks"
meshes:
  - {file: station_hall.obj, scale: 1.0, up_axis: z, xyz: [0, 0, 0], rpy: [0, 0, 0]}
start: [-21.000, -2.600, 2.500]
start_yaw: 0.0000
goal: [21.000, 2.600, 2.500]
bounds: {min: [-30.000, -10.000, 0.000], max: [30.000, 10.000, 8.000]}
