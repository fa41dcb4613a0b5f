extends: cycle_b.yaml
