# Active camera: the policy sets the camera's pitch and yaw (within the URDF joint limits).
camera_actuator:
  mode: active
action_filters:
  scale:
    camera: true
