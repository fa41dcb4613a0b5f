# Static camera: fixed on the body looking forward; the policy's camera actions are ignored.
camera_actuator:
  mode: static
action_filters:
  scale:
    camera: false
