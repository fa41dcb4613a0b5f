extends: cycle_a.yaml
