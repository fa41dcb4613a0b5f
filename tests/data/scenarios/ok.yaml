name: cli_ok
seed: 7
policy:
  plugin: apnav.policy.random
  scale: 0.5
