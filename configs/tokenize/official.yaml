# Token database of curated clips through the released tokenizers, imported as
# docs/official-weights.md shows (import vqvae for cam / gaze, import cosmos for rgb / depth):
#   egom2p tokenize --config configs/tokenize/official.yaml --set tokenize.clips=runs/my_clips \
#       --set out=runs/my_tokens
# The released EgoM2P (egom2p import egom2p) then trains on it (train --init) or is evaluated on
# the clips (configs/eval/official.yaml).
base: ../paper_base.yaml
out: runs/official-tokens
tokenize:
  clips: runs/clips
  tokenizers:
    - runs/official-rgb
    - runs/official-depth
    - runs/official-gaze
    - runs/official-cam
  splits: [train, val]
  batch_size: 4
  shard_clips: 4096
