runtime:
  threads: -2
