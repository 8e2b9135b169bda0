base: cycle_b.yaml
seed: 1
