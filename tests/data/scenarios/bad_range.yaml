name: cli_bad_range
policy:
  plugin: apnav.policy.random
  scale: 2.0
