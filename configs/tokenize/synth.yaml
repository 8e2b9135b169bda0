# Token database of the synthetic clips (design.md §6), through the four tiny tokenizers as
# `egom2p tokenizer train --config configs/tokenizers/<m>_tiny.yaml` leaves them.
#   egom2p tokenize --config configs/tokenize/synth.yaml
#   egom2p tokenize --info runs/tokens
base: ../default.yaml
out: runs/tokens
tokenize:
  clips: runs/clips
  tokenizers:               # run folders (config.yaml + tokenizer.pt) or tokenizer config files
    - runs/tokenizers/rgb_tiny
    - runs/tokenizers/depth_tiny
    - runs/tokenizers/gaze_tiny
    - runs/tokenizers/cam_tiny
  splits: [train, val]
  batch_size: 16
  shard_clips: 4096
