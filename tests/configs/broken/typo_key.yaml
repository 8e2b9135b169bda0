seed: 1
runtime:
  thread: 4
