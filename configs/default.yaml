# Keys every egom2p config shares (docs/configs.md). Other configs layer on this one with
#   base: ../default.yaml
seed: 0
out: runs/egom2p
profile: tiny          # tiny: 2 CPU cores (demo, tests, CI); base: the paper's sizes
runtime:
  threads: 0           # 0 = all cores
  device: cpu          # cpu, cuda, cuda:N (with a CUDA build of LibTorch)
  tune_allocator: true
