# layered on cycle_a.yaml, which layers on this file
base: cycle_a.yaml
