name: cli_bad_key
env:
  num_envz: 4
