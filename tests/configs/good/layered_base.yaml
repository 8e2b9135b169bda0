# Shared settings that other configs layer on with `base:`.
seed: 7
out: runs/layered
runtime:
  threads: 2
modalities:
  gaze:
    tokenizer:
      codebook_size: 512
