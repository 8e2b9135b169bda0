base: does_not_exist.yaml
seed: 3
