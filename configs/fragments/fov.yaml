# +FOV: commanded velocities are kept inside the camera's field of view (Kulkarni et al. 2024).
action_filters:
  fov:
    enabled: true
