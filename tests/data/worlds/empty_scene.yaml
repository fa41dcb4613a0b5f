name: empty_scene
meshes:
  - {file: empty.obj}
start: [0, 0, 1]
goal: [5, 0, 1]
