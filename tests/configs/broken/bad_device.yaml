runtime:
  device: gpu0
