base: layered_base.yaml
seed: 11                   # overrides the base
runtime:
  device: cpu              # merged with the base's runtime.threads
modalities:
  rgb:
    height: 128
    width: 128
