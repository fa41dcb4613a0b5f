name: missing_mesh
meshes:
  - {file: not_there.obj}
start: [0, 0, 1]
goal: [5, 0, 1]
